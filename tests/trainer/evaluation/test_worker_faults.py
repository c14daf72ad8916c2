"""A worker process that dies is survived: the process pool starts it again and runs its
shard again, so the run equals the unbroken one; a worker that keeps dying ends the run
with an error that names the worker and the generation and says how to go on."""

import os

import pytest

from mentor_trainer import MENTOR
from mentor_trainer.evaluation.workers import SHARD_ATTEMPTS, WorkerLost
from tests import faulty_envs  # noqa: F401  (registers the faulty envs)
from tests.faulty_envs import exits
from tests.models import same_run, small_model

ENV = "tests/ExitingCartPole-v0"


def test_a_worker_process_killed_during_a_generation_changes_nothing(tmp_path):
    env_kwargs = {"folder": str(tmp_path), "exits": 2, "driver_pid": os.getpid()}
    unbroken = small_model(ENV, seed=7, env_kwargs=env_kwargs)
    unbroken.learn(n_generations=2)
    model = small_model(ENV, seed=7, env_kwargs=env_kwargs, n_workers=2)
    try:
        model.learn(n_generations=2)
    finally:
        model.close()
    assert exits(tmp_path) == ["exit-0", "exit-1"]  # a worker did die, twice
    assert same_run(unbroken, model)


def test_a_worker_that_keeps_dying_names_itself_and_the_generation_and_the_run_goes_on_from_a_save(tmp_path):
    # The workers start dying in the second generation (the first resets 40 episodes).
    env_kwargs = {"folder": str(tmp_path), "exits": SHARD_ATTEMPTS, "driver_pid": os.getpid(), "start_after": 45}
    model = small_model(ENV, seed=3, env_kwargs=env_kwargs, n_workers=1)
    with pytest.raises(WorkerLost, match=r"worker process 0 died 3 times.*in generation 2\..*after generation 1.*"
                                         r"reset_num_timesteps=False") as caught:
        model.learn(n_generations=3)
    assert caught.value.worker == "worker process 0"
    assert model.generation == 1
    path = model.save(tmp_path / "after-1.zip")
    model.close()
    resumed = MENTOR.load(path, n_workers=0)   # in this process the env never exits
    resumed.learn(n_generations=2, reset_num_timesteps=False)
    unbroken = small_model(ENV, seed=3, env_kwargs=env_kwargs)
    unbroken.learn(n_generations=3)
    assert same_run(unbroken, resumed)


@pytest.mark.parametrize("env", ["mentor/SwarmNavigation-v0", "CartPole-v1"])
@pytest.mark.parametrize("backend", [dict(n_workers=0), dict(n_workers=2), dict(backend="ray", ray_actors=1)])
def test_a_bad_env_keyword_is_a_clear_error_on_every_backend(env, backend):
    # Asked before any worker or actor starts: no Ray is needed to see it.
    with pytest.raises(TypeError, match="no_such_keyword"):
        MENTOR(env, env_kwargs={"no_such_keyword": 1}, **backend)
