"""The baselines' shared rules: suites and the one evaluation rule, the wall-time budget,
the policy-size rule, the hyperparameter files, the dataclass CLI and the PPO/SAC scripts."""

import math
import os
import subprocess
import sys
import types

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3 import PPO, SAC

from baselines.callbacks import WallTimeBudget
from baselines.common import HYPERPARAMS_DIR, field_docstrings, load_hyperparameters, parse_args, rl_zoo_schedules
from baselines.policy_size import policy_size
from baselines.suites import evaluate_suites
from mentor_envs.catalog import suite_size
from tests.baselines_fixtures import NARROW, ROOT, UGV


def test_wall_time_budget_stops_training_and_does_not_count_curve_time(fake_clock):
    clock = fake_clock

    class Curve:
        eval_seconds = 0.0

    curve = Curve()
    budget = WallTimeBudget(10.0, exclude=[curve])
    budget.model = types.SimpleNamespace(num_timesteps=0)  # on_step reads the model's step count
    budget.on_training_start({}, {})
    clock["now"] = 108.0
    assert budget.on_step() is True
    curve.eval_seconds = 5.0  # 5 of the 12 s were learning-curve evaluations: 7 s of training
    clock["now"] = 112.0
    assert budget.on_step() is True and budget.elapsed == pytest.approx(7.0)
    clock["now"] = 115.0
    assert budget.on_step() is False
    with pytest.raises(ValueError, match="seconds must be a positive number"):
        WallTimeBudget(0.0)


