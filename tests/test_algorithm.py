"""The MENTOR API: SB3 names and meanings, determinism, resume, callbacks, errors."""

import json
import zipfile

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
    StopTrainingOnRewardThreshold,
)
from stable_baselines3.common.evaluation import evaluate_policy

from mentor_trainer import MENTOR
from mentor_trainer.presets import PRESET_GENERATIONS, resolve_preset
from mentor_trainer.serialization import FORMAT_VERSION

SMALL = dict(population_size=16, episodes_per_genome=2, top_extra_episodes=2, top_fraction=0.25, n_workers=0)


def small_model(env="CartPole-v1", seed=0, **kwargs):
    return MENTOR(env, seed=seed, **{**SMALL, **kwargs})


def history_without_times(model):
    drop = {"eval_seconds", "generation_seconds", "steps_per_second", "time_split"}
    return [{k: v for k, v in h.items() if k not in drop} for h in model.history]


def genome_arrays(genome):
    return {k: v.tolist() for k, v in genome.to_arrays().items()}


def test_learn_counts_generations_and_timesteps():
    model = small_model()
    model.learn(n_generations=3)
    assert model.generation == 3 and len(model.history) == 3
    assert model.num_timesteps == sum(h["env_steps"] for h in model.history) > 0
    assert len(model.population) == 16
    first = model.history[0]
    assert first["episodes"] == 16 * 2 + 4 * 2  # everyone 2 episodes, the top quarter 2 more
    model.learn(total_timesteps=500)
    assert model.num_timesteps >= 500  # the budget restarts at 0 (reset_num_timesteps=True)
    model.close()


def test_same_seed_same_run_and_other_seed_differs():
    a, b, c = small_model(seed=3), small_model(seed=3), small_model(seed=4)
    for m in (a, b, c):
        m.learn(n_generations=3)
    assert history_without_times(a) == history_without_times(b)
    assert genome_arrays(a.best_genome) == genome_arrays(b.best_genome)
    assert history_without_times(a) != history_without_times(c)


def test_worker_processes_give_the_same_run_as_in_process():
    inline = small_model(seed=5)
    sharded = small_model(seed=5, n_workers=2)
    inline.learn(n_generations=2)
    sharded.learn(n_generations=2)
    assert sharded._env.runner.n_workers == 2
    assert history_without_times(inline) == history_without_times(sharded)
    sharded.close()


def test_navigation_episodes_split_over_worker_processes_give_the_same_run():
    from mentor_trainer.evaluation import ShardedRunner, VectorEnvRunner

    kwargs = dict(population_size=12, episodes_per_genome=4, top_extra_episodes=4, add_node_prob=0.5,
                  activation_mutation_prob=0.3, objectives=["performance", "experience"], schedule="dual")
    runs = []
    for workers in (1, 2):
        model = MENTOR("mentor/SwarmNavigation-v0", seed=3, n_workers=workers, **kwargs)
        model.learn(n_generations=4)
        runs.append(model)
    one, two = runs
    assert isinstance(one._env.runner, VectorEnvRunner)  # 0 or 1 worker: the native batched env in process
    assert isinstance(two._env.runner, ShardedRunner) and two._env.runner.n_workers == 2
    assert history_without_times(one) == history_without_times(two)
    assert genome_arrays(one.best_genome) == genome_arrays(two.best_genome)
    one.close()
    two.close()


