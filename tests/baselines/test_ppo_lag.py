"""PPO-Lagrangian (``baselines/ppo_lag.py``): it keeps an episode cost that PPO overspends
under the limit, its multiplier's update rule, the missing-cost error, its YAML entries
and its place in the comparison."""

import inspect
import math

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

from baselines import compare, ppo, ppo_lag
from baselines.common import HYPERPARAMS_DIR
from baselines.sb3_run import Args
from tests.baselines_fixtures import UGV, read_csv

RISKY = "tests/RiskyShortcut-v0"
NO_COST = "tests/RiskyShortcutNoCost-v0"
EPISODE_STEPS = 20
SAFE_REWARD = 0.3
COST_LIMIT = 4.0


class RiskyShortcutEnv(gym.Env):
    """20 steps, each a choice of risk ``u`` in [0, 1] (action ``2u - 1``): reward
    ``0.3 + 0.7 u``, cost ``u ** 2``. ``u = 1`` (risky) earns 1 at a cost of 1, ``u = 0``
    (safe) 0.3 at no cost. Unconstrained, the best is ``u = 1`` always (episode cost 20);
    under an episode cost limit of 4 it is ``u = sqrt(0.2)`` (``lambda = 0.35 / u = 0.78``).
    The observation is the elapsed share of the episode."""

    metadata = {"render_modes": ["rgb_array"]}
    observation_space = spaces.Box(0.0, 1.0, (1,), np.float32)
    action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, report_cost: bool = True, render_mode: str | None = None) -> None:
        self.report_cost = report_cost
        self.render_mode = render_mode
        self.t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        risk = (float(np.clip(action[0], -1.0, 1.0)) + 1.0) / 2.0
        self.t += 1
        info = {"cost": risk**2} if self.report_cost else {}
        reward = SAFE_REWARD + (1.0 - SAFE_REWARD) * risk
        return np.array([self.t / EPISODE_STEPS], np.float32), reward, False, self.t >= EPISODE_STEPS, info


for _id, _kwargs in ((RISKY, {}), (NO_COST, {"report_cost": False})):
    if _id not in gym.registry:
        gym.register(_id, entry_point=RiskyShortcutEnv, kwargs=_kwargs)

#: The same PPO settings for both: 4 envs x 50 steps (10 episodes) a rollout, a 16-16 MLP.
PPO_SETTINGS = dict(n_envs=4, n_timesteps=16_000, policy="MlpPolicy", n_steps=50, batch_size=100, n_epochs=4,
                    gamma=0.9, learning_rate=3e-3, ent_coef=0.0, policy_kwargs={"net_arch": [16, 16]})


@pytest.fixture
def hyperparams(tmp_path):
    """ppo.yml and ppo-lag.yml for the risky-shortcut envs: PPO-Lag is PPO_SETTINGS with
    the cost limit; its other Lagrangian settings are OmniSafe's defaults."""
    folder = tmp_path / "hyperparams"
    folder.mkdir()
    lagrangian = {**PPO_SETTINGS, "cost_limit": COST_LIMIT}
    (folder / "ppo.yml").write_text(yaml.safe_dump({RISKY: PPO_SETTINGS, NO_COST: PPO_SETTINGS}))
    (folder / "ppo-lag.yml").write_text(yaml.safe_dump({RISKY: lagrangian, NO_COST: lagrangian}))
    return folder


def run_args(tmp_path, hyperparams, name, **overrides):
    fields = dict(env_id=RISKY, seed=0, out=str(tmp_path / name), hyperparams=str(hyperparams), eval_episodes=5,
                  curve_points=1, curve_episodes=1)
    return Args(**{**fields, **overrides})


def episode_costs(model, n_episodes=20, seed=10_000):
    """The episode costs of ``model``'s stochastic policy (the one training constrains) on
    ``n_episodes`` seeds never used in training, its actions drawn from ``seed``."""
    env = gym.make(RISKY)
    torch.manual_seed(seed)
    costs, returns = [], []
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=seed + episode)
        cost = total = 0.0
        done = False
        while not done:
            action, _ = model.predict(obs, deterministic=False)
            obs, reward, terminated, truncated, info = env.step(action)
            cost += info["cost"]
            total += reward
            done = terminated or truncated
        costs.append(cost)
        returns.append(total)
    env.close()
    return float(np.mean(costs)), float(np.mean(returns))


