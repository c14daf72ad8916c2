"""The validation pick: recent champions replayed on episodes of their own, the best kept."""

import numpy as np
import pytest

import mentor_envs  # noqa: F401  (registers the navigation ids)
from mentor_trainer import MENTOR
from mentor_trainer.evaluation.assessment import evaluate_seeded
from mentor_trainer.run.validation import ChampionArchive, pick_champion, validation_generator
from tests.models import SMALL, genome_arrays, history_without_times

PICK = dict(validation_champions=3, validation_episodes=4)


def pendulum(seed=0, **kwargs):
    return MENTOR("Pendulum-v1", seed=seed, **{**SMALL, "population_size": 10, **kwargs})


def test_pick_is_the_recent_champion_with_the_best_mean_on_its_own_seeded_episodes():
    model = pendulum(seed=2, **PICK)
    model.learn(n_generations=5)
    report = model.validation
    assert report["champion_generations"] == [3, 4, 5]
    means = np.array(report["means"])
    picked = report["champion_generations"].index(report["picked_generation"])
    assert means[picked] == means.max()
    assert genome_arrays(model.best_genome) == genome_arrays(model.champions.genomes[picked])
    assert model.best_fitness == pytest.approx(means.max())

    # The means are real returns on episodes seeded from (seed, generation): replaying each
    # champion alone, one env per seed, gives them back.
    seeds = validation_generator(2, 5).integers(0, 2**31 - 1, size=4)
    for genome, mean in zip(model.champions.genomes, means, strict=True):
        model.best_genome = genome
        assert evaluate_seeded(model, "Pendulum-v1", seeds).mean_return == pytest.approx(mean, rel=1e-4)
    assert model.validation_timesteps == report["env_steps"] == 3 * 4 * 200
    model.close()


def test_pick_changes_neither_the_training_run_nor_its_step_count():
    plain, picking = pendulum(seed=4), pendulum(seed=4, **PICK)
    plain.learn(n_generations=4)
    picking.learn(n_generations=4)
    assert history_without_times(plain) == history_without_times(picking)
    assert plain.num_timesteps == picking.num_timesteps
    assert [genome_arrays(g) for g in plain.population] == [genome_arrays(g) for g in picking.population]
    assert plain.validation is None and plain.validation_timesteps == 0
    # Without the pick the final genome is the last generation's best.
    assert genome_arrays(plain.best_genome) == genome_arrays(picking.champions.genomes[-1])


def test_resumed_run_picks_what_the_unbroken_run_picks(tmp_path):
    unbroken = pendulum(seed=7, **PICK)
    unbroken.learn(n_generations=5)

    first = pendulum(seed=7, **PICK)
    first.learn(n_generations=2)
    first.save(tmp_path / "ckpt.zip")
    resumed = MENTOR.load(tmp_path / "ckpt.zip")
    assert resumed.champions.generations == [1, 2]
    assert [genome_arrays(g) for g in resumed.champions.genomes] == [genome_arrays(g) for g in first.champions.genomes]
    assert resumed.validation == first.validation and resumed.validation_timesteps == first.validation_timesteps
    resumed.learn(n_generations=3, reset_num_timesteps=False)

    assert history_without_times(resumed) == history_without_times(unbroken)
    assert resumed.validation["means"] == unbroken.validation["means"]
    assert genome_arrays(resumed.best_genome) == genome_arrays(unbroken.best_genome)
    # The resumed run validated twice (2 champions at generation 2, 3 at 5): its count says so.
    assert resumed.validation_timesteps == first.validation_timesteps + unbroken.validation_timesteps == 4000