def test_resume_from_checkpoint_ends_where_unbroken_run_ends(tmp_path):
    unbroken = small_model(seed=11)
    unbroken.learn(n_generations=4)

    first = small_model(seed=11)
    first.learn(n_generations=2)
    first.save(tmp_path / "ckpt.zip")
    resumed = MENTOR.load(tmp_path / "ckpt.zip", env="CartPole-v1")
    resumed.learn(n_generations=2, reset_num_timesteps=False)

    assert history_without_times(resumed) == history_without_times(unbroken)
    assert genome_arrays(resumed.best_genome) == genome_arrays(unbroken.best_genome)
    assert [genome_arrays(g) for g in resumed.population] == [genome_arrays(g) for g in unbroken.population]
    assert resumed.num_timesteps == unbroken.num_timesteps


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

    from mentor_trainer.spaces import ActionAdapter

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
    from mentor_trainer.network import compile_population

    network = compile_population([model.best_genome], model.layout, max_nodes=model.config.max_nodes)
    raw = network.select(np.zeros(50, dtype=np.int64)).forward(model.observation_adapter(obs))
    assert np.allclose(actions, np.clip(raw.numpy(), -2.0, 2.0))  # tanh would give 2 tanh(raw)
    model.save(tmp_path / "clip.zip")
    loaded = MENTOR.load(tmp_path / "clip.zip")
    assert loaded.config.action_squashing == "clip"
    assert np.array_equal(loaded.predict(obs)[0], actions)


def test_observation_scaling_maps_finite_bounds_to_unit_interval():
    from gymnasium import spaces

    from mentor_trainer.spaces import ObservationAdapter

    space = spaces.Box(np.array([0.0, -2.0, -np.inf]), np.array([4.0, 10.0, np.inf]), dtype=np.float32)
    adapter = ObservationAdapter(space, "bounds")
    obs = np.array([[0.0, -2.0, 7.0], [4.0, 10.0, -3.0], [1.0, 4.0, 0.0]], dtype=np.float32)
    expected = np.array([[-1.0, -1.0, 7.0], [1.0, 1.0, -3.0], [-0.5, 0.0, 0.0]])
    assert np.allclose(adapter(obs), expected, atol=1e-6)
    assert np.array_equal(ObservationAdapter(space)(obs), obs)  # "none" is the identity


def test_proximity_encoding_spreads_the_near_field_and_leaves_other_inputs_to_the_scaling():
    from gymnasium import spaces

    from mentor_trainer.spaces import PROXIMITY_LENGTH, ObservationAdapter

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
    assert navigation._env.runner.action_adapter.squashing == "clip"
    navigation.close()


def test_sb3_evaluate_policy_and_callbacks_work_unmodified(tmp_path):
    model = small_model()
    eval_env = gym.make("CartPole-v1")
    stop = StopTrainingOnRewardThreshold(reward_threshold=-1.0, verbose=0)  # stops at the first eval
    eval_cb = EvalCallback(eval_env, callback_on_new_best=stop, eval_freq=1, n_eval_episodes=2,
                           best_model_save_path=str(tmp_path / "best"), verbose=0)
    ckpt_cb = CheckpointCallback(save_freq=1, save_path=str(tmp_path / "ckpt"), name_prefix="mentor")
    model.learn(n_generations=5, callback=CallbackList([ckpt_cb, eval_cb]))
    assert model.generation == 1  # stopped by StopTrainingOnRewardThreshold after one generation
    assert eval_cb.best_mean_reward > 0
    assert (tmp_path / "best" / "best_model.zip").exists()
    checkpoints = list((tmp_path / "ckpt").glob("mentor_*_steps.zip"))
    assert len(checkpoints) == 1
    MENTOR.load(checkpoints[0])  # a checkpoint loads
    mean, std = evaluate_policy(model, model.get_env(), n_eval_episodes=3)
    assert mean > 0


def test_callback_on_step_fires_once_per_generation_and_can_stop():
    calls = []

    class Stopper(BaseCallback):
        def _on_step(self):
            calls.append((self.n_calls, self.num_timesteps, self.locals["stats"].generation))
            return self.n_calls < 3

    model = small_model()
    model.learn(n_generations=10, callback=Stopper())
    assert [c[0] for c in calls] == [1, 2, 3]
    assert [c[2] for c in calls] == [1, 2, 3]
    assert calls[-1][1] == model.num_timesteps
    assert model.generation == 3


