"""What a policy sees and does: predict on one or a batch of observations, observation
scaling, sensor proximities, action squashing."""


import gymnasium as gym
import numpy as np
import pytest

from mentor_trainer import MENTOR
from tests.models import history_without_times, small_model


def test_predict_single_and_batched_and_load_round_trip(tmp_path):
    model = small_model()
    model.learn(n_generations=2)
    env = gym.make("CartPole-v1")
    obs, _ = env.reset(seed=0)
    action, state = model.predict(obs, deterministic=True)
    assert state is None and env.action_space.contains(int(action))
    batch = np.stack([obs, obs * 0.5, obs * -1])
    actions, _ = model.predict(batch)
    assert actions.shape == (3,)
    assert actions[0] == action
    path = model.save(tmp_path / "model")  # SB3 adds .zip
    assert path.name == "model.zip"
    loaded = MENTOR.load(tmp_path / "model")
    assert np.array_equal(loaded.predict(batch)[0], actions)
    assert loaded.num_timesteps == model.num_timesteps and loaded.generation == 2


def test_box_actions_are_squashed_into_bounds():
    model = small_model("Pendulum-v1", episodes_per_genome=1, top_extra_episodes=0)
    model.learn(n_generations=1)
    obs = np.random.default_rng(0).normal(size=(50, 3)).astype(np.float32) * 100
    actions, _ = model.predict(obs)
    assert actions.shape == (50, 1)
    assert np.all(actions >= -2.0) and np.all(actions <= 2.0)


def test_action_squashing_tanh_clip_or_linear():
    import torch
    from gymnasium import spaces

    from mentor_trainer.evaluation.spaces import ActionAdapter

    space = spaces.Box(np.array([-1.0, 0.0, -np.inf]), np.array([1.0, 4.0, np.inf]), dtype=np.float32)
    outputs = torch.tensor([[0.5, -3.0, 7.0], [-2.0, 2.5, -9.0]])
    clipped = ActionAdapter(space, "clip")(outputs)
    # Inside the bounds the raw output, outside the bound; an infinite bound passes it.
    assert np.allclose(clipped, [[0.5, 0.0, 7.0], [-1.0, 2.5, -9.0]])
    squashed = ActionAdapter(space)(outputs)  # "tanh" by default
    assert np.allclose(squashed[:, 0], np.tanh([0.5, -2.0]))
    assert np.allclose(squashed[:, 1], (np.tanh([-3.0, 2.5]) + 1) / 2 * 4)
    linear = ActionAdapter(space, "linear")(outputs)
    # [-1, 1] onto the bounds, clipped outside: 0.5 -> 3/4 of [-1, 1]; 2.5 -> the top of [0, 4].
    assert np.allclose(linear, [[0.5, 0.0, 7.0], [-1.0, 4.0, -9.0]])
    assert np.allclose(ActionAdapter(space, "linear")(torch.tensor([[0.0, 0.0, 0.0]]))[0, :2], [0.0, 2.0])
    # A saturated output is the bound itself, never a float32 ulp past it.
    odd = spaces.Box(np.array([-4.005762100219727, 0.1, 0.3], dtype=np.float32),
                     np.array([2.338179349899292, 1.0, 0.7], dtype=np.float32))  # low + span > high in float32
    for squashing in ("linear", "tanh"):  # tanh(20) is 1.0 in float32
        extremes = ActionAdapter(odd, squashing)(torch.tensor([[20.0, 20.0, 20.0], [-20.0, -20.0, -20.0]]))
        assert np.array_equal(extremes[0], odd.high) and np.array_equal(extremes[1], odd.low), squashing
    with pytest.raises(ValueError, match="action_squashing must be one of"):
        ActionAdapter(space, "sigmoid")
    with pytest.raises(ValueError, match="action_squashing"):
        MENTOR("Pendulum-v1", action_squashing="none", n_workers=0)


def test_clipped_actions_in_training_predict_and_the_saved_model(tmp_path):
    model = small_model("Pendulum-v1", episodes_per_genome=1, top_extra_episodes=0, action_squashing="clip")
    model.learn(n_generations=1)
    obs = np.random.default_rng(0).normal(size=(50, 3)).astype(np.float32) * 100
    actions, _ = model.predict(obs)
    assert np.all(np.abs(actions) <= 2.0)
    from mentor_trainer.evaluation.network import compile_population

    network = compile_population([model.best_genome], model.layout, max_nodes=model.config.max_nodes)
    raw = network.select(np.zeros(50, dtype=np.int64)).forward(model.observation_adapter(obs))
    assert np.allclose(actions, np.clip(raw.numpy(), -2.0, 2.0))  # tanh would give 2 tanh(raw)
    model.save(tmp_path / "clip.zip")
    loaded = MENTOR.load(tmp_path / "clip.zip")
    assert loaded.config.action_squashing == "clip"
    assert np.array_equal(loaded.predict(obs)[0], actions)


def test_observation_scaling_maps_finite_bounds_to_unit_interval():
    from gymnasium import spaces

    from mentor_trainer.evaluation.spaces import ObservationAdapter

    space = spaces.Box(np.array([0.0, -2.0, -np.inf]), np.array([4.0, 10.0, np.inf]), dtype=np.float32)
    adapter = ObservationAdapter(space, "bounds")
    obs = np.array([[0.0, -2.0, 7.0], [4.0, 10.0, -3.0], [1.0, 4.0, 0.0]], dtype=np.float32)
    expected = np.array([[-1.0, -1.0, 7.0], [1.0, 1.0, -3.0], [-0.5, 0.0, 0.0]])
    assert np.allclose(adapter(obs), expected, atol=1e-6)
    assert np.array_equal(ObservationAdapter(space)(obs), obs)  # "none" is the identity


