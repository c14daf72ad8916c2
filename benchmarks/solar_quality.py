"""Quality on the energy task: MENTOR (``tuned-solar``) vs the hand-written reference
controller (and PPO / SAC at MENTOR's wall time) on the unseen campuses and days.

For seeds ``0 .. K-1``: train MENTOR with the ``tuned-solar`` preset (selection on task
completion under the battery constraint, map uncertainty reduction logged) for
``--generations`` generations, writing its ``generations.jsonl``; replay on every
scenario-day of the ``unseen`` suite (one of them cloudy) its best genome and the
members of its final feasible front (the last generation's rank-0 genomes with no
constraint violation in training) that the model still holds; and pick, among those
that kept the battery constraint on 100 % of the unseen scenario-days, the one with the
best task completion. The reference controller (:mod:`baselines.solar_reference`) runs
on the same episodes; with ``--rl`` PPO and SAC (``baselines/hyperparams``) train for
as many seconds as that seed's MENTOR run took and are replayed the same way.

The table: task completion, uncertainty reduction (means over the unseen scenario-days),
the share of them that kept the constraint, the lowest charge reached on any of them
(Wh), FLOPs per action (:func:`baselines.policy_size.policy_size`) and training wall
seconds.

A front member can be replayed only while the model still holds it: the model keeps
its current population (the last generation's survivors, which the elites carry over)
and ``best_genome``; members bred away are listed as not replayed, and the best genome
is always among the candidates.

The full experiment (tens of minutes a seed on 2 cores)::

    python benchmarks/solar_quality.py --seeds 5 --generations 50 --rl

or split over two processes: ``--seeds 3 --csv a.csv`` beside ``--first-seed 3 --seeds 2 --csv b.csv``;
``--rl --rl-seconds S --no-mentor`` trains only PPO and SAC, for ``S`` seconds each (MENTOR's
wall time measured alone on the machine, where two processes side by side would slow
MENTOR's runs and so lengthen the RL budgets).

A check that it runs (a minute)::

    python benchmarks/solar_quality.py --seeds 1 --generations 1 --population 4 --episodes-per-genome 1
"""

from __future__ import annotations

import argparse
import csv
import json
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import mentor_envs  # noqa: F401  (registers mentor/... ids)
from baselines.policy_size import policy_size
from baselines.solar_reference import SolarReferenceController
from mentor_envs.catalog import report_info_keys, suite_size
from mentor_trainer import MENTOR
from mentor_trainer.assessment import evaluate_seeded, fresh_seeds
from mentor_trainer.run_files import GENERATIONS_FILE

ENV = "mentor/SolarExploration-v0"
SUITE = "unseen"
COLUMNS = ("policy", "seed", "task completion", "uncertainty reduction", "constraint held", "min charge Wh",
           "FLOPs", "wall s")


def unseen_report(policy: Any) -> dict[str, float]:
    """``policy`` on every scenario-day of the unseen suite (the seeds and scenarios of
    :func:`mentor_trainer.assessment.assess`)."""
    n = suite_size(ENV, scenarios=SUITE)
    keys = tuple(dict.fromkeys((*report_info_keys(ENV), "task_completion", "uncertainty_reduction",
                                "constraint_violation", "min_charge_wh")))
    result = evaluate_seeded(policy, ENV, fresh_seeds(n), env_kwargs={"scenarios": SUITE}, scenarios=list(range(n)),
                             info_keys=keys)
    info = result.info
    return {"task completion": float(info["task_completion"].mean()),
            "uncertainty reduction": float(info["uncertainty_reduction"].mean()),
            "constraint held": float(np.mean(info["constraint_violation"] == 0.0)),
            "min charge Wh": float(info["min_charge_wh"].min())}


def final_front(run_dir: Path) -> list[int]:
    """Keys of the last generation's feasible rank-0 genomes in ``run_dir/generations.jsonl``."""
    lines = (run_dir / GENERATIONS_FILE).read_text().splitlines()
    last = json.loads(lines[-1])
    violation = last.get("genome_violation", [0.0] * len(last["genome_keys"]))
    return [last["genome_keys"][i] for i in last["pareto_front"] if violation[i] == 0.0]


def mentor_rows(seed: int, args: argparse.Namespace) -> tuple[list[dict[str, Any]], float, str]:
    """Train MENTOR for ``seed``; rows for its best genome and its chosen front member;
    its wall seconds; a note on the front."""
    overrides = {k: v for k, v in (("population_size", args.population),
                                   ("episodes_per_genome", args.episodes_per_genome)) if v is not None}
    with tempfile.TemporaryDirectory() as folder:
        run_dir = Path(folder)
        model = MENTOR(ENV, preset="tuned", seed=seed, run_dir=run_dir, n_workers=args.n_workers, **overrides)
        started = time.perf_counter()
        model.learn(n_generations=args.generations)
        wall = time.perf_counter() - started
        front = final_front(run_dir)
    held = {g.key: g for g in model.population}
    best = model.best_genome
    candidates = {best.key: best} if best is not None else {}
    replayable = [k for k in front if k in held]
    for key in replayable[: args.front_max]:
        candidates.setdefault(key, held[key])
    reports = {}
    for key, genome in candidates.items():
        model.best_genome = genome
        reports[key] = {**unseen_report(model), "FLOPs": policy_size(model)[1]}
    model.best_genome = best
    model.close()
    rows = [{"policy": "mentor best genome", "seed": seed, **reports[best.key], "wall s": wall}]
    keeping = [k for k in candidates if k != best.key or k in front]
    keeping = [k for k in keeping if reports[k]["constraint held"] == 1.0]
    if keeping:
        pick = max(keeping, key=lambda k: reports[k]["task completion"])
        rows.append({"policy": "mentor front pick", "seed": seed, **reports[pick], "wall s": wall})
    note = (f"seed {seed}: feasible front of {len(front)}, {len(replayable)} still held by the model, "
            f"{min(len(replayable), args.front_max)} replayed; "
            + ("none kept the constraint on every unseen day" if not keeping else "pick kept it on every unseen day"))
    return rows, wall, note