def test_pick_on_a_scenario_suite_uses_the_performance_objective():
    model = MENTOR(
        "mentor/SwarmNavigation-v0", preset="thesis-swarm", objectives=["performance"], seed=0, population_size=6,
        episodes_per_genome=2, top_extra_episodes=2, validation_champions=2, validation_episodes=5,
    )
    model.learn(n_generations=2)
    assert model.validation["champion_generations"] == [1, 2]
    # Distinct train-suite scenarios drawn by the validation generator; each mean is the
    # champion's mean f (info["performance"]) on them, not its return.
    rng = validation_generator(0, 2)
    rng.integers(0, 2**31 - 1, size=5)
    scenarios = rng.choice(20, size=5, replace=False)
    for genome, mean in zip(model.champions.genomes, model.validation["means"], strict=True):
        model.best_genome = genome
        replay = evaluate_seeded(model, "mentor/SwarmNavigation-v0", np.arange(5), env_kwargs=model.env_kwargs,
                                 scenarios=scenarios.tolist(), info_keys=("performance",))
        assert replay.info["performance"].mean() == pytest.approx(mean, rel=1e-5)
        assert replay.returns.mean() != pytest.approx(mean)
    model.close()


def test_pick_on_held_out_layouts_replays_the_top_genomes_of_each_generation_on_the_validation_suite():
    model = MENTOR(
        "mentor/SwarmNavigation-v0", preset="thesis-swarm", objectives=["performance"], seed=1, population_size=8,
        episodes_per_genome=2, top_fraction=0.5, top_extra_episodes=2, validation_champions=2,
        validation_per_generation=3, validation_scenarios="validation", validation_episodes=40, n_workers=0,
    )
    model.learn(n_generations=2)
    report = model.validation
    # The 3 best of each of the last 2 generations' top groups, best first within each.
    assert report["champion_generations"] == [1, 1, 1, 2, 2, 2] and report["scenarios"] == "validation"
    last = model.history[-1]
    assert genome_arrays(model.champions.genomes[3]) != genome_arrays(model.champions.genomes[4])
    picked_genome = model.best_genome
    # Every one of the 40 validation scenarios once (deterministic envs: the seeds do not
    # matter); each mean is the candidate's mean f there, and the best is the policy.
    for genome, mean in zip(model.champions.genomes, report["means"], strict=True):
        model.best_genome = genome
        replay = evaluate_seeded(model, "mentor/SwarmNavigation-v0", np.arange(40),
                                 env_kwargs={**model.env_kwargs, "scenarios": "validation"},
                                 scenarios=list(range(40)), info_keys=("performance",))
        assert replay.info["performance"].mean() == pytest.approx(mean, rel=1e-5)
    picked = pick_champion(report["means"])  # ties (an elite archived twice) go to the last
    assert genome_arrays(picked_genome) == genome_arrays(model.champions.genomes[picked])
    assert model.best_fitness == pytest.approx(max(report["means"]))
    assert last["generation"] == 2 and model.validation_timesteps == report["env_steps"] > 0
    model.close()


def test_validation_scenarios_is_checked_before_any_work():
    with pytest.raises(ValueError, match="validation_scenarios.*scenarios"):
        MENTOR("mentor/SwarmNavigation-v0", validation_champions=2, validation_scenarios="no-such-suite", n_workers=0)
    with pytest.raises(ValueError, match="validation_scenarios needs an env given by id"):
        MENTOR("CartPole-v1", validation_champions=2, validation_scenarios="validation", n_workers=0)
    with pytest.raises(ValueError, match="validation_scenarios must be None or the name"):
        MENTOR("mentor/SwarmNavigation-v0", validation_scenarios=3, n_workers=0)


@pytest.mark.parametrize("kwargs, match", [
    (dict(validation_per_generation=0), "validation_per_generation"),
    (dict(validation_champions=-1), "validation_champions"),
    (dict(validation_episodes=0), "validation_episodes"),
    (dict(validation_champions=2.5), "validation_champions"),
])
def test_bad_validation_settings_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MENTOR("CartPole-v1", n_workers=0, **kwargs)


def test_archive_keeps_the_newest_and_ties_go_to_the_first_archived():
    archive = ChampionArchive(2)
    model = MENTOR("CartPole-v1", n_workers=0, population_size=4)
    for generation, genome in enumerate(model.population[:3], start=1):
        archive.add(generation, genome)
    assert archive.generations == [2, 3] and len(archive) == 2
    assert archive.genomes[0] is not model.population[1]  # a copy
    # Several per generation, best first: the archive still holds the last 2 generations.
    archive.add(4, model.population[:2])
    archive.add(5, model.population[2:4])
    assert archive.generations == [4, 4, 5, 5] and archive.last_best_index == 2
    assert [genome_arrays(g) for g in archive.genomes] == [genome_arrays(g) for g in model.population[:4]]
    assert pick_champion([1.0, 3.0, 3.0, 2.0]) == 1   # the ranking rule: ties by index
    with pytest.raises(ValueError):
        pick_champion([])


