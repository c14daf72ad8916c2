"""mentor_trainer.figures: the figures of a run, drawn from real tiny runs."""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import mentor_envs  # noqa: F401  (registers mentor/... ids)
from mentor_envs import navigation_figures as N
from mentor_trainer import MENTOR
from mentor_trainer import figures as P

matplotlib = pytest.importorskip("matplotlib")
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

NAV = "mentor/SwarmNavigation-v0"
POPULATION = 12
GENERATIONS = 4
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _train(run_dir: Path, env: str, **kwargs) -> Path:
    model = MENTOR(env, seed=0, run_dir=run_dir, n_workers=0, **kwargs)
    try:
        model.learn(n_generations=GENERATIONS)
        model.save(run_dir / "model.zip")
    finally:
        model.close()
    return run_dir


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("plot_runs")
    common = dict(objectives=["performance", "experience"], population_size=POPULATION, episodes_per_genome=2,
                  top_extra_episodes=1, compatibility_threshold=0.5)   # a low threshold: several niches
    dual = _train(root / "dual", NAV, schedule="dual", **common)
    single = _train(root / "single", NAV, schedule="single", **common)
    cartpole = root / "cartpole"
    model = MENTOR("CartPole-v1", seed=0, run_dir=cartpole, n_workers=0, population_size=6,
                   episodes_per_genome=1, top_extra_episodes=0)
    model.learn(n_generations=2)
    model.save(cartpole / "model.zip")
    model.close()
    return {"dual": dual, "single": single, "cartpole": cartpole, "root": root}


def _records(run_dir: Path) -> list[dict]:
    return [json.loads(line) for line in (run_dir / "generations.jsonl").read_text().splitlines()]


def _by_gid(fig: Figure, gid: str) -> list:
    return [a for ax in fig.axes for a in [*ax.collections, *ax.lines, *ax.patches] if a.get_gid() == gid]


def _lines(fig: Figure, prefix: str) -> dict[str, object]:
    return {line.get_gid().split(":", 1)[1]: line for line in fig.axes[0].lines
            if (line.get_gid() or "").startswith(prefix + ":")}


# --- reading a run ---------------------------------------------------------------------
def test_the_fixture_runs_have_what_the_plots_need(runs):
    dual, single = _records(runs["dual"]), _records(runs["single"])
    assert [r["stage"] for r in dual][-1] == 2 and {r["stage"] for r in single} == {1}
    assert len(dual) == GENERATIONS and all(len(r["genome_keys"]) == POPULATION for r in dual)
    assert max(r["n_niches"] for r in dual) > 1


