"""The results page is generated from the stored rows: reproducible, checkable, correct."""

import csv
import json
import re
from pathlib import Path

import numpy as np
import pytest

from benchmarks import report

ROOT = Path(__file__).resolve().parents[1]


def _write_set(folder: Path, rows: list[dict], **meta) -> None:
    folder.mkdir(parents=True)
    with open(folder / "rows.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    base = {"section": "gymnasium", "order": 1, "task": "Pendulum", "env_id": "Pendulum-v1", "algorithm": "MENTOR",
            "budget": "420 s", "commands": ["python benchmarks/gym_quality.py --tasks pendulum"],
            "machine": "test machine", "metric": "fresh-seed return", "label": "MENTOR 420 s",
            "columns": {"return": "fresh_return_mean"}}
    (folder / "meta.json").write_text(json.dumps({**base, **meta}))


def test_committed_page_is_what_the_rows_give(tmp_path):
    page = tmp_path / "results.md"
    text = report.build(ROOT / "docs" / "results" / "data", page, tmp_path / "results" / "figures")
    committed = (ROOT / "docs" / "results.md").read_text()
    assert text == committed, "docs/results.md is stale: run python -m benchmarks.report"
    assert len(committed.splitlines()) <= 400
    assert report.build_speed() == (ROOT / "docs" / "speed.md").read_text(), "docs/speed.md is stale"


def test_check_mode_reports_a_stale_page(tmp_path):
    data = tmp_path / "data"
    _write_set(data / "pendulum-mentor-420-seconds", [{"seed": 0, "fresh_return_mean": -190.0}])
    page, figures = tmp_path / "results.md", tmp_path / "results" / "figures"
    args = ["--data", str(data), "--page", str(page), "--figures", str(figures), "--speed-page", str(tmp_path / "speed.md")]
    assert report.main(args + ["--check"]) == 1  # no page yet
    assert report.main(args) == 0
    assert report.main(args + ["--check"]) == 0
    page.write_text(page.read_text() + "edited by hand\n")
    assert report.main(args + ["--check"]) == 1


