"""Regenerate the results page, docs/results.md, and its figures from the stored rows.

    python -m benchmarks.report            # write docs/results.md, docs/speed.md and docs/results/figures/*.png
    python -m benchmarks.report --check    # exit 1 when the page on disk is not what the rows give

Every figure on the page is computed here from ``docs/results/data/<set>/``, one folder per
task, algorithm and budget (``ugv-mentor-dual-75-generations``). Rerunning the command on the
same rows reproduces the page byte for byte, and the figures too with one matplotlib.

Adding a row set:

1. Make ``docs/results/data/<task>-<algorithm>-<budget>/`` with ``rows.csv``: one row per run,
   with a ``seed`` column (rows of one seed, e.g. several refinement streams, are averaged
   into that seed's figure first) and the measured columns.
2. Add ``meta.json`` beside it, with ``section`` (one of :data:`SECTIONS`), ``order`` (its
   place in the section's table), ``task``, ``env_id`` (with its version), ``algorithm``,
   ``budget``, ``commands`` (the exact commands that produced the rows), ``machine``,
   ``metric`` (what the numbers are), ``label`` (a short name for the figures) and
   ``columns``: for each key of the section's table (:data:`SECTIONS`) the column of
   ``rows.csv`` it reads; ``"a+b"`` sums two columns. Optional: ``preset``, ``settings``,
   ``note``, ``script``, ``code_commit`` and ``preset_command`` (shown with the commands), and ``goals``, each
   ``{"text", "columns", "relation": ">=" | "<=", "than": number | [set names]}`` with
   optional ``"factor"`` (multiplies ``than``) and ``"statistic": "mean" | "max"``. A list of
   sets compares with the best of them (the highest mean for ``>=``, the lowest for ``<=``).
   ``figures``, each ``{"path", "caption"}``: images a run of the set drew (a path under
   ``docs/results/figures/``), shown after the section's table.
3. Run ``python -m benchmarks.report`` and commit the data, the page and the figures.

Speed measurements are tables a benchmark printed, side by side in one run: each folder of
``docs/results/speed/`` (page order by name) holds ``table.md`` (the printed table, as it
was printed) and ``meta.json`` with ``title``, ``commands``, ``machine`` and ``note`` (what
the table shows, and how to read it), optionally ``figure`` (a path under
``docs/results/figures/`` the benchmark drew). They go on the speed page, docs/speed.md, as they are.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "results" / "data"
PAGE = ROOT / "docs" / "results.md"
SPEED = ROOT / "docs" / "results" / "speed"
#: The speed tables' own page, beside the results page (which links it).
SPEED_PAGE = ROOT / "docs" / "speed.md"
SPEED_REQUIRED = ("title", "commands", "machine", "note")
FIGURES = ROOT / "docs" / "results" / "figures"

#: The page's sections in order: heading, and the keys (with their table headers) that a
#: set of the section maps to columns of its rows.
SECTIONS: dict[str, tuple[str, dict[str, str]]] = {
    "generalization": ("Navigation: generalisation at the presets' budgets",
                       {"train": "train", "unseen": "unseen (10 pairs)", "unseen_large": "unseen-large (50 pairs)",
                        "wall_seconds": "wall s per run"}),
    "comparison": ("Navigation: MENTOR against PPO and SAC",
                   {"env_steps": "env steps", "train": "train", "unseen": "unseen (10 pairs)",
                    "unseen_large": "unseen-large (50 pairs)", "flops": "FLOPs per action"}),
    "gymnasium": ("Gymnasium tasks", {"return": "return on 100 fresh seeds"}),
    "energy": ("Energy autonomy: a solar-powered robot exploring a campus",
               {"tasks": "task completion (unseen)", "map": "uncertainty reduction (unseen)",
                "constraint_held": "battery constraint held (unseen days)", "min_charge": "lowest charge, Wh",
                "flops": "FLOPs per action", "wall_seconds": "wall s per run"}),
}
#: The sections :func:`draw` has a figure for.
DRAWN = ("generalization", "comparison", "gymnasium")
REQUIRED = ("section", "order", "task", "env_id", "algorithm", "budget", "commands", "machine", "metric", "label",
            "columns")
RELATIONS = (">=", "<=")
STATISTICS = ("mean", "max")


@dataclass(frozen=True)
class RowSet:
    """One folder of rows: its name, its meta.json and its rows (column -> text)."""

    name: str
    meta: dict
    rows: list[dict[str, str]]

    def per_seed(self, key: str) -> tuple[list[int], np.ndarray]:
        """The seeds in order and the figure of each for ``key`` (rows of one seed averaged)."""
        columns = self.meta["columns"][key].split("+")
        by_seed: dict[int, list[float]] = {}
        for row in self.rows:
            by_seed.setdefault(int(row["seed"]), []).append(sum(float(row[c]) for c in columns))
        seeds = sorted(by_seed)
        return seeds, np.array([np.mean(by_seed[s]) for s in seeds])

    def has(self, key: str) -> bool:
        return key in self.meta["columns"]

    def stat(self, key: str, statistic: str = "mean") -> float:
        values = self.per_seed(key)[1]
        return float(values.max() if statistic == "max" else values.mean())


def load(data_dir: Path) -> list[RowSet]:
    """Every row set under ``data_dir``, checked, in page order (section, then ``order``)."""
    sets = []
    for folder in sorted(p for p in Path(data_dir).iterdir() if p.is_dir()):
        meta_path, rows_path = folder / "meta.json", folder / "rows.csv"
        if not meta_path.is_file() or not rows_path.is_file():
            raise ValueError(f"data folder {folder}: needs meta.json and rows.csv")
        meta = json.loads(meta_path.read_text())
        with open(rows_path, newline="") as f:
            rows = list(csv.DictReader(f))
        _check(folder.name, meta, rows)
        sets.append(RowSet(folder.name, meta, rows))
    if not sets:
        raise ValueError(f"data_dir {data_dir}: no row sets")
    names = {s.name for s in sets}
    for s in sets:
        for goal in s.meta.get("goals", []):
            than = goal["than"]
            if isinstance(than, list) and not set(than) <= names:
                raise ValueError(f"{s.name}: goal compares with unknown sets {sorted(set(than) - names)}")
    order = list(SECTIONS)
    return sorted(sets, key=lambda s: (order.index(s.meta["section"]), s.meta["order"], s.name))


def _check(name: str, meta: dict, rows: list[dict[str, str]]) -> None:
    missing = [k for k in REQUIRED if k not in meta]
    if missing:
        raise ValueError(f"{name}/meta.json: missing {missing}")
    if meta["section"] not in SECTIONS:
        raise ValueError(f"{name}/meta.json: section {meta['section']!r}, allowed: {list(SECTIONS)}")
    if not rows or "seed" not in rows[0]:
        raise ValueError(f"{name}/rows.csv: needs at least one row and a 'seed' column")
    for key, column in meta["columns"].items():
        absent = [c for c in column.split("+") if c not in rows[0]]
        if absent:
            raise ValueError(f"{name}/meta.json: columns[{key!r}] names {absent}, not in rows.csv")
    for figure in meta.get("figures", []):
        if not isinstance(figure, dict) or set(figure) != {"path", "caption"} or not (ROOT / figure["path"]).is_file():
            raise ValueError(f"{name}/meta.json: a figure is {{'path', 'caption'}} with an existing path, got {figure!r}")
    for goal in meta.get("goals", []):
        if goal.get("relation") not in RELATIONS or goal.get("statistic", "mean") not in STATISTICS:
            raise ValueError(f"{name}/meta.json: a goal's relation must be one of {RELATIONS}, "
                             f"its statistic one of {STATISTICS}")
        if not all(c in meta["columns"] for c in goal.get("columns", [])) or "text" not in goal:
            raise ValueError(f"{name}/meta.json: a goal needs 'text' and columns among {sorted(meta['columns'])}")


# --- formatting ------------------------------------------------------------------------

def _digits(key: str) -> int:
    return 1 if key == "return" else 2


def fmt(values: np.ndarray, key: str) -> str:
    """``mean +- std`` over seeds (population std; one seed: the value alone)."""
    if key == "wall_seconds":
        return f"{values.min():.0f}-{values.max():.0f}"
    if key in ("env_steps", "flops"):
        return f"{values.mean():,.0f}"
    d = _digits(key)
    if len(values) == 1:
        return f"{values[0]:.{d}f}"
    return f"{values.mean():.{d}f} +- {values.std():.{d}f}"


def seed_list(seeds: list[int]) -> str:
    """0-4, 7, 9-10: consecutive seeds as ranges."""
    parts, start = [], seeds[0]
    for prev, cur in zip(seeds, seeds[1:] + [None]):
        if cur != prev + 1:
            parts.append(str(start) if start == prev else f"{start}-{prev}")
            start = cur
    return ", ".join(parts)


def _value(x: float, key: str) -> str:
    return f"{x:,.0f}" if key in ("flops", "wall_seconds", "env_steps") else f"{x:.{_digits(key)}f}"


def goal_rows(sets: list[RowSet]) -> list[tuple[str, str, bool]]:
    """(goal, what was measured, met) for every goal of every set."""
    by_name = {s.name: s for s in sets}
    out = []
    for s in sets:
        for goal in s.meta.get("goals", []):
            statistic, factor, rel = goal.get("statistic", "mean"), goal.get("factor", 1.0), goal["relation"]
            parts, met = [], True
            for key in goal["columns"]:
                mine = s.stat(key, statistic)
                if isinstance(goal["than"], list):
                    others = {n: by_name[n].stat(key) for n in goal["than"]}
                    best = (max if rel == ">=" else min)(others, key=others.get)
                    bound = others[best] * factor
                    against = f"{by_name[best].meta['algorithm']} {_value(others[best], key)}"
                    if factor != 1.0:
                        against = f"{factor:g} x {against}"
                else:
                    bound = goal["than"] * factor
                    against = _value(bound, key)
                ok = mine >= bound if rel == ">=" else mine <= bound
                paired = ""
                if isinstance(goal["than"], list) and len(goal["than"]) == 1 and statistic == "mean":
                    seeds, values = s.per_seed(key)
                    other_seeds, other_values = by_name[goal["than"][0]].per_seed(key)
                    if seeds == other_seeds and len(seeds) > 1:
                        diff = values - other_values
                        error = diff.std(ddof=1) / np.sqrt(len(diff))
                        paired = f" (by seed {diff.mean():+.{_digits(key)}f} +- {error:.{_digits(key)}f} s.e.)"
                met = met and ok
                name = {"wall_seconds": "wall s", "flops": "FLOPs"}.get(key, key.replace("_", "-"))
                parts.append(f"{name} {statistic + ' ' if statistic != 'mean' else ''}{_value(mine, key)} "
                             f"{rel if ok else ('<' if rel == '>=' else '>')} {against}{paired}")
            if goal["columns"] == ["return"] and not isinstance(goal["than"], list):
                values = s.per_seed("return")[1]
                hit = int(np.sum(values >= goal["than"]) if rel == ">=" else np.sum(values <= goal["than"]))
                parts.append(f"{hit} of {len(values)} seeds reach it")
            out.append((goal["text"], f"{'; '.join(parts)} (`{s.name}`)", met))
    return out


# --- the page --------------------------------------------------------------------------

def _table(sets: list[RowSet], keys: dict[str, str]) -> list[str]:
    header = ["task (env id)", "algorithm", "budget", "seeds", *keys.values(), "rows"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for s in sets:
        seeds = s.per_seed(next(k for k in keys if s.has(k)))[0]
        algorithm = s.meta["algorithm"] + (f", `{s.meta['preset']}`" if "preset" in s.meta else "")
        cells = [f"{s.meta['task']} (`{s.meta['env_id']}`)", algorithm, s.meta["budget"],
                 f"{len(seeds)} ({seed_list(seeds)})"]
        cells += [fmt(s.per_seed(k)[1], k) if s.has(k) else "" for k in keys]
        cells.append(str(len(s.rows)))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _commands(sets: list[RowSet]) -> list[str]:
    lines = []
    for s in sets:
        extra = [s.meta[k] for k in ("settings", "note") if k in s.meta]
        lines.append(f"- `{s.name}`: {s.meta['algorithm']}, {s.meta['budget']}." + "".join(f" {e}." for e in extra)
                     .replace("..", "."))
        if "script" in s.meta:
            commit = f"; run it with the code of commit `{s.meta['code_commit']}`" if "code_commit" in s.meta else ""
            lines.append(f"  The script is in the repository's history: `{s.meta['script']}`{commit}.")
        lines.append("  ```")
        lines += [f"  {c}" for c in s.meta["commands"]]
        lines.append("  ```")
        if "preset_command" in s.meta:
            lines.append(f"  The preset's own run (one refinement stream a seed): `{s.meta['preset_command']}`")
        lines.append(f"  Machine: {s.meta['machine']}.")
    return lines


INTRO = ("Generated by `python -m benchmarks.report` from the rows in `docs/results/data/` (one folder per "
         "task, algorithm and budget, each with the exact command, the machine and what its numbers are); "
         "do not edit by hand. Each entry's machine is given with its command.")
MEANING = (
    ("Every figure is a mean +- standard deviation over training seeds (population std, numpy's default), "
     "computed from one figure per seed; where a seed has several rows (two refinement streams of one genetic "
     "stage) their mean is that seed's figure. `rows` counts the stored rows. A difference by seed (two sets "
     "on the same seeds) is given with its standard error (s.e.)."),
    ("Every policy is assessed on episodes its training never saw. Navigation: the success rate of the final "
     "policy replayed once on every scenario of a suite: `train` (the training suite: UGV 80 scenarios, "
     "Swarm-robot 20), `unseen` (10 start/goal pairs on a layout of a design never trained on), `unseen-large` "
     "(50 pairs on 5 more layouts of that design). Gymnasium: the mean return over 100 fresh episode seeds "
     "(`mentor_trainer.evaluation.assessment.fresh_seeds`)."),
    ("A seed reproduces its run on one machine and package set, not across them (float rounding differs in "
     "the last bit and evolution takes another path): compare settings by their means over seeds. Wall-time "
     "budgets depend on the machine's load; compare them within a table."),
    "FLOPs count one forward pass of the policy per action (`docs/baselines.md`).",
)
COMMANDS = ("Run from the repository root; each folder of `docs/results/data/` holds the rows of one entry and "
            "its `meta.json`, and the `hyperparams/` the command names.")
SPEED_INTRO = ("Each table was printed by the benchmark below it, every row of it in the same run on the same "
               "machine: compare rows within a table (ratios), not absolute figures across machines.")
REPRODUCE = ("Install as the README says (`constraints.txt` pins torch, numpy and scipy), run a set's commands "
             "above, put its rows in a folder of `docs/results/data/` with a `meta.json` (the layout is in "
             "`docs/results/README.md` and in `benchmarks/report.py`), then regenerate this page:")


def load_speed(speed_dir: Path) -> list[tuple[dict, str]]:
    """Every speed measurement under ``speed_dir`` (``meta.json`` and ``table.md``), by folder name."""
    found = []
    if not Path(speed_dir).is_dir():
        return found
    for folder in sorted(p for p in Path(speed_dir).iterdir() if p.is_dir()):
        meta_path, table_path = folder / "meta.json", folder / "table.md"
        if not meta_path.is_file() or not table_path.is_file():
            raise ValueError(f"speed folder {folder}: needs meta.json and table.md")
        meta = json.loads(meta_path.read_text())
        missing = [k for k in SPEED_REQUIRED if k not in meta]
        if missing:
            raise ValueError(f"speed folder {folder}: meta.json lacks {missing}")
        found.append((meta, table_path.read_text().strip()))
    return found


def speed_section(speed: list[tuple[dict, str]]) -> list[str]:
    """The results page's "Speed" section: where the speed tables are."""
    if not speed:
        return []
    return ["", "## Speed", "", "The speed measurements, each a table a benchmark printed with its command, are on "
            "their own page: [Speed](speed.md)."]