def test_load_generations_errors_name_the_problem(tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere"):
        P.load_generations(tmp_path / "nowhere")
    with pytest.raises(FileNotFoundError, match="generations.jsonl"):
        P.load_generations(tmp_path)
    (tmp_path / "generations.jsonl").write_text("\n")
    with pytest.raises(ValueError, match="no generation records"):
        P.load_generations(tmp_path)
    (tmp_path / "generations.jsonl").write_text('{"generation": 1}\n{not json\n')
    with pytest.raises(ValueError, match="line 2"):
        P.load_generations(tmp_path)
    with pytest.raises(ValueError, match="empty"):
        P.plot_niche_sizes([])


def test_a_restarted_run_dir_keeps_the_last_run_with_a_warning(runs, tmp_path):
    text = (runs["dual"] / "generations.jsonl").read_text()
    (tmp_path / "generations.jsonl").write_text(text + text)
    with pytest.warns(UserWarning, match="2 runs"):
        records = P.load_generations(tmp_path)
    assert [r["generation"] for r in records] == list(range(1, GENERATIONS + 1))


# --- Pareto front --------------------------------------------------------------------------
def test_pareto_front_scatters_every_genome_coloured_by_rank(runs):
    last = _records(runs["dual"])[-1]
    fig = P.plot_pareto_front(runs["dual"])
    assert isinstance(fig, Figure) and isinstance(fig.canvas, FigureCanvasAgg)
    (population,) = _by_gid(fig, "population")
    fitness = np.asarray(last["genome_objectives"])
    np.testing.assert_allclose(population.get_offsets(), fitness[:, :2])
    assert len(population.get_offsets()) == POPULATION
    np.testing.assert_array_equal(population.get_array(), last["genome_ranks"])
    (front,) = _by_gid(fig, "pareto_front")
    np.testing.assert_allclose(np.sort(front.get_offsets()[:, 0]), np.sort(fitness[last["pareto_front"], 0]))
    (line,) = _by_gid(fig, "front_line")
    assert len(line.get_xdata()) == len(last["pareto_front"]) and np.all(np.diff(line.get_xdata()) >= 0)
    ax = fig.axes[0]
    assert "performance" in ax.get_xlabel() and "experience" in ax.get_ylabel()
    assert f"generation {last['generation']}" in ax.get_title()


def test_pareto_front_picks_a_generation_by_number_or_from_the_end(runs):
    records = _records(runs["dual"])
    first = P.plot_pareto_front(records, generation=1)
    (population,) = _by_gid(first, "population")
    np.testing.assert_allclose(population.get_offsets(), np.asarray(records[0]["genome_objectives"])[:, :2])
    assert "generation 1 " in first.axes[0].get_title()
    assert "generation 3 " in P.plot_pareto_front(records, generation=-2).axes[0].get_title()
    for bad in (0, GENERATIONS + 1, -(GENERATIONS + 1)):
        with pytest.raises(ValueError, match=f"generation {bad} is out of range"):
            P.plot_pareto_front(records, generation=bad)
    single_objective = [{**r, "objective_names": ["performance"]} for r in records]
    with pytest.raises(ValueError, match="two objectives"):
        P.plot_pareto_front(single_objective)


def test_figure_pareto_from_arrays(tmp_path):
    fitness = np.array([[1.0, 0.0], [0.0, 1.0], [0.5, 0.5], [0.2, 0.2]])
    ranks = np.array([0, 0, 0, 1])
    fig = P.figure_pareto(fitness, ranks, names=["performance", "experience"], title="gen 7")
    assert len(_by_gid(fig, "population")[0].get_offsets()) == 4
    assert len(_by_gid(fig, "pareto_front")[0].get_offsets()) == 3
    with pytest.raises(ValueError, match=r"\[P, K\]"):
        P.figure_pareto(fitness[:, :1], ranks)
    with pytest.raises(ValueError, match="ranks"):
        P.figure_pareto(fitness, ranks[:2])


def test_figures_log_to_tensorboard_through_sb3(tmp_path):
    from stable_baselines3.common.logger import Figure as SB3Figure
    from stable_baselines3.common.logger import configure

    logger = configure(str(tmp_path), ["tensorboard"])
    exclude = ("stdout", "log", "json", "csv")
    logger.record("mentor/pareto", SB3Figure(P.figure_pareto([[1, 2], [2, 1], [0, 0]], [0, 0, 1]), close=True), exclude=exclude)
    logger.record("mentor/niches", SB3Figure(P.figure_niches([{0: 3}, {0: 2, 1: 1}]), close=True), exclude=exclude)
    logger.dump(1)
    logger.close()
    events = list(tmp_path.rglob("events.out.tfevents.*"))
    assert events and events[0].stat().st_size > 1000


# --- convergence ---------------------------------------------------------------------------
def test_convergence_draws_best_and_mean_per_run_and_the_stage_switch(runs):
    fig = P.plot_convergence([runs["dual"], runs["single"]], labels=["dual", "single"])
    best, mean, switch = _lines(fig, "best"), _lines(fig, "mean"), _lines(fig, "switch")
    assert set(best) == set(mean) == {"dual", "single"} and set(switch) == {"dual"}
    for label in ("dual", "single"):
        records = _records(runs[label])
        np.testing.assert_array_equal(best[label].get_xdata(), [r["generation"] for r in records])
        np.testing.assert_allclose(best[label].get_ydata(), [r["objectives"]["performance"]["best"] for r in records])
        np.testing.assert_allclose(mean[label].get_ydata(), [r["objectives"]["performance"]["mean"] for r in records])
    stages = [r["stage"] for r in _records(runs["dual"])]
    first_stage2 = _records(runs["dual"])[stages.index(2)]["generation"]
    assert switch["dual"].get_xdata()[0] == pytest.approx(first_stage2 - 0.5)
    assert "performance" in fig.axes[0].get_ylabel()


def test_convergence_against_env_steps_and_bad_arguments(runs):
    records = _records(runs["dual"])
    fig = P.plot_convergence([runs["dual"]], x="timesteps")
    (best,) = _lines(fig, "best").values()
    np.testing.assert_array_equal(best.get_xdata(), [r["num_timesteps"] for r in records])
    (switch,) = _lines(fig, "switch").values()
    last_stage1 = [r["num_timesteps"] for r in records if r["stage"] == 1][-1]
    assert switch.get_xdata()[0] == last_stage1
    assert "env steps" in fig.axes[0].get_xlabel()
    assert len(_lines(P.plot_convergence(runs["single"]), "best")) == 1   # one run alone
    with pytest.raises(ValueError, match="labels"):
        P.plot_convergence([runs["dual"], runs["single"]], labels=["only one"])
    with pytest.raises(ValueError, match="x must be"):
        P.plot_convergence([runs["dual"]], x="seconds")
    with pytest.raises(ValueError, match="objective 'survival'"):
        P.plot_convergence([runs["dual"]], objective="survival")
    with pytest.raises(FileNotFoundError, match="missing_run"):
        P.plot_convergence([runs["dual"], runs["root"] / "missing_run"])


# --- niches ------------------------------------------------------------------------------
def test_niche_sizes_stack_one_layer_per_niche(runs):
    records = _records(runs["dual"])
    ids = {n for r in records for n in r["niche_sizes"]}
    fig = P.plot_niche_sizes(runs["dual"])
    ax = fig.axes[0]
    layers = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(layers) == len(ids) > 1
    (largest,) = _by_gid(fig, "largest_niche")
    np.testing.assert_allclose(largest.get_ydata(), [r["largest_niche_share"] for r in records])
    assert len(_by_gid(fig, "switch")) == 1 and ax.get_ylim()[1] >= 1.0
    absolute = P.plot_niche_sizes(runs["dual"], relative=False)
    np.testing.assert_allclose(_by_gid(absolute, "largest_niche")[0].get_ydata(),
                               [max(r["niche_sizes"].values()) for r in records])
    assert not _by_gid(P.plot_niche_sizes(runs["single"]), "switch")


def test_figure_niches_from_dicts_or_an_array():
    fig = P.figure_niches([{0: 4}, {0: 2, 3: 2}, {3: 3, 5: 1}])
    layers = [c for c in fig.axes[0].collections if isinstance(c, PolyCollection)]
    assert len(layers) == 3
    np.testing.assert_allclose(_by_gid(fig, "largest_niche")[0].get_ydata(), [1.0, 0.5, 0.75])
    one = P.figure_niches(np.array([[3, 1]]), relative=False)   # a single generation: stacked bars
    assert len(one.axes[0].patches) == 2
    with pytest.raises(ValueError, match="empty"):
        P.figure_niches([])
    with pytest.raises(ValueError, match=r"\[G, N\]"):
        P.figure_niches(np.ones(3))


# --- complexity --------------------------------------------------------------------------------
def test_performance_vs_complexity_of_the_final_population(runs):
    last = _records(runs["dual"])[-1]
    fig = P.plot_performance_vs_complexity(runs["dual"])
    (population,) = _by_gid(fig, "population")
    offsets = population.get_offsets()
    assert len(offsets) == POPULATION
    np.testing.assert_allclose(offsets[:, 0], last["genome_complexity"])
    np.testing.assert_allclose(offsets[:, 1], np.asarray(last["genome_objectives"])[:, 0])
    (best,) = _by_gid(fig, "best")
    assert best.get_offsets()[0, 1] == pytest.approx(max(g[0] for g in last["genome_objectives"]))
    assert "complexity" in fig.axes[0].get_xlabel()
    with pytest.raises(ValueError, match="out of range"):
        P.plot_performance_vs_complexity(runs["dual"], generation=GENERATIONS + 1)


# --- trajectory --------------------------------------------------------------------------------
def test_record_trajectory_follows_the_best_network(runs):
    model = MENTOR.load(runs["dual"] / "model.zip", n_workers=0)
    data = N.record_trajectory(model, scenario=2, scenarios="unseen")
    poses, sensors, actions = data["poses"], data["sensors"], data["actions"]
    steps = len(actions)
    assert steps >= 1 and poses.shape == (steps + 1, 3) and sensors.shape == (steps + 1, 3)
    np.testing.assert_allclose(poses[0], data["scenario"].start)
    robot = data["robot"]
    assert np.all(actions[:, 0] >= robot.rotate_range[0] - 1e-6) and np.all(actions[:, 0] <= robot.rotate_range[1] + 1e-6)
    assert np.all(actions[:, 1] >= robot.translate_range[0] - 1e-6) and np.all(actions[:, 1] <= robot.translate_range[1] + 1e-6)
    assert np.all((sensors >= 0) & (sensors <= robot.sensor_range))
    assert "performance" in data["info"] and data["suite"] == "unseen"
    # the same floats again (the model is deterministic, so is the env)
    again = N.record_trajectory(model, scenario=2)
    np.testing.assert_array_equal(again["poses"], poses)
    model.close()


def test_plot_trajectory_draws_the_layout_the_path_and_the_time_series(runs):
    model = MENTOR.load(runs["dual"] / "model.zip", n_workers=0)
    fig = N.plot_trajectory(model, scenario=0)
    data = N.record_trajectory(model, scenario=0)
    model.close()
    layout = data["scenario"].layout
    assert len(fig.axes) == 4
    assert len(_by_gid(fig, "obstacle")) == len(layout.obstacles) > 0
    assert len(_by_gid(fig, "arena")) == 1
    (goal,) = _by_gid(fig, "goal_radius")
    assert goal.get_radius() == pytest.approx(data["robot"].goal_radius)
    assert tuple(goal.center) == pytest.approx(data["scenario"].goal)
    (path,) = _by_gid(fig, "path")
    np.testing.assert_allclose(path.get_xydata(), data["poses"][:, :2])
    assert len(_by_gid(fig, "ray")) == data["robot"].n_sensors
    for k in range(data["robot"].n_sensors):
        (line,) = _by_gid(fig, f"sensor:{k}")
        np.testing.assert_allclose(line.get_ydata(), data["sensors"][:, k])
    assert len(_by_gid(fig, "rotate")) == len(_by_gid(fig, "translate")) == 1


def test_trajectory_errors(runs):
    model = MENTOR.load(runs["dual"] / "model.zip", n_workers=0)
    with pytest.raises(ValueError, match="scenario 10 is out of range.*10 scenarios"):
        N.plot_trajectory(model, scenario=10)
    model.close()
    with pytest.raises(FileNotFoundError, match="nothing.zip"):
        P.plot_run(runs["root"] / "nothing.zip")
    cartpole = MENTOR.load(runs["cartpole"] / "model.zip", n_workers=0)
    with pytest.raises(ValueError, match="not a navigation env"):
        N.plot_trajectory(cartpole)
    cartpole.close()


# --- plot_run and the command line ---------------------------------------------------------------
def test_plot_run_writes_every_figure_that_applies(runs, tmp_path):
    messages: list[str] = []
    paths = P.plot_run(runs["dual"], out_dir=tmp_path / "out", compare_with=[runs["single"]], log=messages.append)
    names = sorted(p.name for p in paths)
    assert names == sorted(["pareto_front.png", "convergence.png", "niche_sizes.png",
                            "performance_vs_complexity.png", "trajectory.png"])
    for path in paths:
        assert path.parent == tmp_path / "out" and path.read_bytes()[:8] == PNG_MAGIC and path.stat().st_size > 5000
    assert messages == []


def test_plot_run_skips_what_does_not_apply_and_says_so(runs, tmp_path):
    run = tmp_path / "cartpole"
    shutil.copytree(runs["cartpole"], run)
    messages: list[str] = []
    paths = P.plot_run(run, log=messages.append)
    assert sorted(p.name for p in paths) == ["convergence.png", "niche_sizes.png", "performance_vs_complexity.png"]
    assert all(p.parent == run / "plots" and p.is_file() for p in paths)
    assert any("pareto_front.png" in m and "single objective" in m for m in messages)
    assert any("policy's figures" in m and "CartPole-v1 draws none" in m for m in messages)
    (run / "model.zip").unlink()
    messages.clear()
    P.plot_run(run, log=messages.append)
    assert any("no model.zip" in m for m in messages)
    with pytest.raises(FileNotFoundError, match="generations.jsonl"):
        P.plot_run(tmp_path)
    with pytest.raises(FileNotFoundError, match="missing"):
        P.plot_run(run, compare_with=[tmp_path / "missing"])


def test_cli_hook(runs, tmp_path, capsys):
    parser = argparse.ArgumentParser(prog="mentor")
    commands = parser.add_subparsers(dest="command", required=True)
    P.add_plot_arguments(commands.add_parser("plot"))
    args = parser.parse_args(["plot", str(runs["single"]), "--compare", str(runs["dual"]), "--out", str(tmp_path / "o")])
    assert args.func is P.run_plot
    assert args.func(args) == 0
    printed = capsys.readouterr().out.split()
    assert len(printed) == 5 and all(Path(p).is_file() for p in printed)
    args = parser.parse_args(["plot", str(tmp_path / "absent")])
    assert args.func(args) == 2
    assert "absent" in capsys.readouterr().err