def test_synthetic_rows_give_mean_std_and_row_count(tmp_path):
    data = tmp_path / "data"
    # Seed 1 has two rows (two streams): its figure is their mean, 0.6.
    rows = [{"seed": 0, "stream": 0, "train_success": 0.9, "unseen_success": 0.5, "unseen_large_success": 0.70,
             "wall_seconds": 100},
            {"seed": 1, "stream": 0, "train_success": 0.8, "unseen_success": 0.4, "unseen_large_success": 0.80,
             "wall_seconds": 120},
            {"seed": 1, "stream": 1, "train_success": 0.8, "unseen_success": 0.8, "unseen_large_success": 0.80,
             "wall_seconds": 140}]
    _write_set(data / "ugv-mentor-dual-10-generations", rows, section="generalization", task="UGV navigation",
               env_id="mentor/UGVNavigation-v0", algorithm="MENTOR dual stage", budget="10 generations",
               columns={"train": "train_success", "unseen": "unseen_success", "unseen_large": "unseen_large_success",
                        "wall_seconds": "wall_seconds"},
               goals=[{"text": "unseen success of at least 0.8", "columns": ["unseen"], "relation": ">=", "than": 0.8}])
    text = report.build(data, tmp_path / "results.md", tmp_path / "results" / "figures")
    row = next(line for line in text.splitlines() if line.startswith("| UGV navigation"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    # unseen per seed: 0.5 and 0.6 -> 0.55 +- 0.05; train 0.9 and 0.8 -> 0.85 +- 0.05.
    assert cells[3] == "2 (0-1)"
    assert cells[4] == "0.85 +- 0.05"
    assert cells[5] == "0.55 +- 0.05"
    assert cells[6] == "0.75 +- 0.05"
    assert cells[7] == "100-130"
    assert cells[8] == "3"
    goal = next(line for line in text.splitlines() if line.startswith("| unseen success of at least 0.8"))
    assert "0.55 < 0.80" in goal and "**not met**" in goal


def test_goal_against_other_sets_uses_the_best_of_them(tmp_path):
    data = tmp_path / "data"
    _write_set(data / "a", [{"seed": 0, "fresh_return_mean": 200.0}, {"seed": 1, "fresh_return_mean": 220.0}],
               algorithm="MENTOR", goals=[{"text": "MENTOR at least the others", "columns": ["return"],
                                           "relation": ">=", "than": ["b", "c"]}])
    _write_set(data / "b", [{"seed": 0, "fresh_return_mean": 100.0}], algorithm="B", order=2)
    _write_set(data / "c", [{"seed": 0, "fresh_return_mean": 215.0}], algorithm="C", order=3)
    (measured, met), = [(m, ok) for t, m, ok in report.goal_rows(report.load(data)) if t == "MENTOR at least the others"]
    assert met is False
    assert "return 210.0 < C 215.0" in measured


def test_figures_are_byte_for_byte_reproducible(tmp_path):
    data = tmp_path / "data"
    _write_set(data / "pendulum-mentor-420-seconds",
               [{"seed": s, "fresh_return_mean": v} for s, v in enumerate([-190.1, -165.7, -177.3])])
    sets = report.load(data)
    first = report.draw(sets, tmp_path / "one")
    second = report.draw(sets, tmp_path / "two")
    assert first.keys() == second.keys() == {"gymnasium"}
    assert first["gymnasium"].read_bytes() == second["gymnasium"].read_bytes()


def test_per_seed_averages_rows_of_one_seed():
    rows = [{"seed": "3", "a": "1", "b": "2"}, {"seed": "1", "a": "4", "b": "0"}, {"seed": "3", "a": "3", "b": "2"}]
    s = report.RowSet("x", {"columns": {"sum": "a+b"}}, rows)
    seeds, values = s.per_seed("sum")
    assert seeds == [1, 3]
    np.testing.assert_allclose(values, [4.0, 4.0])


def test_bad_meta_is_refused(tmp_path):
    data = tmp_path / "data"
    _write_set(data / "x", [{"seed": 0, "fresh_return_mean": 1.0}], section="elsewhere")
    with pytest.raises(ValueError, match="section"):
        report.load(data)
    data2 = tmp_path / "data2"
    _write_set(data2 / "y", [{"seed": 0, "fresh_return_mean": 1.0}], columns={"return": "missing_column"})
    with pytest.raises(ValueError, match="missing_column"):
        report.load(data2)


def test_every_stored_set_names_a_versioned_env_and_its_commands():
    for s in report.load(ROOT / "docs" / "results" / "data"):
        assert re.search(r"-v\d+$", s.meta["env_id"]), s.name
        assert s.meta["commands"] and all(c.strip() for c in s.meta["commands"]), s.name
        assert len(s.per_seed(next(iter(s.meta["columns"])))[0]) >= 1, s.name


def test_speed_tables_go_on_the_page_as_printed_with_their_commands(tmp_path):
    data, speed = tmp_path / "data", tmp_path / "speed"
    _write_set(data / "pendulum-mentor-420-seconds", [{"seed": 0, "fresh_return_mean": -190.0}])
    folder = speed / "a-throughput"
    folder.mkdir(parents=True)
    table = "| method | steps/s | vs raw |\n|---|---|---|\n| raw | 100 | 1.00 |\n| ours | 95 | 0.95 |"
    (folder / "table.md").write_text(table + "\n")
    meta = {"title": "Evaluation against raw stepping", "commands": ["python benchmarks/throughput.py"],
            "machine": "test machine", "note": "Steps per second, side by side."}
    (folder / "meta.json").write_text(json.dumps(meta))
    text = report.build(data, tmp_path / "results.md", tmp_path / "figures", draw_figures=False, speed_dir=speed)
    assert "## Speed" in text and "(speed.md)" in text and table not in text  # the results page links them
    speed_page = report.build_speed(speed)
    assert speed_page.startswith("# Speed") and "## Evaluation against raw stepping" in speed_page
    assert table in speed_page and "python benchmarks/throughput.py" in speed_page
    args = ["--data", str(data), "--page", str(tmp_path / "results.md"), "--figures", str(tmp_path / "figures"),
            "--speed", str(speed), "--speed-page", str(tmp_path / "speed.md")]
    assert report.main(args) == 0 and report.main(args + ["--check"]) == 0
    (tmp_path / "speed.md").write_text(speed_page + "edited by hand\n")
    assert report.main(args + ["--check"]) == 1  # --check covers the speed page too
    (folder / "meta.json").write_text(json.dumps({k: v for k, v in meta.items() if k != "machine"}))
    with pytest.raises(ValueError, match="machine"):
        report.build(data, tmp_path / "results.md", tmp_path / "figures", draw_figures=False, speed_dir=speed)


def test_a_sets_figures_follow_its_section_and_must_exist(tmp_path):
    data = tmp_path / "data"
    figure = "docs/results/figures/gymnasium.png"  # a committed figure
    _write_set(data / "x", [{"seed": 0, "fresh_return_mean": 1.0}],
               figures=[{"path": figure, "caption": "A figure of the set."}])
    text = report.build(data, tmp_path / "results.md", tmp_path / "figures", draw_figures=False)
    section = text[text.index("## Gymnasium tasks"):]
    assert "A figure of the set." in section and "(results/figures/gymnasium.png)" in section
    _write_set(data / "y", [{"seed": 0, "fresh_return_mean": 1.0}],
               figures=[{"path": "docs/results/figures/none.png", "caption": "missing"}])
    with pytest.raises(ValueError, match="figure"):
        report.load(data)
