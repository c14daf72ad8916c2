"""The SB3 VecEnv over the navigation envs' native vector env."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.evaluation import evaluate_policy

import mentor_envs  # noqa: F401
from baselines.vec_env import NativeVecEnv, has_native_vector_env, make_native_vec_env

SWARM = "mentor/SwarmNavigation-v0"


def test_which_envs_have_a_native_vector_env():
    assert has_native_vector_env(SWARM) and has_native_vector_env("mentor/UGVNavigation-v0")
    assert not has_native_vector_env("CartPole-v1")  # no DISABLED autoreset
    assert not has_native_vector_env("Pendulum-v1")  # no vector entry point
    with pytest.raises(ValueError, match="n_envs"):
        NativeVecEnv(SWARM, 0)


def test_sb3_step_contract_same_step_reset_and_terminal_info():
    env = NativeVecEnv(SWARM, 6, seed=3, env_kwargs={"include_pose": False})
    obs = env.reset()
    assert obs.shape == (6, 6) and env.observation_space.shape == (6,)
    ends = 0
    for _ in range(300):
        actions = np.stack([env.action_space.sample() for _ in range(6)])
        actions[:, 1] = 0.08  # long moves: episodes end often
        new_obs, rewards, dones, infos = env.step(actions)
        assert rewards.dtype == np.float32 and dones.dtype == bool and len(infos) == 6
        for i in np.flatnonzero(dones):
            ends += 1
            info = infos[i]
            assert info["terminal_observation"].shape == (6,)
            assert set(info) >= {"is_success", "performance", "collision", "time_used", "TimeLimit.truncated"}
            # reset on the same step: the new observation is a fresh start, not the end
            assert not np.array_equal(new_obs[i], info["terminal_observation"])
            assert info["TimeLimit.truncated"] == (not info["collision"] and not info["is_success"])
        for i in np.flatnonzero(~dones):
            assert "terminal_observation" not in infos[i]
        obs = new_obs
    assert ends > 20
    env.close()


def test_episodes_equal_single_env_episodes_and_runs_are_seeded():
    # A fixed policy: each sub-env's episode must be exactly the single env's episode on
    # the same scenario (return and length), and the same seed gives the same run.
    def rollout(seed):
        env = NativeVecEnv(SWARM, 4, seed=seed, env_kwargs={"include_pose": False})
        obs = env.reset()
        scenarios = env.vector_env.unwrapped._sim.scenario.copy()
        returns, lengths = np.zeros(4), np.zeros(4, dtype=int)
        done_first = np.zeros(4, dtype=bool)
        trace = []
        for _ in range(400):
            actions = np.tile(np.array([0.3, 0.05], dtype=np.float32), (4, 1))
            obs, rewards, dones, infos = env.step(actions)
            trace.append(obs.copy())
            returns += rewards * ~done_first
            lengths += ~done_first
            done_first |= dones
            if done_first.all():
                break
        env.close()
        return scenarios, returns, lengths, np.array(trace)

    scenarios, returns, lengths, trace = rollout(5)
    for i in range(4):
        single = gym.make(SWARM, include_pose=False)
        single.reset(seed=0, options={"scenario": int(scenarios[i])})
        total, steps, done = 0.0, 0, False
        while not done:
            _, r, term, trunc, _ = single.step(np.array([0.3, 0.05], dtype=np.float32))
            total += r
            steps += 1
            done = term or trunc
        assert steps == lengths[i] and total == pytest.approx(returns[i], rel=1e-5)
    again = rollout(5)
    assert np.array_equal(again[0], scenarios) and np.array_equal(again[3], trace)


def test_ppo_learns_and_evaluates_on_it():
    env = make_native_vec_env(SWARM, 4, seed=0, env_kwargs={"include_pose": False})
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(512)
    assert model.num_timesteps >= 512 and len(model.ep_info_buffer) > 0
    assert "is_success" in model.ep_info_buffer[-1]
    mean, std = evaluate_policy(model, env, n_eval_episodes=4)
    assert np.isfinite(mean) and np.isfinite(std)
    env.close()
