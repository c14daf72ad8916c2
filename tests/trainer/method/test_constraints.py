"""Training under constraints: an env reports a violation in its final info, and MENTOR
prefers feasible genomes (Deb's constrained domination), saves and reloads the setting."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from mentor_trainer import MENTOR
from mentor_trainer.method.objectives import GenerationRecord, InfoConstraint, InfoMean

BUDGET = 3.0
STEPS = 10


class PushWithABudget(gym.Env):
    """Every step rewards the push (an action in [-1, 1]); pushing more than ``BUDGET`` in
    total over an episode violates the constraint by the excess. The unconstrained
    optimum pushes +1 every step (return 10, violation 7); a feasible policy returns at most 3."""

    def __init__(self):
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    def _obs(self):
        return np.array([self.t / STEPS, self.pushed / STEPS], dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t, self.pushed = 0, 0.0
        return self._obs(), {}

    def step(self, action):
        push = float(np.clip(action[0], -1.0, 1.0))
        self.t += 1
        self.pushed += push
        done = self.t >= STEPS
        info = {"budget_used": self.pushed}
        if done:
            info["overspend"] = max(0.0, self.pushed - BUDGET)
        return self._obs(), push, False, done, info


def _train(constraints, generations=12, seed=0):
    model = MENTOR(PushWithABudget(), constraints=constraints, seed=seed, population_size=40, n_workers=0,
                   episodes_per_genome=1, top_extra_episodes=0)
    model.learn(n_generations=generations)
    return model


def _episode(model):
    env = PushWithABudget()
    obs, _ = env.reset(seed=0)
    total, info = 0.0, {}
    for _ in range(STEPS):
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, _, truncated, info = env.step(action)
        total += reward
    return total, info["overspend"]


def test_a_constraint_keeps_the_policy_feasible_where_the_unconstrained_one_overspends():
    free = _train(None)
    constrained = _train(["overspend"])
    free_return, free_overspend = _episode(free)
    held_return, held_overspend = _episode(constrained)
    assert free_overspend > 2.0 and free_return > 5.0  # pushes far past the budget
    assert held_overspend == 0.0
    assert 1.0 < held_return <= BUDGET + 1e-6  # uses the budget, never more
    last = constrained.history[-1]["constraints"]
    assert last["overspend_mean"] >= 0 and 0 < last["feasible_share"] <= 1
    assert "constraints" not in free.history[-1]


def test_constraints_survive_save_and_load(tmp_path):
    model = _train(["overspend"], generations=2)
    path = model.save(tmp_path / "m.zip")
    loaded = MENTOR.load(path, env=PushWithABudget())
    assert [c.name for c in loaded.constraints] == ["overspend"]
    loaded.learn(n_generations=1)
    assert "feasible_share" in loaded.history[-1]["constraints"]


class _Custom:
    name = "custom"
    info_keys = ("overspend",)
    needs_transitions = False

    def __call__(self, record: GenerationRecord) -> np.ndarray:
        return record.per_genome_mean(record.info["overspend"])


def test_a_custom_constraint_must_be_passed_again_on_load(tmp_path):
    model = _train([_Custom()], generations=1)
    path = model.save(tmp_path / "m.zip")
    with pytest.raises(ValueError, match="constraints="):
        MENTOR.load(path, env=PushWithABudget())
    assert [c.name for c in MENTOR.load(path, env=PushWithABudget(), constraints=[_Custom()]).constraints] == ["custom"]


@pytest.mark.parametrize("bad", [[""], [3], ["a", "a"]])
def test_bad_constraints_are_refused_naming_the_argument(bad):
    with pytest.raises(ValueError, match="constraints"):
        MENTOR(PushWithABudget(), constraints=bad, n_workers=0)


def test_constraints_and_weight_refinement_do_not_mix():
    with pytest.raises(ValueError, match="refinement_fraction"):
        MENTOR(PushWithABudget(), constraints=["overspend"], refinement_fraction=0.2, n_workers=0)


def test_info_values_as_objectives_and_constraints():
    record = GenerationRecord(2, np.array([0, 0, 1]), np.zeros(3), np.ones(3),
                              info={"k": np.array([1.0, 3.0, 0.0]), "v": np.array([0.0, 0.5, 0.0])})
    np.testing.assert_allclose(InfoMean("k", name="tasks")(record), [2.0, 0.0])
    np.testing.assert_allclose(InfoConstraint("v")(record), [0.25, 0.0])
    with pytest.raises(ValueError, match="must be >= 0"):
        InfoConstraint("v")(GenerationRecord(1, np.array([0]), np.zeros(1), np.ones(1), info={"v": np.array([-1.0])}))
    with pytest.raises(ValueError, match="every episode end"):
        InfoMean("k")(GenerationRecord(1, np.array([0]), np.zeros(1), np.ones(1), info={"k": np.array([np.nan])}))


def test_the_run_directory_keeps_every_genomes_violation(tmp_path):
    import json

    model = MENTOR(PushWithABudget(), constraints=["overspend"], seed=1, population_size=12, n_workers=0,
                   run_dir=tmp_path / "run")
    model.learn(n_generations=2)
    lines = [json.loads(line) for line in (tmp_path / "run" / "generations.jsonl").read_text().splitlines()]
    violation = np.array(lines[-1]["genome_violation"])
    assert violation.shape == (12,) and (violation >= 0).all()
    feasible = violation == 0
    assert lines[-1]["constraints"]["feasible_share"] == feasible.mean()
    # Constrained ranks: every feasible genome ranks before every infeasible one (this
    # seed's generation holds both, so the comparison is never vacuous).
    ranks = np.array(lines[-1]["genome_ranks"])
    assert feasible.any() and (~feasible).any()
    assert ranks[feasible].max() < ranks[~feasible].min()