def test_proximity_encoding_spreads_the_near_field_and_leaves_other_inputs_to_the_scaling():
    from gymnasium import spaces

    from mentor_trainer.evaluation.spaces import PROXIMITY_LENGTH, ObservationAdapter

    # Two 4 m sensors, then a signal in [0, 10]: the layout of a navigation observation.
    space = spaces.Box(np.zeros(3, np.float32), np.array([4.0, 4.0, 10.0], np.float32), dtype=np.float32)
    c = 4.0 * PROXIMITY_LENGTH
    obs = np.array([[0.0, 4.0, 5.0], [c * np.log(2.0), 0.2, 0.0], [0.4, 2.0, 10.0]], dtype=np.float32)
    before = obs.copy()
    inputs = ObservationAdapter(space, "bounds", "proximity", n_sensors=2)(obs)
    assert np.array_equal(obs, before)  # the caller's observations are not written into
    assert inputs[0, 0] == pytest.approx(1.0) and inputs[0, 1] == pytest.approx(-1.0, abs=1e-3)
    assert inputs[1, 0] == pytest.approx(0.0, abs=1e-6)
    # 0.2 m and 0.4 m from an obstacle: 0.1 apart on the linear map, 0.44 apart here.
    assert inputs[1, 1] - inputs[2, 0] == pytest.approx(2 * (np.exp(-0.4) - np.exp(-0.8)), abs=1e-6)
    assert np.allclose(inputs[:, 2], [0.0, -1.0, 1.0])  # the signal keeps the bounds scaling
    unscaled = ObservationAdapter(space, "none", "proximity", n_sensors=2)(obs)
    assert np.allclose(unscaled[:, :2], inputs[:, :2]) and np.array_equal(unscaled[:, 2], obs[:, 2])
    with pytest.raises(ValueError, match="sensor_encoding"):
        ObservationAdapter(space, "bounds", "proximity", n_sensors=0)
    with pytest.raises(ValueError, match="sensor_encoding"):
        ObservationAdapter(space, "bounds", "sonar", n_sensors=2)


def test_proximity_encoding_reaches_the_workers_and_is_kept_by_save(tmp_path):
    nav = dict(env="mentor/SwarmNavigation-v0", episodes_per_genome=2, top_extra_episodes=0, population_size=12,
               env_kwargs={"include_pose": False})
    workers = small_model(**{**nav, "n_workers": 2}, sensor_encoding="proximity", observation_scaling="bounds")
    workers.learn(n_generations=2)
    inline = small_model(**nav, sensor_encoding="proximity", observation_scaling="bounds")
    inline.learn(n_generations=2)
    distance = small_model(**nav, observation_scaling="bounds")
    distance.learn(n_generations=2)
    assert history_without_times(workers) == history_without_times(inline)
    assert history_without_times(workers) != history_without_times(distance)
    env = gym.make("mentor/SwarmNavigation-v0", include_pose=False)
    obs = np.stack([env.reset(seed=k)[0] for k in range(16)])
    loaded = MENTOR.load(inline.save(tmp_path / "proximity"))
    assert loaded.config.sensor_encoding == "proximity"
    assert np.array_equal(loaded.predict(obs)[0], inline.predict(obs)[0])
    workers.close(), inline.close(), distance.close()


def test_observation_scaling_is_used_in_workers_and_kept_by_save(tmp_path):
    # CartPole's bounds are finite for 2 of its 4 entries: scaling changes the inputs.
    scaled = small_model(observation_scaling="bounds", n_workers=2)
    scaled.learn(n_generations=2)
    inline = small_model(observation_scaling="bounds")
    inline.learn(n_generations=2)
    plain = small_model()
    plain.learn(n_generations=2)
    assert history_without_times(scaled) == history_without_times(inline)
    assert history_without_times(scaled) != history_without_times(plain)
    obs = np.random.default_rng(1).uniform(-0.2, 0.2, size=(64, 4)).astype(np.float32)
    loaded = MENTOR.load(scaled.save(tmp_path / "scaled"))
    assert loaded.config.observation_scaling == "bounds"
    assert np.array_equal(loaded.predict(obs)[0], scaled.predict(obs)[0])
    scaled.close(), inline.close(), plain.close()


def test_action_squashing_is_used_in_workers_and_the_vector_runner():
    pendulum = dict(episodes_per_genome=1, top_extra_episodes=0)
    clipped = small_model("Pendulum-v1", action_squashing="clip", n_workers=2, **pendulum)
    clipped.learn(n_generations=2)
    inline = small_model("Pendulum-v1", action_squashing="clip", **pendulum)
    inline.learn(n_generations=2)
    squashed = small_model("Pendulum-v1", **pendulum)
    squashed.learn(n_generations=2)
    assert history_without_times(clipped) == history_without_times(inline)
    assert history_without_times(clipped) != history_without_times(squashed)
    clipped.close(), inline.close(), squashed.close()
    import mentor_envs  # noqa: F401  (registers the navigation ids)

    navigation = MENTOR("mentor/SwarmNavigation-v0", action_squashing="clip", population_size=2)
    assert navigation.action_adapter.squashing == "clip"
    navigation.close()