def render_speed(speed: list[tuple[dict, str]]) -> str:
    """The speed page's text: each stored table under its title, with its commands."""
    out = ["# Speed", "", "Generated by `python -m benchmarks.report` from the tables in `docs/results/speed/` (one "
           "folder a measurement: the table as the benchmark printed it and a `meta.json`); do not edit by hand.", "",
           SPEED_INTRO]
    for meta, table in speed:
        out += ["", f"## {meta['title']}", "", meta["note"], "", table, ""]
        if "figure" in meta:
            # Relative to the committed page's folder (docs/), wherever this page is written.
            link = Path(os.path.relpath(ROOT / meta["figure"], PAGE.parent)).as_posix()
            out += [f"![{meta['title']}]({link})", ""]
        out += [f"Machine: {meta['machine']}.", "", "```bash", *meta["commands"], "```"]
    return "\n".join(out) + "\n"


def render(sets: list[RowSet], figure_links: dict[str, str], speed: list[tuple[dict, str]] = ()) -> str:
    """The page's text for ``sets``; ``figure_links`` maps a section to its figure's path;
    ``speed`` holds the stored speed measurements (:func:`load_speed`)."""
    goals = goal_rows(sets)
    out = ["# Results", "", INTRO, "", "## What the figures mean", ""]
    out += [f"- {item}" for item in MEANING]
    out += ["", "## Goals", "", "| goal | measured | result |", "|---|---|---|"]
    out += [f"| {text} | {measured} | {'met' if met else '**not met**'} |" for text, measured, met in goals]
    missed = [text for text, _, met in goals if not met]
    if missed:
        out += ["", "Not met: " + "; ".join(missed) + "."]
    for section, (heading, keys) in SECTIONS.items():
        members = [s for s in sets if s.meta["section"] == section]
        if not members:
            continue
        out += ["", f"## {heading}", ""] + _table(members, keys)
        if section in figure_links:
            out += ["", f"![{heading}]({figure_links[section]})"]
        for member in members:
            for figure in member.meta.get("figures", []):
                link = Path(os.path.relpath(ROOT / figure["path"], PAGE.parent)).as_posix()
                out += ["", f"{figure['caption']}", "", f"![{figure['caption']}]({link})"]
    out += speed_section(speed)
    out += ["", "## Commands, settings and machines", "", COMMANDS, ""] + _commands(sets)
    out += ["", "## How to reproduce", "", REPRODUCE, "",
            "```bash", "python -m benchmarks.report          # the page and docs/results/figures/",
            "python -m benchmarks.report --check  # exit 1 if the page is not what the rows give", "```", ""]
    return "\n".join(out)