def scalars(run_dir, tag):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(run_dir))
    events.Reload()
    return [(e.step, e.value) for e in events.Scalars(tag)]


def test_ppo_lag_keeps_the_cost_under_the_limit_that_ppo_overspends(tmp_path, hyperparams):
    # Seeds 0, 1 and 2 gave PPO 20.0 and PPO-Lag 2.7, 3.0 and 2.9 (returns ~11.2, against
    # 6.0 for the always-safe policy): under the limit, spending most of it.
    ppo_result = ppo.train(run_args(tmp_path, hyperparams, "ppo"))
    lag_result = ppo_lag.train(run_args(tmp_path, hyperparams, "ppo-lag"))
    ppo_cost, _ = episode_costs(PPO.load(ppo_result.model_path, device="cpu"))
    lag_cost, lag_return = episode_costs(PPO.load(lag_result.model_path, device="cpu"))

    assert ppo_cost > 2 * COST_LIMIT
    # The tolerance covers the evaluation's noise and the multiplier's swing around its optimum.
    assert lag_cost <= COST_LIMIT + 1.0
    # Not the trivial answer (always safe): it takes the risk the limit leaves.
    assert lag_cost >= 1.0 and lag_return > EPISODE_STEPS * SAFE_REWARD + 2.0
    assert lag_result.algo == "ppo-lag" and lag_result.notes.startswith("PPO-Lag: cost limit 4 per episode")

    # Both logged per rollout, at the same steps; lambda never negative, and growing from
    # the first update for as long as the episodes overspend.
    run_dir = tmp_path / "ppo-lag" / "tensorboard" / "PPO-LAG_1"
    lambdas = dict(scalars(run_dir, "train/lagrange_multiplier"))
    costs = scalars(run_dir, "rollout/ep_cost_mean")
    assert len(costs) == len(lambdas) == lag_result.env_steps // 200
    assert min(lambdas.values()) >= 0.0
    overspent = [lambdas[step] for step, _ in costs[: next(i for i, (_, c) in enumerate(costs) if c <= COST_LIMIT)]]
    assert len(overspent) >= 5 and costs[0][1] > COST_LIMIT
    assert np.all(np.diff([ppo_lag.LAGRANGE_DEFAULTS["lagrangian_multiplier_init"], *overspent]) > 0)


def test_an_env_without_a_cost_is_refused_naming_the_env_and_the_key(tmp_path, hyperparams, capsys):
    with pytest.raises(ValueError, match=rf"{NO_COST}: PPO-Lag needs a per-step cost in info\['cost'\]"):
        ppo_lag.train(run_args(tmp_path, hyperparams, "no-cost", env_id=NO_COST))
    assert not (tmp_path / "no-cost" / "tensorboard").exists()  # refused before training
    assert ppo_lag.main(["--env-id", NO_COST, "--hyperparams", str(hyperparams), "--out", str(tmp_path / "cli")]) == 2
    assert "info['cost']" in capsys.readouterr().err
    # The wrapper checks every step, too.
    shaped = ppo_lag.CostShapedVecEnv(DummyVecEnv([lambda: gym.make(NO_COST)]), ppo_lag.Lagrange(), NO_COST)
    shaped.reset()
    with pytest.raises(ValueError, match=rf"{NO_COST}.*no 'cost' key"):
        shaped.step(np.zeros((1, 1), np.float32))


def test_the_shaped_reward_and_the_episode_costs():
    lagrange = ppo_lag.Lagrange(cost_limit=1.0, lagrangian_multiplier_init=0.5)
    shaped = ppo_lag.CostShapedVecEnv(DummyVecEnv([lambda: gym.make(RISKY)] * 2), lagrange, RISKY)
    shaped.reset()
    risky_and_safe = np.array([[1.0], [-1.0]], np.float32)
    _, rewards, _, _ = shaped.step(risky_and_safe)
    # (r - lambda c) / (1 + lambda): (1 - 0.5) / 1.5 and 0.3 / 1.5.
    assert rewards == pytest.approx([1 / 3, 0.2])
    for _ in range(EPISODE_STEPS - 1):
        shaped.step(risky_and_safe)
    assert shaped.pop_episode_costs() == pytest.approx([EPISODE_STEPS, 0.0])
    assert shaped.pop_episode_costs() == []


