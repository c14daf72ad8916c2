"""Train single- and dual-stage MENTOR on a navigation robot, test on unseen layouts, plot.

Used by ``ugv_single_vs_dual.py`` and ``swarm_single_vs_dual.py``; run either of them:

    python examples/swarm_single_vs_dual.py            # tuned preset, 50 generations
    python examples/swarm_single_vs_dual.py --preset thesis   # the thesis's action ranges
    python examples/swarm_single_vs_dual.py --generations 5   # a quick look

Each run writes ``runs/<robot>-<schedule>/`` (model.zip, generations.jsonl, TensorBoard
logs, plots/*.png) and the script prints success rate and mean performance on the
train and unseen suites. The tuned preset is the thesis's hyperparameters on narrower
moves (the preset's ``env_kwargs``, ``mentor_trainer.presets.get_preset``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import mentor_envs  # noqa: F401  (registers mentor/... envs)
from mentor_trainer import MENTOR
from mentor_trainer.evaluation.assessment import assess
from mentor_trainer.figures import plot_run
from mentor_trainer.presets import get_preset, resolve_preset


def run(env_id: str, name: str) -> None:
    parser = argparse.ArgumentParser(description=f"single vs dual stage MENTOR on {env_id}")
    parser.add_argument("--preset", choices=("tuned", "thesis"), default="tuned")
    parser.add_argument("--generations", type=int, default=None,
                        help="default: the preset's (50; tuned-ugv 75: 50 and its refinement)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="runs")
    args = parser.parse_args()
    preset = resolve_preset(args.preset, env_id)
    generations = args.generations or get_preset(preset).generations

    run_dirs = {}
    for schedule, objectives in (("single", ["performance"]), ("dual", ["performance", "experience"])):
        run_dir = Path(args.out) / f"{name}-{schedule}"
        model = MENTOR(env_id, preset=preset, schedule=schedule, objectives=objectives, seed=args.seed,
                       run_dir=run_dir, tensorboard_log=str(run_dir / "tensorboard"))
        model.learn(n_generations=generations, progress_bar=True)
        model.save(run_dir / "model.zip")
        print(schedule, json.dumps(assess(model, env_id, None, 0, ["train", "unseen", "unseen-large"])))
        model.close()
        run_dirs[schedule] = run_dir

    # The thesis's figures; the convergence plot puts both schedules on one axes.
    for path in plot_run(run_dirs["dual"], compare_with=[run_dirs["single"]]):
        print("wrote", path)