# --- figures ---------------------------------------------------------------------------

def _bars(ax, sets: list[RowSet], keys: list[str], title: str, goal: float | None = None) -> None:
    width = 0.8 / len(keys)
    for j, key in enumerate(keys):
        xs, means, stds = [], [], []
        for i, s in enumerate(sets):
            values = s.per_seed(key)[1]
            x = i + (j - (len(keys) - 1) / 2) * width
            xs.append(x)
            means.append(values.mean())
            stds.append(values.std())
            ax.plot(np.full(len(values), x), values, "k.", markersize=3, alpha=0.6)
        ax.bar(xs, means, width * 0.9, yerr=stds, capsize=2, label=key.replace("_", "-"))
    if goal is not None:
        ax.axhline(goal, color="grey", linestyle="--", linewidth=1)
    ax.set_xticks(range(len(sets)))
    ax.set_xticklabels([s.meta["label"] for s in sets], rotation=30, ha="right", fontsize=8)
    ax.set_title(title, fontsize=9)
    if len(keys) > 1:
        ax.legend(fontsize=7, loc="upper center", ncol=len(keys))


def _points(ax, sets: list[RowSet], key: str, title: str, goal: float | None) -> None:
    """Per-seed values as dots, the mean +- std as a bar with whiskers, a dashed goal line."""
    for i, s in enumerate(sets):
        values = s.per_seed(key)[1]
        ax.plot(np.full(len(values), i + 0.12), values, "k.", markersize=4, alpha=0.6)
        ax.errorbar(i, values.mean(), yerr=values.std(), fmt="o", capsize=3, color="C0")
    if goal is not None:
        ax.axhline(goal, color="grey", linestyle="--", linewidth=1)
    ax.set_xlim(-0.5, len(sets) - 0.5)
    ax.set_xticks(range(len(sets)))
    ax.set_xticklabels([s.meta["label"] for s in sets], rotation=30, ha="right", fontsize=8)
    ax.set_title(title, fontsize=9)


