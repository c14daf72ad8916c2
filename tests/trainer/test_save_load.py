"""A model's state as a plain dict, the files written from it, and files written before.

tests/data holds models saved by an earlier version of the trainer (file format 1) and
what that version measured of them: their predictions and, for the CartPole
checkpoint, two more generations of training.
"""

import io
import json
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mentor_envs  # noqa: F401  (registers the navigation ids)
from mentor_trainer import MENTOR
from mentor_trainer.evaluation.network import compile_population
from mentor_trainer.method.genome import Genome
from mentor_trainer.serialization import FORMAT_VERSION, read_state, save_state
from tests.models import genome_arrays, history_without_times, small_model

DATA = Path(__file__).resolve().parents[1] / "data"
EXPECTED = json.loads((DATA / "format1-expected.json").read_text())


def test_get_state_is_plain_data_and_a_copy():
    model = small_model(validation_champions=2, validation_episodes=2)
    model.learn(n_generations=2)
    state = model.get_state()
    assert {"config", "population", "registry", "niches", "schedule_state", "rng_state", "history",
            "champions", "best_genome"} <= set(state)
    assert state["generation"] == 2 and len(state["population"]) == 16
    assert all(isinstance(g, Genome) for g in state["population"])
    # Changing the state changes nothing of the model.
    before = genome_arrays(model.population[0])
    next(iter(state["population"][0].connections.values())).weight += 1.0
    state["history"].clear()
    state["registry"]["splits"].append([999, [999]])
    assert genome_arrays(model.population[0]) == before and len(model.history) == 2
    assert [999, [999]] not in model.registry.state_dict()["splits"]
    model.close()


def test_from_state_continues_the_run_as_the_model_itself_would():
    model = small_model(seed=8)
    model.learn(n_generations=2)
    copy = MENTOR.from_state(model.get_state())
    for m in (model, copy):
        m.learn(n_generations=2, reset_num_timesteps=False)
    assert history_without_times(copy) == history_without_times(model)
    assert [genome_arrays(g) for g in copy.population] == [genome_arrays(g) for g in model.population]
    assert copy.rng.bit_generator.state == model.rng.bit_generator.state
    model.close(), copy.close()


def test_setting_best_genome_replaces_the_policy():
    model = small_model()
    model.learn(n_generations=1)
    obs = np.random.default_rng(3).uniform(-1, 1, size=(64, 4)).astype(np.float32)
    first = model.predict(obs)[0]  # compiles the policy network
    other = max(model.population, key=lambda g: g.key)
    model.best_genome = other
    network = compile_population([other], model.layout, max_nodes=model.config.max_nodes)
    expected = model.action_adapter(network.select(np.zeros(64, dtype=np.int64)).forward(model.observation_adapter(obs)))
    assert np.array_equal(model.predict(obs)[0], expected)
    assert not np.array_equal(expected, first)  # another genome: other actions (can fail if not)
    model.close()


def test_save_state_writes_the_model_format_and_read_state_reads_it_back(tmp_path):
    model = small_model()
    model.learn(n_generations=1)
    path = save_state(model.get_state(), tmp_path / "state")
    assert path.name == "state.zip"
    with zipfile.ZipFile(path) as archive:
        assert sorted(archive.namelist()) == ["arrays.npz", "mentor.json"]
        assert json.loads(archive.read("mentor.json"))["format_version"] == FORMAT_VERSION
    state = read_state(path)
    assert state["generation"] == 1 and state["best_fitness"] == model.best_fitness
    assert [genome_arrays(g) for g in state["population"]] == [genome_arrays(g) for g in model.population]
    assert state["env"]["observation_space"] == model.observation_space
    model.close()


def test_a_file_without_the_later_keys_loads_with_their_starting_values(tmp_path):
    model = small_model(validation_champions=2, validation_episodes=2)
    model.learn(n_generations=2)
    good = model.save(tmp_path / "good.zip")
    old = tmp_path / "old.zip"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(old, "w") as dst:
        payload = json.loads(src.read("mentor.json"))
        for key in ("schedule_state", "champion_generations", "validation", "validation_timesteps", "refinement",
                    "preset"):
            payload.pop(key)
        dst.writestr("mentor.json", json.dumps(payload))
        with np.load(io.BytesIO(src.read("arrays.npz"))) as npz:
            arrays = {k: npz[k] for k in npz.files if not k.startswith("champions/")}
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)
        dst.writestr("arrays.npz", buffer.getvalue())
    loaded = MENTOR.load(old)
    assert len(loaded.champions) == 0 and loaded.validation is None and loaded.validation_timesteps == 0
    assert loaded.stage == 1 and loaded.refinement is None and loaded.preset is None
    assert [genome_arrays(g) for g in loaded.population] == [genome_arrays(g) for g in model.population]
    model.close(), loaded.close()


def test_a_model_saved_before_loads_and_predicts_as_it_did():
    expected = EXPECTED["cartpole"]
    model = MENTOR.load(DATA / "cartpole-format1.zip")
    assert model.generation == expected["generation"] and model.num_timesteps == expected["num_timesteps"]
    assert model.best_genome.key == expected["best_key"]
    assert [g.key for g in model.population] == expected["population_keys"]
    assert model.validation["picked_index"] == expected["validation_picked"]
    obs = np.asarray(expected["observations"], dtype=np.float32)
    assert model.predict(obs)[0].tolist() == expected["actions"]
    model.close()


def test_a_checkpoint_saved_before_resumes_as_it_did():
    expected = EXPECTED["cartpole_resumed"]
    model = MENTOR.load(DATA / "cartpole-format1.zip")
    model.learn(n_generations=2, reset_num_timesteps=False)
    assert json.loads(json.dumps(history_without_times(model))) == expected["history"]
    assert genome_arrays(model.best_genome) == expected["best"]
    assert model.validation["means"] == expected["validation_means"]
    model.close()


def test_a_dual_navigation_model_saved_before_keeps_its_stage_and_switch():
    expected = EXPECTED["swarm"]
    model = MENTOR.load(DATA / "swarm-dual-format1.zip")
    assert model.stage == expected["stage"] == 2 and model.generation == expected["generation"]
    assert model.get_state()["schedule_state"]["switch"] == expected["switch"]
    assert model.champions.generations == expected["champion_generations"]
    assert [g.key for g in model.population] == expected["population_keys"]
    assert model.predict(np.asarray(expected["observations"], dtype=np.float32))[0].tolist() == expected["actions"]
    model.close()


def test_load_refuses_a_state_for_other_spaces_and_unknown_options(tmp_path):
    model = small_model()
    model.learn(n_generations=1)
    state = model.get_state()
    with pytest.raises(ValueError, match="spaces"):
        MENTOR.from_state(state, env=gym.make("Acrobot-v1"))
    with pytest.raises(ValueError, match="unknown arguments"):
        MENTOR.from_state(state, seed=3)
    model.close()
