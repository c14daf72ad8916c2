"""Weight refinement: CMA-ES on the best genome's weights after the generations."""

import json

import numpy as np
import pytest

import mentor_envs  # noqa: F401  (registers the navigation ids)
from mentor_trainer import MENTOR
from mentor_trainer.method.genome import ACTIVATION_IDS, GenomeLayout, InnovationRegistry, initial_genome
from mentor_trainer.run.refinement import SNAPSHOT_EVERY, WeightSearch
from tests.models import SMALL, genome_arrays, small_model


def a_genome(seed=0):
    layout = GenomeLayout(3, 2)
    registry = InnovationRegistry(layout.first_hidden_id)
    hidden = [registry.reserve_node(), registry.reserve_node()]
    return initial_genome(0, layout, registry, hidden, np.random.default_rng(seed), hidden_activation=ACTIVATION_IDS["tanh"],
                          output_activation=ACTIVATION_IDS["tanh"], weight_init_std=1.0)


def test_the_search_moves_the_weights_toward_the_optimum_and_keeps_the_topology():
    start = a_genome()
    keys = sorted(k for k, c in start.connections.items() if c.enabled)
    target = np.linspace(-1.0, 1.0, len(keys))
    search = WeightSearch(start, sigma=0.3, popsize=10, rng=np.random.default_rng(1), weight_limit=8.0)
    x0 = np.array([start.connections[k].weight for k in keys])
    for _ in range(60):
        xs = search.ask()
        search.tell(np.array([-np.sum((x - target) ** 2) for x in xs]))
    assert np.sum((search.mean - target) ** 2) < 0.01 * np.sum((x0 - target) ** 2)
    assert search.best_fitness == pytest.approx(-np.sum((search.best_weights - target) ** 2))
    refined = search.genome(search.mean, key=5)
    assert refined.key == 5
    assert set(refined.connections) == set(start.connections)
    assert {n: (g.kind, g.activation) for n, g in refined.nodes.items()} == {
        n: (g.kind, g.activation) for n, g in start.nodes.items()}
    assert [refined.connections[k].weight for k in keys] == pytest.approx(search.mean.tolist())
    # The start genome itself is never changed.
    assert [start.connections[k].weight for k in keys] == x0.tolist()
    labels = [label for label, _ in search.candidates()]
    assert labels == ["start"] + [f"mean@{i}" for i in range(SNAPSHOT_EVERY, 60, SNAPSHOT_EVERY)] + ["mean@60", "best"]


def test_the_search_draws_only_from_its_own_generator():
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    runs = []
    for _ in range(2):
        search = WeightSearch(a_genome(), sigma=0.2, popsize=6, rng=np.random.default_rng(9), weight_limit=8.0)
        for _ in range(5):
            xs = search.ask()
            search.tell(np.array([-np.abs(x).sum() for x in xs]))
        runs.append(search.mean.copy())
    np.testing.assert_array_equal(runs[0], runs[1])
    np.testing.assert_array_equal(np.random.get_state()[1], before)


def test_weights_are_clipped_to_the_limit_and_bad_tells_are_refused():
    search = WeightSearch(a_genome(), sigma=0.2, popsize=4, rng=np.random.default_rng(0), weight_limit=1.5)
    far = np.full(search.n_weights, 10.0)
    assert max(abs(c.weight) for c in search.genome(far, key=1).connections.values() if c.enabled) == 1.5
    search.ask()
    with pytest.raises(ValueError, match="one fitness per asked candidate"):
        search.tell(np.zeros(3))


def test_learn_gives_the_generations_their_share_and_the_refinement_the_rest(tmp_path):
    model = small_model(seed=3, refinement_fraction=0.25, refinement_popsize=6, run_dir=tmp_path / "run")
    model.learn(n_generations=8)
    assert model.generation == 6
    report = model.refinement
    assert report["after_generation"] == 6 and report["iterations"] >= 1
    assert report["popsize"] == 6 and report["episodes_per_candidate"] == SMALL["episodes_per_genome"] + 2
    generation_steps = sum(h["env_steps"] for h in model.history)
    assert model.num_timesteps == generation_steps + report["env_steps"]
    # About two generations' worth of steps (an iteration stops once more than half of
    # the next would overrun).
    per_generation = generation_steps / 6
    assert 1.0 * per_generation < report["env_steps"] < 3.5 * per_generation
    assert [h["iteration"] for h in report["history"]] == list(range(1, report["iterations"] + 1))
    # Without a pick the final genome is the best candidate evaluated, the start included.
    assert report["validation_means"] is None
    assert report["picked"] in ("start", "best")
    assert model.best_fitness == max(report["start_fitness"], report["best_fitness"])
    assert json.loads((tmp_path / "run" / "refinement.json").read_text()) == json.loads(json.dumps(report))
    model.close()


