"""The seeded behaviour fingerprint: short seeded runs give the numbers committed in
``tests/data/fingerprint.json`` (``python -m tests.fingerprint --write`` regenerates it when
a change is meant to alter results)."""

import pytest

from tests import fingerprint


@pytest.mark.parametrize("name", list(fingerprint.RUNS))
def test_a_seeded_run_gives_the_committed_numbers(name):
    stored = fingerprint.load()
    assert name in stored, f"{name} is not in {fingerprint.FINGERPRINT_FILE}: run python -m tests.fingerprint --write"
    result = fingerprint.fingerprint([name])[name]
    if result["digest"] != stored[name]["digest"]:
        where = fingerprint.first_difference(stored[name]["summary"], result["summary"])
        pytest.fail(f"the seeded run {name!r} differs from the committed fingerprint at {where}; if the change is "
                    "meant to alter results, regenerate with python -m tests.fingerprint --write and say why")


def test_the_digest_sees_a_changed_number_and_ignores_timings():
    summary = {"history": [{"ep_rew_mean": 1.5, "eval_seconds": 0.1}], "num_timesteps": 10}
    same = {"history": [{"ep_rew_mean": 1.5, "eval_seconds": 9.9}], "num_timesteps": 10}
    moved = {"history": [{"ep_rew_mean": 1.5000001, "eval_seconds": 0.1}], "num_timesteps": 10}
    assert fingerprint.digest(summary) == fingerprint.digest(same)
    assert fingerprint.digest(summary) != fingerprint.digest(moved)
    assert fingerprint.first_difference(fingerprint._canonical(summary), fingerprint._canonical(moved)) == \
        ".history[0].ep_rew_mean: 1.5 != 1.5000001"
