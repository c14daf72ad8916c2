"""``mentor plot`` on the energy-autonomy task: the constrained front, the day plot of the
saved policy and a rendered frame, from a tiny real run through the command line."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")
pytest.importorskip("pygame")

from matplotlib.image import imread  # noqa: E402

from mentor_envs.catalog import is_solar_env  # noqa: E402
from mentor_envs.solar.figures import plot_solar_day, record_solar_day  # noqa: E402
from mentor_trainer import MENTOR  # noqa: E402
from mentor_trainer.cli import main  # noqa: E402
from mentor_trainer.figures.run_plots import plot_pareto_front  # noqa: E402

SOLAR = "mentor/SolarExploration-v1"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def solar_run(tmp_path_factory) -> tuple[Path, str]:
    """A one-generation run of the tuned-solar preset and what ``mentor train`` printed
    (its final report replays every train and unseen scenario-day: most of the time)."""
    out = tmp_path_factory.mktemp("solar") / "run"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        code = main(["train", "--env", SOLAR, "--generations", "1", "--set", "population_size=4",
                     "episodes_per_genome=1", "top_extra_episodes=0", "--out", str(out), "--no-progress"])
    assert code == 0, printed.getvalue()
    return out, printed.getvalue()


def _last_record(run: Path) -> dict:
    return [json.loads(line) for line in (run / "generations.jsonl").read_text().splitlines() if line.strip()][-1]


def _offsets(fig, gid: str) -> np.ndarray:
    found = [c for ax in fig.axes for c in ax.collections if c.get_gid() == gid]
    assert len(found) == 1, gid
    return np.asarray(found[0].get_offsets()).reshape(-1, 2)


def test_the_catalog_knows_the_energy_task():
    assert is_solar_env(SOLAR)
    assert not is_solar_env("mentor/SwarmNavigation-v0")
    assert not is_solar_env("CartPole-v1") and not is_solar_env(None) and not is_solar_env("mentor/Nothing-v0")


def test_training_reports_the_held_out_figures(solar_run):
    _, printed = solar_run
    report = {line.split("(")[0].strip(): line for line in printed.splitlines() if " episodes): " in line}
    assert set(report) == {"train", "validation", "unseen"}
    for line in report.values():
        assert "task completion" in line and "constraint held" in line


def test_mentor_plot_writes_the_front_the_day_plot_and_the_frame(solar_run, tmp_path, capsys):
    run, _ = solar_run
    assert main(["plot", str(run), "--out", str(tmp_path / "plots")]) == 0
    paths = {Path(p).name: Path(p) for p in capsys.readouterr().out.split()}
    assert {"pareto_front.png", "solar_day.png", "solar_frame.png"} <= set(paths)
    for path in paths.values():
        assert path.parent == tmp_path / "plots" and path.read_bytes()[:8] == PNG_MAGIC and path.stat().st_size > 5000
    frame = imread(paths["solar_frame.png"])
    assert frame.shape[:2] == (720, 600) and frame.std() > 0.05   # a drawn campus, not a blank image
    assert main(["plot", str(run), "--out", str(tmp_path / "bad"), "--frame-hour", "24"]) == 2
    assert "frame_hour" in capsys.readouterr().err


def test_the_front_counts_feasible_and_infeasible_genomes_as_recorded(solar_run):
    run, _ = solar_run
    record = _last_record(run)
    violation = np.asarray(record["genome_violation"])
    fig = plot_pareto_front(run)
    assert len(_offsets(fig, "feasible")) == int(np.sum(violation == 0.0))
    assert len(_offsets(fig, "infeasible")) == int(np.sum(violation > 0.0))
    ringed = _offsets(fig, "feasible_front")
    assert 1 <= len(ringed) <= int(np.sum(violation == 0.0))


def test_the_front_rings_only_non_dominated_feasible_genomes(solar_run):
    record = dict(_last_record(solar_run[0]))
    # Genome 1 dominates every other one but breaks the constraint; among the feasible
    # genomes 0 and 3 trade off and 2 is dominated by 0.
    record["genome_objectives"] = [[0.4, 1.0], [0.9, 3.0], [0.3, 0.9], [0.1, 2.0]]
    record["genome_violation"] = [0.0, 0.7, 0.0, 0.0]
    record["genome_ranks"] = [0, 1, 1, 0]
    fig = plot_pareto_front([record])
    assert len(_offsets(fig, "feasible")) == 3 and len(_offsets(fig, "infeasible")) == 1
    assert sorted(map(tuple, _offsets(fig, "feasible_front"))) == [(0.1, 2.0), (0.4, 1.0)]
    assert "3 feasible" in fig.axes[0].get_title()


def test_the_day_plot_covers_a_whole_day_of_the_saved_policy(solar_run):
    run, _ = solar_run
    model = MENTOR.load(run / "model.zip", n_workers=0)
    data = record_solar_day(model, scenario=0, scenarios="unseen")
    model.close()
    steps = data["steps"]
    assert steps == data["episode_steps"] == 720 or (data["terminated"] and steps < 720)
    assert all(len(data[k]) == steps + 1 for k in ("clock_h", "charge_wh", "irradiance", "clear_sky", "panel"))
    assert data["actions"].shape == (steps, 3)
    assert np.allclose(np.diff(data["clock_h"]) * 3600.0, 120.0)
    charge = data["charge_wh"]
    assert np.all((charge >= 0.0) & (charge <= data["capacity_wh"])) and data["threshold_wh"] == 20.0
    assert charge[-1] == data["info"]["charge_wh"] and charge.min() >= data["info"]["min_charge_wh"] - 1e-9
    # The panels charge only open, and clouds and shadows only take from the clear sky.
    assert np.all(data["panel"][1:][np.diff(charge) > 1e-12] > 0.0)
    assert np.all(data["irradiance"] <= data["clear_sky"] + 1.0)
    assert data["clear_sky"].max() > 300.0   # a day with the sun up, not only night
    # The frame is of the first step at or past noon.
    assert data["frame"].shape == (720, 600, 3) and data["frame"].dtype == np.uint8
    noon = data["clock_h"][data["clock_h"] >= 12.0]
    if len(noon):
        assert data["frame_clock_h"] == noon[0] or data["clock_h"][0] >= 12.0
    fig = plot_solar_day(data)
    line = [ln for ax in fig.axes for ln in ax.lines if ln.get_gid() == "charge"][0]
    assert np.array_equal(line.get_ydata(), charge)


def test_record_solar_day_errors_name_the_problem(solar_run):
    run, _ = solar_run
    model = MENTOR.load(run / "model.zip", n_workers=0)
    with pytest.raises(ValueError, match="scenario 99 is out of range"):
        record_solar_day(model, scenario=99)
    with pytest.raises(ValueError, match="frame_hour"):
        record_solar_day(model, frame_hour=-1.0)
    with pytest.raises(ValueError, match="nowhere"):
        record_solar_day(model, scenarios="nowhere")
    model.close()