def test_tensorboard_scalars_are_written(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = small_model(tensorboard_log=str(tmp_path))
    model.learn(n_generations=2, tb_log_name="run")
    run_dirs = list(tmp_path.glob("run_*"))
    assert len(run_dirs) == 1
    events = EventAccumulator(str(run_dirs[0]))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    for tag in ("objectives/best_return", "objectives/mean_return", "objectives/median_return", "niches/count",
                "niches/largest_share", "population/mean_complexity", "time/evaluations", "time/fps",
                "rollout/ep_rew_mean"):
        assert tag in tags, tag
    assert len(events.Scalars("objectives/best_return")) == 2
    assert "niches/sizes" in events.Tags()["images"]  # the niche-size figure of generation 1


def test_env_instance_and_progress_bar():
    env = gym.make("CartPole-v1")
    model = MENTOR(env, seed=0, **SMALL)
    model.learn(total_timesteps=300, progress_bar=True)
    assert model.num_timesteps >= 300
    assert model.get_env().num_envs == 1


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(env="NoSuchEnv-v0"), "env"),
        (dict(population_size=1), "population_size"),
        (dict(crossover_prob=1.5), "crossover_prob"),
        (dict(weight_mutation_prob=-0.1), "weight_mutation_prob"),
        (dict(preset="nope"), "preset"),
        (dict(schedule="triple"), "schedule"),
        (dict(objectives=["nope"]), "objectives"),
        (dict(initial_topology="dense"), "initial_topology"),
        (dict(seed=-1), "seed"),
        (dict(tournament_size=0), "tournament_size"),
        (dict(observation_scaling="zscore"), "observation_scaling"),
        (dict(stage2_selection="roulette"), "stage2_selection"),
        (dict(sensor_encoding="sonar"), "sensor_encoding"),
        (dict(sensor_encoding="proximity"), "sensor_encoding"),  # CartPole has no sensors
        (dict(unknown_option=3), "unknown"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(kwargs, match):
    env = kwargs.pop("env", "CartPole-v1")
    with pytest.raises(ValueError, match=match):
        MENTOR(env, **{"n_workers": 0, **kwargs})


def test_unsupported_spaces_are_rejected():
    class TupleObs(gym.Env):
        observation_space = gym.spaces.Tuple((gym.spaces.Discrete(2), gym.spaces.Discrete(2)))
        action_space = gym.spaces.Discrete(2)

    class MultiAction(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (2,))
        action_space = gym.spaces.MultiDiscrete([2, 2])

    with pytest.raises(ValueError, match="observation space"):
        MENTOR(TupleObs(), n_workers=0)
    with pytest.raises(ValueError, match="action space"):
        MENTOR(MultiAction(), n_workers=0)


def test_learn_rejects_bad_budgets():
    model = small_model()
    with pytest.raises(ValueError, match="total_timesteps"):
        model.learn(total_timesteps=0)
    with pytest.raises(ValueError, match="n_generations"):
        model.learn(n_generations=-2)
    with pytest.raises(ValueError, match="learn needs"):
        model.learn()


def test_bad_files_give_clear_errors(tmp_path):
    model = small_model()
    model.learn(n_generations=1)
    good = model.save(tmp_path / "good.zip")

    truncated = tmp_path / "truncated.zip"
    truncated.write_bytes(good.read_bytes()[:200])
    with pytest.raises(ValueError, match="truncated|not a MENTOR"):
        MENTOR.load(truncated)

    foreign = tmp_path / "foreign.zip"
    with zipfile.ZipFile(foreign, "w") as z:
        z.writestr("data", "{}")
    with pytest.raises(ValueError, match="not a MENTOR"):
        MENTOR.load(foreign)

    newer = tmp_path / "newer.zip"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(newer, "w") as dst:
        payload = json.loads(src.read("mentor.json"))
        payload["format_version"] = FORMAT_VERSION + 1
        dst.writestr("mentor.json", json.dumps(payload))
        dst.writestr("arrays.npz", src.read("arrays.npz"))
    with pytest.raises(ValueError, match="newer"):
        MENTOR.load(newer)

    with pytest.raises(ValueError, match="spaces"):
        MENTOR.load(good, env="Acrobot-v1")
    with pytest.raises(FileNotFoundError):
        MENTOR.load(tmp_path / "missing.zip")


def test_loading_never_unpickles(tmp_path):
    """An object array (which only pickle can restore) in the file is refused."""
    import io

    model = small_model()
    model.learn(n_generations=1)
    good = model.save(tmp_path / "good.zip")
    evil = tmp_path / "evil.zip"
    buffer = io.BytesIO()
    np.savez(buffer, **{"population/keys": np.array([object()], dtype=object)})
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(evil, "w") as dst:
        dst.writestr("mentor.json", src.read("mentor.json"))
        dst.writestr("arrays.npz", buffer.getvalue())
    with pytest.raises(ValueError, match="non-numeric|damaged"):
        MENTOR.load(evil)


def test_save_is_atomic(tmp_path, monkeypatch):
    """A save that fails half-way leaves the previous file intact and no temp file."""
    model = small_model()
    model.learn(n_generations=1)
    path = model.save(tmp_path / "model.zip")
    before = path.read_bytes()

    import mentor_trainer.serialization as serialization

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(serialization.json, "dumps", boom)
    with pytest.raises(RuntimeError):
        model.save(path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["model.zip"]


def test_thesis_preset_alias_follows_the_env():
    model = MENTOR("LunarLander-v3", preset="thesis", population_size=4, n_workers=0)
    assert model.preset == "thesis-lunarlander" and model.config.weight_mutation_prob == 0.085
    with pytest.raises(ValueError, match="thesis"):
        MENTOR("CartPole-v1", preset="thesis", n_workers=0)


def test_tuned_preset_alias_follows_the_env():
    model = MENTOR("LunarLander-v3", preset="tuned", population_size=4, n_workers=0)
    assert model.preset == "tuned-lunarlander"
    assert model.config.initial_topology == "minimal" and model.config.validation_champions == 12
    assert all(g.num_hidden == 0 for g in model.population)
    model = MENTOR("Pendulum-v1", preset="tuned", population_size=4, n_workers=0)
    assert model.config.hidden_alpha == 3.0 and model.config.episodes_per_genome == 6
    model = MENTOR("LunarLanderContinuous-v3", preset="tuned", n_workers=0)
    assert model.preset == "tuned-lunarlander-continuous" and len(model.population) == 30
    with pytest.raises(ValueError, match="tuned"):
        MENTOR("CartPole-v1", preset="tuned", n_workers=0)


def test_tuned_navigation_presets_are_the_thesis_hyperparameters_on_narrower_moves_proximities_and_the_held_out_pick():
    import dataclasses
    import math

    import mentor_envs  # noqa: F401  (registers the navigation ids)

    for env_id, thesis, longest in (("mentor/UGVNavigation-v0", "thesis-ugv", 1.0),
                                    ("mentor/SwarmNavigation-v0", "thesis-swarm", 0.04)):
        tuned = MENTOR(env_id, preset="tuned", n_workers=0)
        reference = MENTOR(env_id, preset=thesis, n_workers=0)
        assert tuned.preset == resolve_preset("tuned", env_id) != thesis
        suite_size = 80 if "UGV" in env_id else 40
        # The UGV's stage 2 selects by tournament and its run ends with the weight refinement's
        # final mean (both measured there only); the Swarm-robot's as the thesis does, unrefined.
        ugv = "UGV" in env_id
        stage2 = "tournament" if ugv else "rank_proportionate"
        # The refinement's candidates run on fresh draws of 80 scenarios from "train-large".
        refinement = dict(refinement_fraction=1 / 3, refinement_result="mean", refinement_scenarios="train-large",
                          refinement_episodes=80) if ugv else {}
        assert tuned.config == dataclasses.replace(
            reference.config, action_squashing="clip", sensor_encoding="proximity", validation_champions=5,
            validation_per_generation=10, validation_scenarios="validation", validation_episodes=suite_size,
            stage2_selection=stage2, **refinement)
        # Its budget: the thesis's 50 generations, then the refinement's third.
        assert PRESET_GENERATIONS[tuned.preset] == (75 if ugv else 50)
        assert round((1 - tuned.config.refinement_fraction) * PRESET_GENERATIONS[tuned.preset]) == 50
        assert tuned.observation_adapter.proximity_sensors == tuned.n_sensors == (8 if "UGV" in env_id else 3)
        assert reference.observation_adapter.proximity_sensors == 0
        assert tuned.action_space.high.tolist() == pytest.approx([math.pi / 2, longest])
        assert reference.action_space.high[0] == pytest.approx(math.pi)
        assert tuned.observation_space.shape == reference.observation_space.shape  # no pose either
        # The user's env kwargs still win over the preset's.
        wide = MENTOR(env_id, preset="tuned", env_kwargs={"rotate_range": [-3.0, 3.0]}, n_workers=0)
        assert wide.action_space.high.tolist() == pytest.approx([3.0, longest])
        for model in (tuned, reference, wide):
            model.close()
    # A user with a training suite of their own can refine on it instead of train-large.
    own = MENTOR("mentor/UGVNavigation-v0", preset="tuned", refinement_scenarios=None, refinement_episodes=None,
                 n_workers=0)
    assert (own.config.refinement_scenarios, own.config.refinement_episodes) == (None, None)
    assert own.config.refinement_fraction == pytest.approx(1 / 3)
    own.close()
    # With an env instance the preset cannot change the env: said, not silently ignored.
    with pytest.warns(UserWarning, match="apply only when env is an id"):
        MENTOR(gym.make("mentor/UGVNavigation-v0"), preset="tuned-ugv", n_workers=0).close()


def test_presets_and_empty_start():
    model = MENTOR("CartPole-v1", preset="thesis-lunarlander", population_size=10, n_workers=0)
    assert model.config.weight_mutation_prob == 0.085 and model.config.population_size == 10
    minimal = small_model(initial_topology="minimal")
    assert all(g.num_hidden == 0 for g in minimal.population)
    prescribed = small_model()
    assert all(g.num_hidden == 3 for g in prescribed.population)  # round(sqrt(4 inputs * 2 outputs))


def test_navigation_action_ranges_travel_with_the_saved_model(tmp_path):
    import mentor_envs  # noqa: F401  (registers the navigation ids)

    ranges = {"rotate_range": [-1.5708, 1.5708], "translate_range": [0.01, 0.04]}
    model = MENTOR("mentor/SwarmNavigation-v0", preset="thesis-swarm", population_size=4, episodes_per_genome=2,
                   top_extra_episodes=1, n_workers=0, seed=0, env_kwargs=ranges)
    model.learn(n_generations=1)
    loaded = MENTOR.load(model.save(tmp_path / "narrow.zip"))
    assert loaded.env_kwargs == {"include_pose": False, **ranges}
    np.testing.assert_allclose(loaded.get_env().action_space.high, [1.5708, 0.04], rtol=1e-6)


def test_a_saved_navigation_model_loads_in_a_script_that_never_imported_mentor_envs(tmp_path):
    import subprocess
    import sys

    import mentor_envs  # noqa: F401  (this process trains it)

    path = tmp_path / "swarm.zip"
    model = MENTOR("mentor/SwarmNavigation-v0", preset="thesis-swarm", population_size=4, n_workers=0)
    model.save(path)
    model.close()
    code = (
        "import sys\n"
        "from mentor_trainer import MENTOR\n"
        "assert 'mentor_envs' not in sys.modules\n"
        f"model = MENTOR.load({str(path)!r})\n"
        "print(model.env_id, model.predict(model.observation_space.sample())[0].shape)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["mentor/SwarmNavigation-v0", "(2,)"]