@pytest.mark.parametrize("script", ["ppo", "sac"])
def test_script_smoke_in_a_subprocess(script, tmp_path, tiny_hyperparams):
    out = tmp_path / script
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(
        [sys.executable, "-m", f"baselines.{script}", "--env-id", UGV, "--total-timesteps", "128",
         "--out", str(out), "--hyperparams", str(tiny_hyperparams), "--train-eval-episodes", "2",
         "--curve-points", "1", "--curve-episodes", "1"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path, env=env,
    )
    assert done.returncode == 0, done.stderr
    assert "[unseen, 10 episodes] success" in done.stdout
    assert (out / "model.zip").is_file() and (out / "result.json").is_file()
    assert [p.name for p in (out / "tensorboard").iterdir()] == [f"{script.upper()}_1"]


@pytest.mark.parametrize("algo", ["ppo", "sac", "mentor"])
def test_every_hyperparameter_entry_builds_a_model(algo):
    from mentor_trainer import MENTOR

    entries = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
    assert set(entries) >= {UGV, "mentor/SwarmNavigation-v0", "Pendulum-v1"}
    for env_id in entries:
        hp = load_hyperparameters(algo, env_id)
        if algo == "mentor":
            hp.pop("preset", None)
            MENTOR(env_id, preset=entries[env_id].get("preset"), n_workers=0,
                   **{k: v for k, v in hp.items() if k != "n_workers"}).close()
            continue
        hp.pop("n_envs", None)
        assert int(hp.pop("n_timesteps")) > 0
        model_class = {"ppo": PPO, "sac": SAC}[algo]
        model_class(hp.pop("policy"), gym.make(env_id), device="cpu", **rl_zoo_schedules(hp))


def test_rl_zoo_linear_schedules_decay_to_zero():
    hp = rl_zoo_schedules({"learning_rate": "lin_7.3e-4", "clip_range": 0.2, "ent_coef": "auto"})
    assert hp["clip_range"] == 0.2 and hp["ent_coef"] == "auto"
    rate = hp["learning_rate"]  # SB3 calls it with the progress remaining, 1 at the start
    assert rate(1.0) == pytest.approx(7.3e-4) and rate(0.5) == pytest.approx(3.65e-4) and rate(0.0) == 0.0
    with pytest.raises(ValueError, match="hyperparameter learning_rate: 'lin_fast'"):
        rl_zoo_schedules({"learning_rate": "lin_fast"})


@pytest.mark.parametrize("env_id", [UGV, "mentor/SwarmNavigation-v0"])
def test_every_algorithm_sees_the_same_observation(env_id):
    from baselines.suites import train_env_kwargs
    from mentor_trainer import MENTOR

    preset = load_hyperparameters("mentor", env_id)["preset"]
    mentor = MENTOR(env_id, preset=preset, env_kwargs=train_env_kwargs(env_id), population_size=2, n_workers=0)
    sb3_env = gym.make(env_id, **train_env_kwargs(env_id))
    assert mentor.observation_space.shape == sb3_env.observation_space.shape
    n_sensors = sb3_env.unwrapped.robot.n_sensors
    assert sb3_env.observation_space.shape == (n_sensors + 3,)  # the thesis's inputs: 11 (UGV) / 6
    mentor.close()


def test_load_hyperparameters_names_what_is_missing(tmp_path):
    with pytest.raises(ValueError, match="no entry for env 'CartPole-v1'"):
        load_hyperparameters("ppo", "CartPole-v1")
    with pytest.raises(ValueError, match="no hyperparameter file"):
        load_hyperparameters("dqn", UGV, tmp_path)


def test_a_hyperparameter_folder_may_hold_one_algorithm_only(tmp_path):
    (tmp_path / "mentor.yml").write_text(f"{UGV}:\n  preset: thesis-ugv\n  population_size: 12\n")
    assert load_hyperparameters("mentor", UGV, tmp_path) == {"preset": "thesis-ugv", "population_size": 12}
    assert load_hyperparameters("ppo", UGV, tmp_path) == load_hyperparameters("ppo", UGV)  # the default file
    with pytest.raises(ValueError, match="no entry for env"):
        load_hyperparameters("mentor", "Pendulum-v1", tmp_path)  # the folder's own file, not the default
    with pytest.raises(ValueError, match="hyperparams: no folder"):
        load_hyperparameters("ppo", UGV, tmp_path / "typo")  # a mistyped folder is no silent default


def test_policy_size_counts_the_actor_path_only():
    env = gym.make(UGV)
    ppo = PPO("MlpPolicy", env, device="cpu")
    # 15 -> 64 -> 64 -> 2: weights + biases, 2 FLOPs each, + 128 tanh units at 12 FLOPs;
    # the value network (another 5,249 parameters) is not on the acting path.
    weights = 15 * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2
    assert policy_size(ppo) == (weights, 2 * weights + 128 * 12)
    sac = SAC("MlpPolicy", env, device="cpu", policy_kwargs={"net_arch": [32, 32]})
    # actor: 15 -> 32 -> 32 (ReLU), mean and log-std heads, tanh squashing of 2 actions.
    weights = 15 * 32 + 32 + 32 * 32 + 32 + 2 * (32 * 2 + 2)
    assert policy_size(sac) == (weights, 2 * weights + 64 * 1 + 2 * 12)


def test_one_evaluation_rule_for_every_policy():
    class Constant:
        def predict(self, obs, deterministic=True):
            return np.tile(np.array([0.0, 0.1], dtype=np.float32), (len(obs), 1)), None

    results = evaluate_suites(Constant(), UGV, train_episodes=4)
    assert set(results) == {"train", "unseen", "unseen-large"}
    assert results["train"].episodes == 4 and results["unseen"].episodes == suite_size(UGV, scenarios="unseen") == 10
    assert results["unseen-large"].episodes == 50
    for suite in results.values():
        assert 0 <= suite.success_rate <= 1 and math.isfinite(suite.mean_performance)
    again = evaluate_suites(Constant(), UGV, train_episodes=4)
    assert again == results


def test_dataclass_cli_reads_field_docstrings():
    from baselines.ppo import Args

    docs = field_docstrings(Args)
    assert docs["total_timesteps"].startswith("env-step budget")
    args = parse_args(Args, ["--env-id", "Pendulum-v1", "--total-timesteps", "64", "--train-eval-episodes", "3"])
    assert (args.env_id, args.total_timesteps, args.train_eval_episodes, args.seed) == ("Pendulum-v1", 64, 3, 0)


def test_evaluation_suites_use_the_env_kwargs():
    from baselines.suites import evaluation_suites

    for name, plan in evaluation_suites(UGV, 5, train_episodes=3, env_kwargs=NARROW).items():
        assert plan["env_kwargs"]["translate_range"] == [0.1, 0.5]
        assert plan["env_kwargs"]["scenarios"] == name and plan["env_kwargs"]["include_pose"] is False

    class Far:  # always asks for the longest translation
        def predict(self, obs, deterministic=True):
            return np.tile(np.array([0.0, 2.0], dtype=np.float32), (len(obs), 1)), None

    wide = evaluate_suites(Far(), UGV, train_episodes=3)["train"]
    narrow = evaluate_suites(Far(), UGV, train_episodes=3, env_kwargs=NARROW)["train"]
    assert narrow.mean_return != wide.mean_return  # the 2.0 m asked for is clipped to 0.5 m


def test_mentor_policy_size_counts_the_squashing_it_uses():
    from mentor_trainer import MENTOR
    from mentor_trainer.evaluation.network import forward_flops

    # Pendulum has one action dimension: one tanh, no cost for a clip, a multiply-add for the linear map.
    for squashing, squash_flops in (("tanh", 12), ("clip", 0), ("linear", 2)):
        model = MENTOR("Pendulum-v1", population_size=2, n_workers=0, seed=0, action_squashing=squashing)
        genome = model.population[0]
        assert policy_size(model) == (genome.num_enabled_connections, forward_flops(genome) + squash_flops)
        model.close()


def test_mentor_policy_size_counts_the_proximity_map():
    from mentor_trainer import MENTOR
    from mentor_trainer.evaluation.network import forward_flops
    from mentor_trainer.evaluation.spaces import PROXIMITY_FLOPS

    model = MENTOR("mentor/SwarmNavigation-v0", preset="tuned", population_size=2, n_workers=0, seed=0)
    assert model.config.sensor_encoding == "proximity" and model.config.action_squashing == "clip"
    genome = model.population[0]
    assert policy_size(model) == (genome.num_enabled_connections, forward_flops(genome) + 3 * PROXIMITY_FLOPS)
    model.close()


def test_sensor_encoding_puts_mentors_proximity_map_inside_an_sb3_policy(tmp_path):
    import torch

    from baselines.features import apply_sensor_encoding
    from mentor_trainer.evaluation.spaces import PROXIMITY_FLOPS, ObservationAdapter

    env_kwargs = {"include_pose": False}
    hp = {"policy_kwargs": {"net_arch": [8, 8]}}
    apply_sensor_encoding("proximity", UGV, env_kwargs, hp)
    env = gym.make(UGV, **env_kwargs)
    model = SAC("MlpPolicy", env, device="cpu", seed=0, **hp)
    obs = np.stack([env.reset(seed=k)[0] for k in range(8)])
    # The actor's inputs are MENTOR's: sensors as proximities, the rest as observed.
    features = model.policy.actor.features_extractor(torch.as_tensor(obs)).numpy()
    assert np.allclose(features, ObservationAdapter(env.observation_space, "none", "proximity", n_sensors=8)(obs),
                       atol=1e-6)
    plain = SAC("MlpPolicy", env, device="cpu", seed=0, policy_kwargs={"net_arch": [8, 8]})
    params, flops = policy_size(plain)
    assert policy_size(model) == (params, flops + 8 * PROXIMITY_FLOPS)
    model.save(tmp_path / "sac")
    loaded = SAC.load(tmp_path / "sac.zip", device="cpu")
    assert np.array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    with pytest.raises(ValueError, match="sensor_encoding"):
        apply_sensor_encoding("proximity", "Pendulum-v1", {}, {})
    with pytest.raises(ValueError, match="sensor_encoding"):
        apply_sensor_encoding("sonar", UGV, env_kwargs, {})
    # Remembered readings (sensor_memory) are sensor entries too.
    memory = {"policy_kwargs": {}}
    apply_sensor_encoding("proximity", UGV, {"sensor_memory": 1}, memory)
    assert memory["policy_kwargs"]["features_extractor_kwargs"] == {"n_sensors": 16}


def test_script_rejects_bad_env_kwargs_before_writing(tmp_path, capsys):
    from baselines import ppo

    out = tmp_path / "never"
    assert ppo.main(["--env-id", UGV, "--out", str(out), "--env-kwargs", '{"scenarios": "unseen"}']) == 2
    assert "must not set scenarios" in capsys.readouterr().err
    assert not out.exists()