def rl_row(algo: str, seed: int, seconds: float, out: Path) -> dict[str, Any]:
    """PPO or SAC trained for ``seconds`` (its entry of ``baselines/hyperparams``), replayed."""
    from stable_baselines3 import PPO, SAC

    from baselines import ppo, sac

    script = {"ppo": ppo, "sac": sac}[algo]
    run_args = script.Args(env_id=ENV, seed=seed, time_budget_seconds=max(seconds, 1.0), out=str(out / f"{algo}_s{seed}"),
                           train_eval_episodes=1, curve_points=1, curve_episodes=1)
    result = script.train(run_args)
    model = {"ppo": PPO, "sac": SAC}[algo].load(result.model_path, device="cpu")
    return {"policy": algo, "seed": seed, **unseen_report(model), "FLOPs": result.flops, "wall s": result.wall_seconds}


def format_table(rows: list[dict[str, Any]]) -> str:
    """The rows as a Markdown table of :data:`COLUMNS`."""
    def cell(column: str, value: Any) -> str:
        if column in ("policy", "seed", "FLOPs"):
            return str(value)
        return f"{value:.1f}" if column in ("min charge Wh", "wall s") else f"{value:.3f}"

    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(cell(c, row[c]) for c in COLUMNS) + " |" for row in rows]
    return "\n".join(lines)


def write_csv(rows: list[dict[str, Any]], path: Path) -> None:
    """The rows as CSV (the :data:`COLUMNS`), written to a temporary file and renamed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    with partial.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    partial.replace(path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="MENTOR (and RL) seeds FIRST .. FIRST+K-1")
    parser.add_argument("--first-seed", type=int, default=0, help="the first seed (to split seeds over processes)")
    parser.add_argument("--generations", type=int, default=50, help="MENTOR generations per seed")
    parser.add_argument("--population", type=int, default=None, help="population size (default: the preset's)")
    parser.add_argument("--episodes-per-genome", type=int, default=None, help="default: the preset's")
    parser.add_argument("--front-max", type=int, default=10, help="front members replayed per seed, at most")
    parser.add_argument("--n-workers", type=int, default=0, help="MENTOR's evaluation workers")
    parser.add_argument("--rl", action="store_true", help="also PPO and SAC at each seed's MENTOR wall time")
    parser.add_argument("--rl-seconds", type=float, default=None,
                        help="PPO's and SAC's budget in seconds instead (e.g. MENTOR's wall time measured alone on the machine)")
    parser.add_argument("--no-mentor", action="store_true", help="only the reference and the RL rows (with --rl-seconds)")
    parser.add_argument("--rl-algos", nargs="+", choices=("ppo", "sac"), default=["ppo", "sac"], help="with --rl")
    parser.add_argument("--out", default="runs/solar_quality", help="folder for the RL runs")
    parser.add_argument("--csv", default=None, help="also write the rows to this CSV file")
    args = parser.parse_args(argv)
    if args.first_seed < 0:
        parser.error(f"--first-seed must be >= 0, got {args.first_seed}")
    if args.no_mentor and args.rl_seconds is None:
        parser.error("--no-mentor needs --rl-seconds (the RL budget is otherwise MENTOR's wall time)")
    if args.rl_seconds is not None and not args.rl_seconds > 0:
        parser.error(f"--rl-seconds must be > 0, got {args.rl_seconds}")
    for name in ("seeds", "generations", "front_max"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")

    rows = [{"policy": "reference", "seed": "-", **unseen_report(SolarReferenceController()), "FLOPs": 0,
             "wall s": 0.0}]
    notes = []
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        wall = args.rl_seconds
        if not args.no_mentor:
            mentor, mentor_wall, note = mentor_rows(seed, args)
            rows += mentor
            notes.append(note)
            wall = mentor_wall if wall is None else wall
        if args.rl:
            rows += [rl_row(algo, seed, wall, Path(args.out)) for algo in args.rl_algos]
        if args.csv:  # after every seed, so that a long run that is cut off keeps what it measured
            write_csv(rows, Path(args.csv))
    print(f"{ENV}, suite {SUITE!r}: every scenario-day once, fresh seeds\n")
    print(format_table(rows))
    print("\n" + "\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
