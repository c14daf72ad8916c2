import os
import sys

import pytest
import yaml

# Rendering tests run headless.
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture
def tiny_hyperparams(tmp_path):
    """A hyperparameter folder with tiny PPO, SAC and MENTOR entries (``TINY``), for fast baseline runs."""
    # Imported here, not at the top: the other tests need not import the baselines.
    from tests.baselines_fixtures import TINY

    folder = tmp_path / "hyperparams"
    folder.mkdir()
    for algo, entries in TINY.items():
        (folder / f"{algo}.yml").write_text(yaml.safe_dump(entries))
    return folder


@pytest.fixture
def fake_clock(monkeypatch):
    """``time.perf_counter`` as a clock the test drives: it reads ``clock["now"]`` and moves
    on by ``clock["tick"]`` seconds at every reading, so a run under a time budget stops
    after a fixed number of readings, however fast the machine is."""
    clock = {"now": 100.0, "tick": 0.0}

    def perf_counter():
        clock["now"] += clock["tick"]
        return clock["now"]

    monkeypatch.setattr("time.perf_counter", perf_counter)
    return clock