def test_a_seed_reproduces_a_refined_run():
    runs = []
    for _ in range(2):
        model = small_model(seed=5, refinement_fraction=0.5, refinement_popsize=4)
        model.learn(n_generations=4)
        runs.append((genome_arrays(model.best_genome), model.num_timesteps, model.refinement["history"]))
        model.close()
    assert runs[0] == runs[1]


def test_the_refined_policy_starts_from_the_picked_genome_and_the_pick_sees_its_candidates():
    model = small_model("Pendulum-v1", seed=2, population_size=10, validation_champions=3, validation_episodes=4,
                        refinement_fraction=0.5, refinement_popsize=4)
    model.learn(n_generations=6)
    assert model.validation["after_generation"] == 3
    picked = model.champions.genomes[model.validation["picked_index"]]
    report = model.refinement
    assert len(report["validation_means"]) == len(report["candidates"])
    assert report["candidates"][0] == "start" and report["candidates"][-1] == "best"
    chosen = report["candidates"].index(report["picked"])
    assert report["validation_means"][chosen] == max(report["validation_means"])
    assert model.best_fitness == pytest.approx(max(report["validation_means"]))
    # Same topology as the picked champion; the start's validation mean is the first pick's.
    assert set(model.best_genome.connections) == set(picked.connections)
    assert report["validation_means"][0] == pytest.approx(max(model.validation["means"]))
    model.close()


def test_the_dual_stage_switch_is_planned_on_the_generations_share():
    model = MENTOR("mentor/SwarmNavigation-v0", preset="tuned-swarm", schedule="dual",
                   objectives=["performance", "experience"], seed=0, population_size=8, episodes_per_genome=2,
                   top_extra_episodes=2, validation_champions=0, n_workers=0, refinement_fraction=0.25,
                   refinement_popsize=3)
    model.learn(n_generations=8)
    assert [h["stage"] for h in model.history] == [1, 1, 1, 2, 2, 2]
    # On a scenario suite every candidate runs every training scenario once.
    from mentor_envs.catalog import suite_size

    assert model.refinement["episodes_per_candidate"] == suite_size(model.env_id, **model.env_kwargs) == 20
    model.close()


def test_the_refinement_can_draw_its_episodes_afresh_from_another_suite(monkeypatch):
    import mentor_trainer.evaluation.scoring as scoring
    from mentor_envs.layouts import ScenarioSuite

    model = MENTOR("mentor/SwarmNavigation-v0", preset="tuned-swarm", objectives=["performance"], seed=2,
                   population_size=8, episodes_per_genome=2, top_extra_episodes=2, validation_champions=0,
                   n_workers=0, refinement_fraction=0.5, refinement_popsize=3, refinement_scenarios="train-large",
                   refinement_episodes=7)
    large = ScenarioSuite.builtin("train-large", "swarm_robot")
    calls = []
    original = scoring.open_runner

    def spying(env_id, env_kwargs, *args):
        runner = original(env_id, env_kwargs, *args)
        calls.append(env_kwargs)
        run = runner.run

        def recording(network, genome_index, seeds, scenarios, **kwargs):
            plans.append((genome_index, seeds, scenarios))
            return run(network, genome_index, seeds, scenarios, **kwargs)

        runner.run = recording
        close = runner.close

        def closing():
            closed.append(True)
            close()

        runner.close = closing
        return runner

    plans, closed = [], []
    monkeypatch.setattr(scoring, "open_runner", spying)
    model.learn(n_generations=4)
    # The refinement ran on train-large's env (and closed it), the model's kwargs otherwise.
    assert len(calls) == 1 and calls[0] == {**model.env_kwargs, "scenarios": "train-large"}
    assert closed == [True]
    report = model.refinement
    assert report["scenarios"] == "train-large" and report["episodes_per_candidate"] == 7
    assert len(plans) == report["iterations"] >= 2
    drawn = []
    for genome_index, _seeds, scenarios in plans:
        rows = np.unique(genome_index)
        per_row = scenarios.reshape(len(rows), 7)
        # Every candidate runs the same 7 distinct scenarios of the large suite...
        assert (per_row == per_row[0]).all() and len(set(per_row[0].tolist())) == 7
        assert per_row.max() < len(large)
        drawn.append(tuple(per_row[0].tolist()))
    # ... drawn afresh every iteration, from all 200 of the large suite, not the 20 of the
    # training one.
    assert len(set(drawn)) == len(drawn)
    assert len(large) == 200 and max(max(d) for d in drawn) >= 20
    assert sum(h["env_steps"] for h in report["history"]) == report["env_steps"]
    model.close()


