"""Exported policies (mentor_trainer.export): the ONNX file, the .pt2 program and the torch
module give the actions ``predict`` gives, encoding and squashing included."""

import json
from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch

import mentor_envs  # noqa: F401  (registers mentor/... ids)
from mentor_trainer import MENTOR
from mentor_trainer.cli import main
from mentor_trainer.export import EXPORT_FORMATS, INPUT_NAME, METADATA_FILE, OUTPUT_NAME, export_policy
from mentor_trainer.method.genome import ACTIVATIONS, NodeKind
from mentor_trainer.method.variation import add_edge, add_node

#: Every IO setting of mentor_trainer.evaluation.spaces on some env: the robots' tuned presets (bounds
#: scaling, proximity sensors, clipped actions), tanh and linear squashing, a Discrete action.
ENVS = {
    "lunarlander": ("LunarLander-v3", None, {}),
    "pendulum": ("Pendulum-v1", None, {"observation_scaling": "bounds", "action_squashing": "linear"}),
    "ugv": ("mentor/UGVNavigation-v0", "tuned", {}),
    "swarm": ("mentor/SwarmNavigation-v0", "tuned", {}),
    "solar": ("mentor/SolarExploration-v1", "tuned", {}),
}
#: float32 precision: these networks, several layers of sin, gauss and step, already move
#: predict's own output by about this much when an input moves by one float32 ulp.
RTOL, ATOL = 1e-5, 1e-5
EPISODE_STEPS = 150


def grown_model(env_id, preset=None, **hyperparameters):
    """A model whose best genome has hidden nodes of every activation, several layers deep."""
    model = MENTOR(env_id, preset=preset, seed=0, n_workers=0, population_size=4, **hyperparameters)
    genome = model.population[0].copy()
    rng = np.random.default_rng(0)
    for i in range(10):
        add_node(rng, genome, model.registry, i % len(ACTIVATIONS))
        add_edge(rng, genome, model.registry, 1.0)
    model.best_genome = genome
    return model


def observations(model, n, seed):
    space = model.observation_space
    space.seed(seed)
    return np.stack([space.sample() for _ in range(n)]).reshape(n, -1).astype(np.float32)


def assert_same_actions(actual, expected):
    if np.issubdtype(np.asarray(expected).dtype, np.integer):
        assert actual.dtype == np.int64
        np.testing.assert_array_equal(actual, expected)
    else:
        assert actual.dtype == np.float32
        np.testing.assert_allclose(actual, expected.reshape(actual.shape), rtol=RTOL, atol=ATOL)


@pytest.fixture(scope="module", params=sorted(ENVS))
def exported(request, tmp_path_factory):
    env_id, preset, hyperparameters = ENVS[request.param]
    model = grown_model(env_id, preset, **hyperparameters)
    folder = tmp_path_factory.mktemp(request.param)
    onnx_path = model.export(folder / "policy.onnx")
    pt2_path = model.export(folder / "policy.pt2", format="pt2")
    runtime = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    extra = {METADATA_FILE: ""}
    program = torch.export.load(str(pt2_path), extra_files=extra).module()
    yield SimpleNamespace(name=request.param, model=model, onnx=onnx_path, program=program, runtime=runtime,
                          pt2_metadata=json.loads(extra[METADATA_FILE]))
    model.close()


def test_the_genomes_are_deep_and_mixed(exported):
    genome = exported.model.best_genome
    hidden = {n.activation for n in genome.nodes.values() if n.kind == NodeKind.HIDDEN}
    assert genome.depth() > 2 and len(hidden) >= 6
    assert exported.model.policy_module().depth == genome.depth()


def test_the_onnx_file_is_valid_with_the_documented_names(exported):
    proto = onnx.load(str(exported.onnx))
    onnx.checker.check_model(proto, full_check=True)
    assert [i.name for i in proto.graph.input] == [INPUT_NAME]
    assert [o.name for o in proto.graph.output] == [OUTPUT_NAME]
    batch = proto.graph.input[0].type.tensor_type.shape.dim[0]
    assert batch.dim_param and not batch.HasField("dim_value")  # a dynamic batch size
    if exported.model.action_adapter.discrete:
        assert "ArgMax" in {node.op_type for node in proto.graph.node}


def test_both_files_say_which_env_and_settings_they_are_for(exported):
    model = exported.model
    onnx_metadata = {p.key: p.value for p in onnx.load(str(exported.onnx)).metadata_props}
    for metadata in (onnx_metadata, exported.pt2_metadata):
        assert metadata["mentor.env_id"] == model.env_id
        assert metadata["mentor.action_space"] == str(model.action_space)
        assert metadata["mentor.observation_scaling"] == model.config.observation_scaling
        assert metadata["mentor.sensor_encoding"] == model.config.sensor_encoding
        assert metadata["mentor.action_squashing"] == model.config.action_squashing
        assert int(metadata["mentor.depth"]) == model.best_genome.depth()


@pytest.mark.parametrize("batch", [1, 256])
def test_onnxruntime_gives_the_actions_of_predict(exported, batch):
    obs = observations(exported.model, batch, seed=batch)
    expected, _ = exported.model.predict(obs.reshape(batch, *exported.model.observation_space.shape))
    (actions,) = exported.runtime.run([OUTPUT_NAME], {INPUT_NAME: obs})
    assert len(actions) == batch
    assert_same_actions(actions, expected)


