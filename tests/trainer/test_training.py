"""Training: budgets, determinism over seeds and worker processes, resume, bad arguments."""


import gymnasium as gym
import pytest

from mentor_trainer import MENTOR
from tests.models import SMALL, genome_arrays, history_without_times, small_model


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
    assert sharded.runner.n_workers == 2
    assert history_without_times(inline) == history_without_times(sharded)
    sharded.close()


def test_navigation_episodes_split_over_worker_processes_give_the_same_run():
    from mentor_trainer.evaluation.episodes import VectorEnvRunner
    from mentor_trainer.evaluation.process_pool import ShardedRunner

    kwargs = dict(population_size=12, episodes_per_genome=4, top_extra_episodes=4, add_node_prob=0.5,
                  activation_mutation_prob=0.3, objectives=["performance", "experience"], schedule="dual")
    runs = []
    for workers in (1, 2):
        model = MENTOR("mentor/SwarmNavigation-v0", seed=3, n_workers=workers, **kwargs)
        model.learn(n_generations=4)
        runs.append(model)
    one, two = runs
    assert isinstance(one.runner, VectorEnvRunner)  # 0 or 1 worker: the native batched env in process
    assert isinstance(two.runner, ShardedRunner) and two.runner.n_workers == 2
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


def test_an_objectives_setup_sees_the_whole_model(tmp_path):
    from mentor_trainer.method.objectives import EpisodeReturn

    seen = {}

    class Watching(EpisodeReturn):
        def setup(self, model):
            seen["run_dir"], seen["logger"] = model.run_dir, model.logger

    model = small_model(objectives=[Watching()], run_dir=tmp_path / "run")
    assert seen["run_dir"] == tmp_path / "run" and seen["logger"] is not None
    model.close()