def test_the_refinement_report_is_saved_and_loaded(tmp_path):
    model = small_model(seed=1, refinement_fraction=0.5, refinement_popsize=4)
    model.learn(n_generations=2)
    model.save(tmp_path / "m.zip")
    loaded = MENTOR.load(tmp_path / "m.zip")
    assert loaded.refinement == json.loads(json.dumps(model.refinement))
    assert genome_arrays(loaded.best_genome) == genome_arrays(model.best_genome)
    loaded.close()
    model.close()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"refinement_fraction": 1.0}, "refinement_fraction must be in"),
        ({"refinement_fraction": -0.1}, "refinement_fraction must be in"),
        ({"refinement_popsize": 1}, "refinement_popsize must be an integer >= 2"),
        ({"refinement_sigma": 0.0}, "refinement_sigma must be a positive number"),
        ({"refinement_result": "best"}, "refinement_result must be .pick. or .mean."),
        ({"refinement_episodes": 0}, "refinement_episodes must be an integer >= 1"),
        ({"refinement_scenarios": ""}, "refinement_scenarios must be None or the name of a scenario suite"),
        ({"refinement_scenarios": "train-large"}, "refinement_scenarios needs an env given by id"),
    ],
)
def test_bad_refinement_settings_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MENTOR("CartPole-v1", **kwargs)


def test_every_iteration_is_logged_to_tensorboard(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = small_model(seed=4, refinement_fraction=0.5, refinement_popsize=4, tensorboard_log=str(tmp_path))
    model.learn(n_generations=4, tb_log_name="run")
    events = EventAccumulator(str(next(tmp_path.glob("run_*"))))
    events.Reload()
    history = model.refinement["history"]
    assert [e.value for e in events.Scalars("refinement/best")] == pytest.approx([h["best"] for h in history])
    assert [e.value for e in events.Scalars("refinement/step_size")] == pytest.approx([h["step_size"] for h in history])
    # Logged at the env-step count after each iteration, after the generations' steps.
    steps = [e.step for e in events.Scalars("refinement/mean")]
    assert steps == sorted(steps) and steps[-1] == model.num_timesteps
    model.close()


def test_the_final_mean_can_be_the_policy_whatever_validates():
    kwargs = dict(population_size=10, validation_champions=2, validation_episodes=3, refinement_fraction=0.5,
                  refinement_popsize=4)
    picking = small_model("Pendulum-v1", seed=6, **kwargs)
    meaning = small_model("Pendulum-v1", seed=6, refinement_result="mean", **kwargs)
    for model in (picking, meaning):
        model.learn(n_generations=4)
    a, b = picking.refinement, meaning.refinement
    # The same search; only the final choice differs.
    assert a["history"] == b["history"] and a["validation_means"] == b["validation_means"]
    assert b["picked"] == f"mean@{b['iterations']}"
    assert meaning.best_fitness == pytest.approx(b["validation_means"][b["candidates"].index(b["picked"])])
    picking.close()
    meaning.close()


def test_the_progress_bar_counts_the_generations_then_the_refinement(capsys):
    model = small_model(seed=3, refinement_fraction=0.25, refinement_popsize=6)
    model.learn(n_generations=8, progress_bar=True)
    frames = capsys.readouterr().err.replace("\r", "\n").splitlines()
    generations = [f for f in frames if f.startswith("MENTOR:")]
    refinement = [f for f in frames if f.startswith("MENTOR refinement:")]
    # The generations' bar ends full at their share (6 of 8 generations); the
    # refinement's counts its env steps up to its budget, then stops there.
    assert "6/6" in generations[-1]
    assert model.generation == 6
    done, total = refinement[-1].split("|")[2].split()[0].split("/")
    assert int(done) == min(int(total), model.refinement["env_steps"]) > 0
    model.close()
