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
