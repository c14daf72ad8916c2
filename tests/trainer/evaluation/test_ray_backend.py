"""The Ray backend: the same runs as the local backend on any number of actors, an actor
killed mid-generation changes nothing, env errors are reported, settings are checked."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from gymnasium.envs.classic_control.cartpole import CartPoleEnv

from mentor_trainer import MENTOR
from mentor_trainer.evaluation.ray_backend import RayRunner, _Connection, shard_layout
from tests import faulty_envs  # noqa: F401  (registers the faulty envs)
from tests.faulty_envs import exits
from tests.models import same_run, small_model

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def ray_instance():
    """One local Ray of 2 CPUs for every test that asks for it, shut down after the last
    (the module's tests). Models find it initialised, so
    they join it and never shut it down."""
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False)
    yield ray
    ray.shutdown()


def test_shards_depend_on_the_request_only():
    assert [len(s) for s in shard_layout(70, 32)] == [24, 23, 23]
    assert np.array_equal(np.concatenate(shard_layout(70, 32)), np.arange(70))
    assert shard_layout(0, 32) == []


def test_ray_runs_equal_the_local_run_on_single_envs_with_one_and_two_actors(ray_instance):
    local = small_model(seed=5)
    local.learn(n_generations=2)
    for actors in (1, 2):
        model = small_model(seed=5, backend="ray", ray_actors=actors, ray_shard_episodes=6)
        try:
            model.learn(n_generations=2)
            assert isinstance(model.runner, RayRunner) and model.runner.n_actors == actors
            assert same_run(local, model)
        finally:
            model.close()
        assert ray_instance.is_initialized()  # the user's Ray outlives the model


NAVIGATION = dict(population_size=12, episodes_per_genome=4, top_extra_episodes=4, add_node_prob=0.5,
                  activation_mutation_prob=0.3, objectives=["performance", "experience"], schedule="dual")


def test_ray_run_equals_the_local_run_on_a_navigation_env(ray_instance):
    local = MENTOR("mentor/SwarmNavigation-v0", seed=3, n_workers=0, **NAVIGATION)
    ray = MENTOR("mentor/SwarmNavigation-v0", seed=3, backend="ray", ray_actors=2, ray_shard_episodes=10, **NAVIGATION)
    try:
        local.learn(n_generations=2)
        ray.learn(n_generations=2)
        assert ray.runner.native_vector
        assert same_run(local, ray)
    finally:
        local.close()
        ray.close()


def test_with_sensor_noise_the_run_is_the_same_on_one_and_two_actors(ray_instance):
    runs = []
    for actors in (1, 2):
        model = MENTOR("mentor/SwarmNavigation-v0", seed=4, env_kwargs={"sensor_noise": 0.01}, backend="ray",
                       ray_actors=actors, ray_shard_episodes=10, **NAVIGATION)
        try:
            model.learn(n_generations=1)
        finally:
            model.close()
        runs.append(model)
    assert same_run(*runs)


def test_an_actor_killed_during_a_generation_changes_nothing(ray_instance, tmp_path):
    # Two exits of the one actor: the first is met by Ray's restart and retry, the second,
    # past the restarts, by a fresh actor that the shards are sent to again.
    env_kwargs = {"folder": str(tmp_path), "exits": 2, "driver_pid": os.getpid()}
    unbroken = small_model("tests/ExitingCartPole-v0", seed=7, env_kwargs=env_kwargs)
    unbroken.learn(n_generations=2)
    model = small_model("tests/ExitingCartPole-v0", seed=7, env_kwargs=env_kwargs, backend="ray", ray_actors=1,
                        ray_shard_episodes=6)
    try:
        model.learn(n_generations=2)
    finally:
        model.close()
    assert exits(tmp_path) == ["exit-0", "exit-1"]  # the actor did exit, twice
    assert same_run(unbroken, model)


def test_an_env_error_in_an_actor_is_reported(ray_instance):
    model = small_model("tests/RaisingCartPole-v0", backend="ray", ray_actors=1)
    try:
        with pytest.raises(RuntimeError, match="an env raised in a Ray actor: ValueError: the cart left the track"):
            model.learn(n_generations=1)
    finally:
        model.close()


def test_more_actors_than_the_cluster_has_cpus_is_refused(ray_instance):
    model = small_model(backend="ray", ray_actors=3)
    try:
        with pytest.raises(ValueError, match="ray_actors must be at most the Ray cluster's 2 CPUs"):
            model.learn(n_generations=1)
    finally:
        model.close()


@pytest.mark.parametrize("setting, message", [
    ({"backend": "spark"}, "backend must be one of"),
    ({"backend": "ray", "ray_address": ""}, "ray_address must be None"),
    ({"backend": "ray", "ray_address": "head-node"}, "ray_address must be None"),
    ({"backend": "ray", "ray_address": 6379}, "ray_address must be None"),
    ({"backend": "ray", "ray_actors": 0}, "ray_actors must be an integer >= 1"),
    ({"backend": "ray", "ray_shard_episodes": 0}, "ray_shard_episodes must be an integer >= 1"),
])
def test_bad_backend_settings_are_refused(setting, message):
    with pytest.raises(ValueError, match=message):
        small_model(**setting)


def test_without_ray_installed_the_error_says_how_to_install_it(monkeypatch):
    import importlib.util

    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "ray" else find_spec(name, *a))
    with pytest.raises(ImportError, match=r'pip install -e "\.\[ray\]"'):
        small_model(backend="ray")


def test_an_env_without_a_spec_is_refused():
    with pytest.raises(ValueError, match='backend="ray" needs an env id or an env made by gymnasium.make'):
        small_model(CartPoleEnv(), backend="ray")


def test_a_saved_ray_model_loads_with_its_backend_and_starts_no_actors(tmp_path):
    model = small_model(backend="ray", ray_address="auto", ray_actors=2)
    path = model.save(tmp_path / "model")
    model.close()
    loaded = MENTOR.load(path)
    try:
        assert (loaded.config.backend, loaded.config.ray_address, loaded.config.ray_actors) == ("ray", "auto", 2)
        assert loaded.runner.n_actors == 0  # actors start with the first episodes, never to predict
        loaded.predict(np.zeros(4, dtype=np.float32))
    finally:
        loaded.close()


def test_a_ray_the_trainer_started_is_shut_down_by_the_last_runner_to_close(monkeypatch):
    ray = pytest.importorskip("ray")
    calls = []
    monkeypatch.setattr(ray, "is_initialized", lambda: bool(calls) and calls[-1] != "shutdown")
    monkeypatch.setattr(ray, "init", lambda **kwargs: calls.append("init"))
    monkeypatch.setattr(ray, "shutdown", lambda: calls.append("shutdown"))
    _Connection.acquire(None)
    _Connection.acquire(None)  # a second runner joins the Ray the first one started
    _Connection.release()
    assert calls == ["init"]
    _Connection.release()
    assert calls == ["init", "shutdown"]


def test_the_package_and_the_command_line_import_no_ray():
    code = ("import sys\nimport mentor_trainer\nfrom mentor_trainer.cli import main\ntry:\n    main(['train', '--help'])\n"
            "except SystemExit:\n    pass\nassert 'ray' not in sys.modules, 'ray imported'\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert result.returncode == 0, result.stderr


def test_the_native_vector_env_is_picked_by_the_catalog_and_a_bad_env_keyword_is_an_error():
    # Both before any actor starts: the runner's constructor asks, and builds a probe env.
    assert RayRunner("mentor/SwarmNavigation-v0", {}).native_vector
    assert not RayRunner("CartPole-v1", {}).native_vector  # a vector env that always autoresets
    with pytest.raises(TypeError, match="NavigationVectorEnv.*no_such_keyword"):
        RayRunner("mentor/SwarmNavigation-v0", {"no_such_keyword": 1})