def _save(fig, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    _atomic_write(path, buf.getvalue())


def draw(sets: list[RowSet], figures_dir: Path) -> dict[str, Path]:
    """Draw one figure per section that has sets; returns section -> file written."""
    written = {}
    with matplotlib.rc_context(matplotlib.rcParamsDefault):
        for section, (heading, _keys) in SECTIONS.items():
            members = [s for s in sets if s.meta["section"] == section]
            if not members or section not in DRAWN:
                continue
            if section == "gymnasium":
                envs = list(dict.fromkeys(s.meta["env_id"] for s in members))
                fig, axes = plt.subplots(1, len(envs), figsize=(3 * len(envs), 3.2), squeeze=False)
                for ax, env in zip(axes[0], envs):
                    group = [s for s in members if s.meta["env_id"] == env]
                    goals = [g["than"] for s in group for g in s.meta.get("goals", []) if g["columns"] == ["return"]]
                    _points(ax, group, "return", env, goals[0] if goals else None)
            else:
                robots = list(dict.fromkeys(s.meta["env_id"] for s in members))
                fig, axes = plt.subplots(1, len(robots), figsize=(5 * len(robots), 3.6), squeeze=False)
                for ax, env in zip(axes[0], robots):
                    _bars(ax, [s for s in members if s.meta["env_id"] == env], ["unseen", "unseen_large"], env, 0.8)
                    ax.set_ylim(0, 1.2)
                    ax.set_ylabel("success", fontsize=8)
            fig.suptitle(heading, fontsize=10)
            fig.tight_layout()
            path = Path(figures_dir) / f"{section}.png"
            _save(fig, path)
            written[section] = path
    return written


# --- the command -----------------------------------------------------------------------

def _atomic_write(path: Path, data: bytes) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    with os.fdopen(fd, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def build(data_dir: Path, page: Path, figures_dir: Path, draw_figures: bool = True, speed_dir: Path = SPEED) -> str:
    """The page's text for ``page`` from the rows in ``data_dir`` and the speed tables in
    ``speed_dir``; draws the figures into ``figures_dir`` unless ``draw_figures`` is false
    (the page links them there either way)."""
    sets = load(data_dir)
    speed = load_speed(speed_dir)
    if draw_figures:
        draw(sets, figures_dir)
    sections = [k for k in SECTIONS if k in DRAWN and any(s.meta["section"] == k for s in sets)]
    links = {k: Path(os.path.relpath(Path(figures_dir) / f"{k}.png", Path(page).parent)).as_posix() for k in sections}
    return render(sets, links, speed)


def build_speed(speed_dir: Path = SPEED) -> str:
    """The speed page's text from the tables in ``speed_dir``."""
    return render_speed(load_speed(speed_dir))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DATA, help="the row sets (default docs/results/data)")
    parser.add_argument("--page", type=Path, default=PAGE, help="the page to write (default docs/results.md)")
    parser.add_argument("--figures", type=Path, default=FIGURES, help="where the figures go")
    parser.add_argument("--speed", type=Path, default=SPEED, help="the speed tables (default docs/results/speed)")
    parser.add_argument("--speed-page", type=Path, default=SPEED_PAGE, help="the speed page (default docs/speed.md)")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 when a page on disk differs from what the rows and tables give")
    args = parser.parse_args(argv)
    if args.check:
        pages = ((args.page, build(args.data, args.page, args.figures, draw_figures=False, speed_dir=args.speed)),
                 (args.speed_page, build_speed(args.speed)))
        stale = [page for page, text in pages if (page.read_text() if page.is_file() else None) != text]
        for page in stale:
            print(f"{page} differs from what {args.data} and {args.speed} give: run python -m benchmarks.report",
                  file=sys.stderr)
        if stale:
            return 1
        print(f"{args.page} and {args.speed_page} are up to date")
        return 0
    text = build(args.data, args.page, args.figures, speed_dir=args.speed)
    _atomic_write(args.page, text.encode())
    _atomic_write(args.speed_page, build_speed(args.speed).encode())
    print(f"wrote {args.page}, {args.speed_page} and {args.figures}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
