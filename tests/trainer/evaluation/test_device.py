"""The ``device=`` setting: where the batched forward pass and the experience MSTs run."""

import gymnasium as gym
import numpy as np
import pytest
import torch

from mentor_trainer import MENTOR
from mentor_trainer.config import MENTORConfig
from tests.models import history_without_times

CUDA = torch.cuda.is_available()


def test_an_unknown_device_is_a_value_error_naming_it():
    with pytest.raises(ValueError, match="device"):
        MENTORConfig(device="quantum")
    with pytest.raises(ValueError, match="device"):
        MENTORConfig(device=0)


@pytest.mark.skipif(CUDA, reason="checks the error on a machine without CUDA")
def test_cuda_without_a_gpu_is_a_value_error_that_says_so():
    with pytest.raises(ValueError, match="no CUDA device"):
        MENTOR("CartPole-v1", device="cuda", population_size=4)


def test_the_cpu_device_named_gives_the_default_run():
    runs = []
    for extra in ({}, {"device": "cpu"}):
        model = MENTOR("CartPole-v1", population_size=8, episodes_per_genome=2, top_extra_episodes=1, n_workers=0,
                       seed=4, objectives=["return", "experience"], schedule="dual", **extra)
        model.learn(n_generations=2)
        assert model.device == torch.device("cpu")
        runs.append(history_without_times(model))
        model.close()
    assert runs[0] == runs[1]


def test_a_loaded_model_runs_on_the_cpu_unless_told_otherwise(tmp_path):
    model = MENTOR("CartPole-v1", population_size=4, episodes_per_genome=1, top_extra_episodes=0, n_workers=0, seed=1)
    model.learn(n_generations=1)
    path = model.save(tmp_path / "m.zip")
    assert MENTOR.load(path).device == torch.device("cpu")
    # A model saved on a machine with a GPU: its device is not restored (it would be a
    # ValueError here), an explicit one is.
    state = model.get_state()
    state["config"] = {**state["config"], "device": "cuda:3"}
    assert MENTOR.from_state(state).device == torch.device("cpu")
    with pytest.raises(ValueError, match="device"):
        MENTOR.from_state(state, device="quantum")


@pytest.mark.skipif(not CUDA, reason="needs a CUDA device")
def test_a_cuda_run_matches_the_cpu_forward_to_float32_precision():
    env = gym.make("LunarLander-v3")
    runs = {}
    for device in ("cpu", "cuda"):
        model = MENTOR(env, population_size=16, episodes_per_genome=2, top_extra_episodes=1, seed=2, n_workers=0,
                       device=device)
        model.learn(n_generations=1)
        runs[device] = model
    obs = np.random.default_rng(0).normal(size=(64, 8)).astype(np.float32)
    from mentor_trainer.evaluation.network import compile_population

    genomes = runs["cpu"].population
    layout = runs["cpu"].layout
    cpu = compile_population(genomes, layout).forward(obs[: len(genomes)])
    gpu = compile_population(genomes, layout, device="cuda").forward(obs[: len(genomes)])
    assert gpu.device.type == "cpu"
    np.testing.assert_allclose(gpu.numpy(), cpu.numpy(), rtol=1e-5, atol=1e-6)