@pytest.mark.parametrize("batch", [1, 256])
def test_the_pt2_program_and_the_module_give_the_actions_of_predict(exported, batch):
    obs = observations(exported.model, batch, seed=batch + 1)
    expected, _ = exported.model.predict(obs.reshape(batch, *exported.model.observation_space.shape))
    with torch.no_grad():
        assert_same_actions(exported.program(torch.from_numpy(obs)).numpy(), expected)
        assert_same_actions(exported.model.policy_module()(torch.from_numpy(obs)).numpy(), expected)


def _episode(model, act, seed):
    env = gym.make(model.env_id, **model.env_kwargs)
    obs, _ = env.reset(seed=seed)
    actions, total = [], 0.0
    for _ in range(EPISODE_STEPS):
        action = act(obs)
        actions.append(action)
        obs, reward, terminated, truncated, _ = env.step(action)
        total += float(reward)
        if terminated or truncated:
            break
    env.close()
    return np.array(actions), total


def test_an_episode_with_onnxruntime_is_the_episode_of_predict(exported):
    model, runtime = exported.model, exported.runtime

    def onnx_action(obs):
        (action,) = runtime.run([OUTPUT_NAME], {INPUT_NAME: np.asarray(obs, dtype=np.float32).reshape(1, -1)})
        return action[0] if model.action_adapter.discrete else action[0].reshape(model.action_space.shape)

    def predicted(obs):
        return model.predict(obs)[0]

    onnx_actions, onnx_return = _episode(model, onnx_action, seed=7)
    predict_actions, predict_return = _episode(model, predicted, seed=7)
    assert len(onnx_actions) == len(predict_actions) > 1
    assert_same_actions(onnx_actions.reshape(len(onnx_actions), -1), predict_actions.reshape(len(predict_actions), -1))
    assert onnx_return == pytest.approx(predict_return, rel=1e-5, abs=1e-5)


def test_a_discrete_observation_is_one_hot_encoded_inside(tmp_path):
    model = grown_model("FrozenLake-v1")
    try:
        states = np.arange(model.observation_space.n)
        expected, _ = model.predict(states)
        assert len(set(expected.tolist())) > 1  # the states lead to different actions
        inputs = torch.as_tensor(states, dtype=torch.float32).reshape(-1, 1)  # [B, 1]: the integer observation
        program = torch.export.load(str(model.export(tmp_path / "lake.pt2", format="pt2"))).module()
        for policy in (model.policy_module(), program):
            np.testing.assert_array_equal(policy(inputs).numpy(), expected)
    finally:
        model.close()


# --- the command and bad input ----------------------------------------------------------------
@pytest.fixture(scope="module")
def lander(tmp_path_factory):
    model = grown_model("LunarLander-v3")
    path = model.save(tmp_path_factory.mktemp("lander") / "model.zip")
    yield model, path
    model.close()


def test_mentor_export_writes_beside_the_model_by_default(lander, capsys):
    model, path = lander
    assert main(["export", str(path), "--format", "pt2"]) == 0
    written = path.with_suffix(".pt2")
    assert f"wrote {written}" in capsys.readouterr().out
    obs = observations(model, 64, seed=3)
    actions = torch.export.load(str(written)).module()(torch.from_numpy(obs)).numpy()
    np.testing.assert_array_equal(actions, model.predict(obs)[0])
    assert [p.name for p in path.parent.iterdir() if p.name.startswith(".")] == []  # no temporary file left


def test_mentor_export_says_what_is_wrong(lander, capsys, tmp_path):
    _, path = lander
    assert main(["export", str(path), "--out", str(tmp_path / "missing" / "policy.onnx")]) == 2
    assert "path must be in an existing folder" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["export", str(path), "--format", "tflite"])
    assert "invalid choice: 'tflite'" in capsys.readouterr().err


def test_bad_arguments_are_value_errors_naming_them(lander, tmp_path):
    model, _ = lander
    with pytest.raises(ValueError, match=r"format must be one of \('onnx', 'pt2'\), got 'tflite'"):
        model.export(tmp_path / "policy.onnx", format="tflite")
    with pytest.raises(ValueError, match="path must be in an existing folder"):
        model.export(tmp_path / "missing" / "policy.onnx")
    with pytest.raises(ValueError, match="path must name a file"):
        model.export(tmp_path, format="pt2")
    fresh = MENTOR("CartPole-v1", seed=0, n_workers=0, population_size=4)
    try:
        with pytest.raises(ValueError, match="model has no best genome yet"):
            fresh.export(tmp_path / "policy.pt2", format="pt2")
        with pytest.raises(ValueError, match="model has no best genome yet"):
            fresh.policy_module()
    finally:
        fresh.close()
    assert list(tmp_path.iterdir()) == []
    assert EXPORT_FORMATS == ("onnx", "pt2")


def test_onnx_without_its_packages_says_what_to_install(lander, tmp_path, monkeypatch):
    model, _ = lander
    monkeypatch.setitem(__import__("sys").modules, "onnxscript", None)
    with pytest.raises(ImportError, match=r'pip install -e "\.\[export\]"'):
        export_policy(model, tmp_path / "policy.onnx")
    assert list(tmp_path.iterdir()) == []
