"""Single vs dual stage MENTOR on both robots: train-suite fit and unseen-suite generalisation.

For each robot and schedule, ``--seeds`` runs at the thesis preset (population 100,
50 generations; every genome runs part of the train suite each generation, the best
fifth all of it), then the best genome is replayed once on every scenario of the train
suite, the thesis's unseen suite (10 pairs on a new layout) and ``unseen-large`` (50
pairs on 5 more new layouts). Prints, per robot and schedule, success rate and mean
performance f (mean +- std over seeds) and wall time, then how a generation's time
splits between simulation + network forward, the objectives (the experience-gain MSTs)
and selection + variation.

    python benchmarks/generalization.py                    # 5 seeds, both robots
    python benchmarks/generalization.py --seeds 2 --generations 20 --robots swarm
    python benchmarks/generalization.py --jobs 2           # two runs at a time (2 cores)
    python benchmarks/generalization.py --preset tuned     # the tuned presets: narrower moves
    python benchmarks/generalization.py --schedules dual   # one schedule only

``--preset tuned`` runs each robot's tuned preset instead of the thesis's: the same
hyperparameters on narrower moves (the preset's ``env_kwargs``, ``mentor_trainer.presets.get_preset``), ending
with the pick on held-out layouts; a second table then compares the picked genome with
the last generation's best of the same run. ``--env-kwargs JSON`` passes more keyword
arguments to both robots' envs (training and every suite: the model keeps them);
``--mentor-kwargs JSON`` keyword arguments of ``MENTOR`` over the preset's, e.g.
``'{"action_squashing": "clip"}'``. ``--train-suite train-large`` trains on another
built-in suite than ``train`` (the genetic search then draws its scenarios every
generation from that suite's; the unseen suites stay the test, and "train success" in the
tables is still measured on ``train``), as the baselines' ``--train-suite`` does.

With ``--jobs 2`` two runs share the machine, one process on one core each
(``n_workers=1``: the navigation envs stepped in the run's own process), so the wall time
per run is about what it is alone on one core of an idle 2-core machine. With ``--jobs
1`` (the default) the runs go one after the other and each steps its envs in one
process per core (MENTOR's default ``n_workers``); ``--mentor-kwargs '{"n_workers": 1}'``
keeps them on one core. The tables in docs/results.md were
measured with ``--jobs 2``, one core per run, unless they say otherwise.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import multiprocessing as mp
import time
from pathlib import Path

import numpy as np
import scipy
import torch

import mentor_envs  # noqa: F401
import mentor_trainer
from baselines.suites import TRAIN_SUITES
from mentor_trainer import MENTOR
from mentor_trainer.evaluation.assessment import assess, parse_env_kwargs
from mentor_trainer.presets import get_preset, resolve_preset

ROBOTS = {"ugv": "mentor/UGVNavigation-v0", "swarm": "mentor/SwarmNavigation-v0"}
SCHEDULES = {"single": ["performance"], "dual": ["performance", "experience"]}
SUITES = ["train", "unseen", "unseen-large"]


def run_one(robot: str, schedule: str, seed: int, generations: int | None, out: Path | None,
            env_kwargs: dict | None = None, family: str = "thesis", mentor_kwargs: dict | None = None) -> dict:
    env_id = ROBOTS[robot]
    preset = resolve_preset(family, env_id)
    n_generations = generations or get_preset(preset).generations
    run_dir = None if out is None else out / f"{robot}-{schedule}-seed{seed}"
    model = MENTOR(env_id, preset=preset, schedule=schedule, objectives=SCHEDULES[schedule], seed=seed, run_dir=run_dir,
                   env_kwargs=env_kwargs, **(mentor_kwargs or {}))
    started = time.perf_counter()
    model.learn(n_generations=n_generations)
    wall = time.perf_counter() - started
    if run_dir is not None:
        model.save(run_dir / "model.zip")
    report = assess(model, env_id, None, 0, SUITES)
    unpicked = {}
    if model.validation is not None:
        # The same run without the pick: its last generation's best (the archive's first
        # genome of that generation), tested on the same suites.
        picked_genome = model.best_genome
        model.best_genome = model.champions.genomes[model.champions.last_best_index]  # the setter recompiles
        last = assess(model, env_id, None, 0, SUITES)
        model.best_genome = picked_genome
        unpicked = {"last_best_" + suite.replace("-", "_") + "_success": last[suite]["mean_is_success"]
                    for suite in SUITES}
    split: dict[str, float] = {}
    for h in model.history:
        for key, value in h["time_split"].items():
            split[key] = split.get(key, 0.0) + value
    model.close()
    return {
        "robot": robot,
        "schedule": schedule,
        "seed": seed,
        "preset": preset,
        "env_kwargs": json.dumps(model.env_kwargs),
        "mentor_kwargs": json.dumps(mentor_kwargs or {}),
        "generations": n_generations,
        "population": model.config.population_size,
        "env_steps": int(model.num_timesteps),
        "validation_env_steps": int(model.validation_timesteps),
        "wall_seconds": wall,
        "train_success": report["train"]["mean_is_success"],
        "train_performance": report["train"]["mean_performance"],
        "unseen_success": report["unseen"]["mean_is_success"],
        "unseen_performance": report["unseen"]["mean_performance"],
        "unseen_large_success": report["unseen-large"]["mean_is_success"],
        "unseen_large_performance": report["unseen-large"]["mean_performance"],
        # How the test episodes that did not succeed ended.
        **{f"{suite.replace('-', '_')}_{outcome}": report[suite]["outcome_shares"][outcome]
           for suite in ("unseen", "unseen-large") for outcome in ("collision", "time_out")},
        **unpicked,
        **{f"time_{k}": v for k, v in split.items()},
    }


def _run_task(task: tuple) -> dict:
    torch.set_num_threads(1)  # one core per run: --jobs runs share the machine
    return run_one(*task)


def _mean_std(rows: list[dict], key: str, scale: float = 1.0) -> str:
    values = np.array([r[key] for r in rows]) * scale
    return f"{values.mean():.2f} +- {values.std():.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--first-seed", type=int, default=0,
                        help="seeds run are first-seed .. first-seed + seeds - 1 (to extend a table)")
    parser.add_argument("--generations", type=int, default=None,
                        help="default: the preset's (50; tuned-ugv 75: 50 and its refinement)")
    parser.add_argument("--robots", nargs="+", default=list(ROBOTS), choices=list(ROBOTS))
    parser.add_argument("--schedules", nargs="+", default=list(SCHEDULES), choices=list(SCHEDULES))
    parser.add_argument("--out", default=None, help="keep run directories and write results.csv here")
    parser.add_argument("--jobs", type=int, default=1, help="runs at a time (one core each)")
    parser.add_argument("--env-kwargs", default=None, help='JSON keyword arguments of the envs, e.g. \'{"sensor_noise": 0.01}\'')
    parser.add_argument("--preset", choices=("thesis", "tuned"), default="thesis",
                        help="each robot's thesis preset, or its tuned one (narrower moves)")
    parser.add_argument("--mentor-kwargs", default=None,
                        help='JSON keyword arguments of MENTOR over the preset, e.g. \'{"action_squashing": "clip"}\'')
    parser.add_argument("--train-suite", default="train", choices=TRAIN_SUITES,
                        help="the built-in suite the runs train on (default: train; the unseen suites are the test)")
    args = parser.parse_args()
    out = None if args.out is None else Path(args.out)
    try:
        env_kwargs = parse_env_kwargs(args.env_kwargs)
    except ValueError as error:
        parser.error(str(error))
    try:
        mentor_kwargs = parse_env_kwargs(args.mentor_kwargs, "--mentor-kwargs")
    except ValueError as error:
        parser.error(str(error))
    reserved = {"env", "preset", "schedule", "objectives", "seed", "run_dir", "env_kwargs"} & set(mentor_kwargs)
    if reserved:
        parser.error(f"--mentor-kwargs must not set {sorted(reserved)}: the benchmark sets them")
    if "scenarios" in env_kwargs:
        parser.error("--env-kwargs must not set scenarios: --train-suite names the suite the runs train on")
    if args.train_suite != "train":
        env_kwargs["scenarios"] = args.train_suite

    if args.jobs > 1:
        # Pool workers are daemons, which may not start MENTOR's worker processes; and the
        # runs share the cores anyway.
        if mentor_kwargs.get("n_workers", 1) not in (0, 1):
            parser.error("--jobs > 1 runs each run on one core: --mentor-kwargs must not set n_workers above 1")
        mentor_kwargs.setdefault("n_workers", 1)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    tasks = [(robot, schedule, seed, args.generations, out, env_kwargs, args.preset, mentor_kwargs)
             for robot in args.robots for schedule in args.schedules for seed in seeds]
    rows = []
    with contextlib.ExitStack() as stack:
        if args.jobs > 1:
            pool = stack.enter_context(mp.get_context("fork").Pool(args.jobs, maxtasksperchild=1))
            results = pool.imap(_run_task, tasks)
        else:
            results = map(_run_task, tasks)
        for row in results:
            rows.append(row)
            print(
                f"{row['robot']:5} {row['schedule']:6} seed {row['seed']}: train success {row['train_success']:.2f} "
                f"f {row['train_performance']:.3f} | unseen success {row['unseen_success']:.2f} "
                f"f {row['unseen_performance']:.3f} | unseen-large success {row['unseen_large_success']:.2f} "
                f"| {row['wall_seconds']:.0f} s"
                + (f" | without the pick: unseen-large {row['last_best_unseen_large_success']:.2f}"
                   if "last_best_unseen_large_success" in row else ""),
                flush=True,
            )
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        with open(out / "results.csv", "w", newline="") as handle:
            fields = list(dict.fromkeys(k for r in rows for k in r))  # single-stage rows lack the MST timing
            writer = csv.DictWriter(handle, fieldnames=fields, restval="")
            writer.writeheader()
            writer.writerows(rows)

    print(f"\n{args.seeds} seeds per cell, mean +- std over seeds; presets and env kwargs: "
          + "; ".join(f"{r['preset']} {r['env_kwargs']}" for r in rows
                      if r["seed"] == args.first_seed and r["schedule"] == args.schedules[0])
          + (f"; MENTOR kwargs over the presets: {json.dumps(mentor_kwargs)}" if mentor_kwargs else ""))
    # A seed's run depends on the code and the float kernels under it (docs/results.md):
    # name both, since a benchmark run from a second checkout imports the installed
    # package's code unless PYTHONPATH points at that checkout.
    print(f"code: {Path(mentor_trainer.__file__).parent}; numpy {np.__version__}, scipy {scipy.__version__}, "
          f"torch {torch.__version__}")
    print("| robot | schedule | train success | train f | unseen success | unseen f | unseen-large success | wall s |")
    print("|---|---|---|---|---|---|---|---|")
    for robot in args.robots:
        for schedule in args.schedules:
            cell = [r for r in rows if r["robot"] == robot and r["schedule"] == schedule]
            print(
                f"| {robot} | {schedule} | {_mean_std(cell, 'train_success')} | {_mean_std(cell, 'train_performance')} "
                f"| {_mean_std(cell, 'unseen_success')} | {_mean_std(cell, 'unseen_performance')} "
                f"| {_mean_std(cell, 'unseen_large_success')} | {_mean_std(cell, 'wall_seconds')} |"
            )

    picked = [r for r in rows if "last_best_unseen_large_success" in r]
    if picked:
        print("\nthe validation pick: the picked genome vs the last generation's best of the same run")
        print("| robot | schedule | train | unseen | unseen-large | last best: train | unseen | unseen-large |")
        print("|---|---|---|---|---|---|---|---|")
        for robot in args.robots:
            for schedule in SCHEDULES:
                cell = [r for r in picked if r["robot"] == robot and r["schedule"] == schedule]
                if cell:
                    print(f"| {robot} | {schedule} | {_mean_std(cell, 'train_success')} | {_mean_std(cell, 'unseen_success')} "
                          f"| {_mean_std(cell, 'unseen_large_success')} | {_mean_std(cell, 'last_best_train_success')} "
                          f"| {_mean_std(cell, 'last_best_unseen_success')} "
                          f"| {_mean_std(cell, 'last_best_unseen_large_success')} |")

    print("\nshare of a generation's time (all runs)")
    keys = sorted({k for r in rows for k in r if k.startswith("time_")})
    total = sum(sum(r.get(k, 0.0) for k in keys) for r in rows)
    print("| part | share |")
    print("|---|---|")
    for key in keys:
        print(f"| {key[5:]} | {sum(r.get(key, 0.0) for r in rows) / total:.1%} |")


if __name__ == "__main__":
    main()
