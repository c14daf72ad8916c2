"""``mentor compare`` on the energy task: MENTOR on its preset's schedule, PPO, SAC,
PPO-Lagrangian and the hand-written reference controller in one table, with task completion and the share of
episodes that kept the battery constraint, per suite."""

import json
import math

import pytest
import yaml

from baselines import compare
from baselines.policy_size import policy_size
from baselines.solar_reference import SolarReferenceController
from baselines.suites import evaluation_suites, suite_env_kwargs
from tests.baselines_fixtures import read_csv

SOLAR = "mentor/SolarExploration-v1"
#: Three-hour episodes (90 decisions) keep the end-to-end run short.
SHORT = {"episode_hours": 3.0}
TINY = {
    "ppo": {SOLAR: dict(n_envs=2, n_timesteps=128, policy="MlpPolicy", n_steps=64, batch_size=32, n_epochs=1)},
    "sac": {SOLAR: dict(n_timesteps=128, policy="MlpPolicy", learning_starts=32, batch_size=16, train_freq=8,
                        policy_kwargs={"net_arch": [8, 8]})},
    "mentor": {SOLAR: dict(preset="tuned-solar", population_size=4, episodes_per_genome=1, top_extra_episodes=0,
                           n_workers=0, validation_champions=1, validation_episodes=1)},
    "ppo-lag": {SOLAR: dict(n_envs=2, n_timesteps=128, policy="MlpPolicy", n_steps=64, batch_size=32, n_epochs=1,
                            cost_limit=0.0)},
}


@pytest.fixture
def solar_hyperparams(tmp_path):
    folder = tmp_path / "hyperparams"
    folder.mkdir()
    for algo, entries in TINY.items():
        (folder / f"{algo}.yml").write_text(yaml.safe_dump(entries))
    return folder


def test_solar_trains_on_the_train_suite_and_is_evaluated_on_its_report_suites():
    assert suite_env_kwargs(SOLAR, "train", SHORT) == {**SHORT, "scenarios": "train"}
    plans = evaluation_suites(SOLAR, 5, train_episodes=2)
    assert list(plans) == ["train", "validation", "unseen"]
    assert list(plans["train"]["scenarios"]) == [0, 1]
    assert list(plans["unseen"]["scenarios"]) == list(range(6))
    assert plans["unseen"]["env_kwargs"] == {"scenarios": "unseen"}


def test_mentor_takes_the_presets_own_schedule_on_the_solar_env():
    assert compare.mentor_schedule("mentor", SOLAR, "tuned-solar") == ("single", ["tasks", "map"])
    assert compare.mentor_schedule("mentor-multi", SOLAR, "tuned-solar") == ("multi", ["tasks", "map"])
    assert compare.skip_reason("mentor-dual", SOLAR, "tuned-solar") is not None
    assert compare.skip_reason("reference", SOLAR) is None
    assert "reference" in compare.skip_reason("reference", "Pendulum-v1")


def test_the_reference_controller_has_no_network():
    assert policy_size(SolarReferenceController()) == (0, 0)


def test_compare_on_the_solar_env_reports_tasks_and_the_constraint(tmp_path, solar_hyperparams):
    out = tmp_path / "cmp"
    algos = ["mentor", "ppo", "sac", "ppo-lag", "reference"]
    code = compare.main([
        "--env", SOLAR, "--algos", ",".join(algos), "--seeds", "1", "--budget-timesteps", "200",
        "--out", str(out), "--train-eval-episodes", "2", "--curve-points", "1", "--curve-episodes", "1",
        "--hyperparams", str(solar_hyperparams), "--env-kwargs", json.dumps(SHORT),
    ])
    assert code == 0
    summary = read_csv(out / "summary.csv")
    runs = read_csv(out / "runs.csv")
    assert [row["algo"] for row in summary] == algos
    assert [row["algo"] for row in runs] == algos
    columns = [f"{metric}_{suite}" for suite in ("train", "unseen")
               for metric in ("success", "task_completion", "constraint_held", "return")]
    for row, run in zip(summary, runs, strict=True):
        for column in columns:
            value = float(run[column])
            assert math.isfinite(value), (row["algo"], column)
            assert float(row[f"{column}_mean"]) == pytest.approx(value), (row["algo"], column)
            assert float(row[f"{column}_std"]) == 0.0
        assert 0.0 <= float(run["constraint_held_unseen"]) <= 1.0
        assert 0.0 <= float(run["task_completion_unseen"]) <= 1.0
    reference = next(r for r in runs if r["algo"] == "reference")
    assert float(reference["env_steps"]) == 0 and float(reference["flops"]) == 0
    mentor = next(r for r in runs if r["algo"] == "mentor")
    assert float(mentor["env_steps"]) > 0 and float(mentor["flops"]) > 0
    text = (out / "summary.md").read_text()
    assert "task completion unseen" in text and "constraint held unseen" in text
    assert "hand-written rule" in text