def test_lambda_grows_while_the_cost_exceeds_the_limit_and_never_goes_below_zero():
    lagrange = ppo_lag.Lagrange(cost_limit=25.0)
    assert lagrange.value == pytest.approx(0.001)
    rising = [lagrange.update(40.0) for _ in range(10)]
    assert np.all(np.diff([0.001, *rising]) > 0)
    # Adam's first step is the learning rate, whatever the size of the violation.
    assert rising[0] == pytest.approx(0.001 + 0.035, rel=1e-5)
    falling = [lagrange.update(0.0) for _ in range(200)]
    assert min(falling) == 0.0 and falling[-1] == 0.0 and all(value >= 0.0 for value in falling)
    bounded = ppo_lag.Lagrange(cost_limit=0.0, lagrangian_upper_bound=0.1)
    assert max(bounded.update(5.0) for _ in range(10)) == pytest.approx(0.1)


def test_bad_lagrangian_settings_are_refused():
    for settings, message in (({"cost_limit": -1.0}, "cost_limit must be >= 0"),
                              ({"lambda_lr": 0.0}, "lambda_lr must be > 0"),
                              ({"lagrangian_multiplier_init": -0.1}, "lagrangian_multiplier_init must be >= 0"),
                              ({"lambda_optimizer": "Nope"}, "lambda_optimizer must name a torch.optim optimizer")):
        with pytest.raises(ValueError, match=message):
            ppo_lag.Lagrange(**settings)


def test_the_hyperparameter_entries():
    entries = yaml.safe_load((HYPERPARAMS_DIR / "ppo-lag.yml").read_text())
    ppo_parameters = set(inspect.signature(PPO.__init__).parameters) | {"n_envs", "n_timesteps", "policy"}
    for env_id, entry in entries.items():
        lagrangian = {k: v for k, v in entry.items() if k in ppo_lag.LAGRANGE_DEFAULTS}
        ppo_lag.Lagrange(**lagrangian)
        assert set(entry) - set(lagrangian) <= ppo_parameters, env_id
    # The energy task's constraint is never to go under the battery threshold: cost limit 0,
    # PPO as ppo.yml's entry for the task, the rest OmniSafe's defaults.
    solar = dict(entries["mentor/SolarExploration-v1"])
    assert solar.pop("cost_limit") == 0.0
    for key in ("lagrangian_multiplier_init", "lambda_lr", "lambda_optimizer", "lagrangian_upper_bound"):
        assert solar.pop(key) == ppo_lag.LAGRANGE_DEFAULTS[key]
    assert solar == yaml.safe_load((HYPERPARAMS_DIR / "ppo.yml").read_text())["mentor/SolarExploration-v1"]
    assert math.isclose(ppo_lag.LAGRANGE_DEFAULTS["cost_limit"], 25.0)


def test_compare_runs_ppo_lag_beside_ppo_and_skips_it_without_a_cost(tmp_path, hyperparams):
    out = tmp_path / "compare"
    assert compare.main([
        "--env", RISKY, "--algos", "ppo,ppo-lag", "--seeds", "1", "--budget-timesteps", "400", "--out", str(out),
        "--eval-episodes", "2", "--curve-points", "1", "--curve-episodes", "1", "--hyperparams", str(hyperparams),
    ]) == 0
    runs = read_csv(out / "runs.csv")
    assert [r["algo"] for r in runs] == ["ppo", "ppo-lag"]
    assert runs[1]["notes"].startswith("PPO-Lag: cost limit 4 per episode") and runs[0]["notes"] == ""
    assert (out / "models" / "ppo-lag_s0.zip").is_file()
    assert "ppo-lag" in compare.ALGOS
    assert "info['cost']" in compare.skip_reason("ppo-lag", UGV)
    assert compare.skip_reason("ppo-lag", RISKY) is None