def test_pick_is_logged_to_tensorboard(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = pendulum(seed=1, tensorboard_log=str(tmp_path), **PICK)
    model.learn(n_generations=3, tb_log_name="run")
    events = EventAccumulator(str(next(tmp_path.glob("run_*"))))
    events.Reload()
    picked = events.Scalars("validation/picked_generation")
    assert [p.value for p in picked] == [model.validation["picked_generation"]]
    assert events.Scalars("validation/picked_mean")[0].value == pytest.approx(max(model.validation["means"]), rel=1e-5)
    assert events.Scalars("validation/env_steps")[0].value == model.validation_timesteps
    model.close()


def swarm_with_held_out_pick(seed=0, **kwargs):
    return MENTOR(
        "mentor/SwarmNavigation-v0", preset="thesis-swarm", objectives=["performance"], seed=seed,
        population_size=6, episodes_per_genome=2, top_fraction=0.5, top_extra_episodes=2, n_workers=0,
        validation_champions=2, validation_per_generation=2, validation_scenarios="validation",
        validation_episodes=40, **kwargs,
    )


def test_resumed_run_with_several_champions_per_generation_picks_what_the_unbroken_run_picks(tmp_path):
    unbroken = swarm_with_held_out_pick(seed=3)
    unbroken.learn(n_generations=3)
    first = swarm_with_held_out_pick(seed=3)
    first.learn(n_generations=1)
    first.save(tmp_path / "ckpt.zip")
    resumed = MENTOR.load(tmp_path / "ckpt.zip")
    assert resumed.config.validation_per_generation == 2 and resumed.config.validation_scenarios == "validation"
    assert resumed.champions.generations == [1, 1]
    resumed.learn(n_generations=2, reset_num_timesteps=False)
    assert unbroken.validation["champion_generations"] == resumed.validation["champion_generations"] == [2, 2, 3, 3]
    assert resumed.validation["means"] == unbroken.validation["means"]
    assert resumed.validation["picked_index"] == unbroken.validation["picked_index"]
    assert genome_arrays(resumed.best_genome) == genome_arrays(unbroken.best_genome)
    for model in (unbroken, first, resumed):
        model.close()


def test_an_error_during_the_pick_surfaces_as_it_is_and_the_pick_env_is_closed(monkeypatch):
    model = swarm_with_held_out_pick()

    class BrokenRunner:
        closed = False

        def run(self, *args, **kwargs):
            raise RuntimeError("the validation env broke")

        def close(self):
            BrokenRunner.closed = True

    import mentor_trainer.evaluation.scoring as scoring

    monkeypatch.setattr(scoring, "open_runner", lambda *args, **kwargs: BrokenRunner())
    with pytest.raises(RuntimeError, match="the validation env broke"):
        model.learn(n_generations=1)
    assert BrokenRunner.closed
    model.close()


def test_a_held_out_pick_that_cannot_apply_is_refused_before_workers_linger():
    import multiprocessing

    with pytest.raises(ValueError, match="validation_scenarios needs an env"):
        MENTOR("CartPole-v1", validation_champions=2, validation_scenarios="validation", n_workers=2)
    assert multiprocessing.active_children() == []


def test_a_model_with_the_held_out_pick_loads_with_an_env_that_has_no_suite_to_pick_on(tmp_path):
    from mentor_envs.navigation import NavigationEnv

    model = swarm_with_held_out_pick()
    model.learn(n_generations=1)
    model.save(tmp_path / "swarm.zip")
    env = NavigationEnv(robot="swarm_robot", include_pose=False)  # no spec: it cannot be made again
    with pytest.warns(UserWarning, match="a validation pick of this model runs on the training suite"):
        loaded = MENTOR.load(tmp_path / "swarm.zip", env=env)
    obs, _ = env.reset(options={"scenario": 0})
    assert loaded.predict(obs)[0].tolist() == model.predict(obs)[0].tolist()
    loaded.close()
    model.close()
