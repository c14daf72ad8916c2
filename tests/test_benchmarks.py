"""The benchmarks' argument checks: a bad flag is refused before any run starts."""

import subprocess
import sys
from pathlib import Path

import pytest

GENERALIZATION = Path(__file__).resolve().parents[1] / "benchmarks" / "generalization.py"


def _generalization(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(GENERALIZATION), *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(
    "args, message",
    [
        # A test suite as the training suite would make the "unseen" columns a lie.
        (["--train-suite", "unseen"], "--train-suite: invalid choice: 'unseen'"),
        (["--train-suite", "unseen-large"], "--train-suite: invalid choice: 'unseen-large'"),
        # The training suite has one flag; env kwargs must not name it a second way.
        (["--env-kwargs", '{"scenarios": "train-large"}'], "--train-suite names the suite the runs train on"),
    ],
)
def test_generalization_refuses_a_test_suite_as_training_suite(args, message):
    result = _generalization("--seeds", "1", "--generations", "1", *args)
    assert result.returncode == 2
    assert message in result.stderr


GYM_QUALITY = GENERALIZATION.with_name("gym_quality.py")


@pytest.mark.parametrize("item", ["population_size", "1x=3", "=3"])
def test_gym_quality_refuses_a_setting_that_is_not_key_value(item):
    result = subprocess.run([sys.executable, str(GYM_QUALITY), "--tasks", "cartpole", "--set", item],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert "--set takes KEY=VALUE" in result.stderr


def test_gym_quality_reads_setting_values_as_json_or_text():
    from benchmarks.gym_quality import parse_settings

    assert parse_settings(["population_size=50", "refinement_fraction=0.3", "initial_topology=minimal"]) == {
        "population_size": 50, "refinement_fraction": 0.3, "initial_topology": "minimal"}
