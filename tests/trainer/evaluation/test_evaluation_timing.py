"""Every generation says where its evaluation's seconds went (``evaluation_split``)."""

import pytest

from tests.models import small_model


@pytest.mark.parametrize("env, workers", [("CartPole-v1", 0), ("CartPole-v1", 2), ("mentor/SwarmNavigation-v0", 0)])
def test_the_evaluation_split_adds_up_to_the_processes_time(env, workers):
    model = small_model(env, n_workers=workers)
    model.learn(n_generations=1)
    model.close()
    split = model.history[-1]["evaluation_split"]
    assert split["processes"] == max(workers, 1)
    parts = ("env", "forward", "bookkeeping", "idle")
    assert all(split[k] >= 0 for k in parts) and split["env"] > 0 and split["forward"] > 0
    # The parts are the processes' whole time over the evaluation's wall clock.
    assert sum(split[k] for k in parts) == pytest.approx(split["processes"] * split["wall"], rel=1e-6, abs=1e-9)
    assert 0 < split["env_share"] <= 1
