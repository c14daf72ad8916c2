"""The ``mentor plot`` command: its arguments (:func:`add_plot_arguments`) and what it
does (:func:`run_plot`)."""

from __future__ import annotations

import argparse

from mentor_trainer.figures.run_plots import PLOTS_DIR, plot_run


def add_plot_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Arguments of ``mentor plot RUN_DIR [--compare OTHER_RUN ...] [--out DIR]
    [--scenario I] [--scenarios SUITE] [--frame-hour H]``; sets
    ``func=run_plot`` as the parser's default."""
    parser.add_argument("run_dir", help="run directory (holds generations.jsonl, and model.zip for the trajectory)")
    parser.add_argument("--compare", nargs="+", default=[], metavar="OTHER_RUN",
                        help="other run directories drawn beside it in the convergence plot")
    parser.add_argument("--out", default=None, help=f"folder for the PNG files (default RUN_DIR/{PLOTS_DIR})")
    parser.add_argument("--scenario", type=int, default=0,
                        help="scenario index of the trajectory (or of the energy task's day plot; default 0)")
    parser.add_argument("--scenarios", default="unseen",
                        help="suite of the trajectory or the day plot: unseen (default) or train")
    parser.add_argument("--frame-hour", type=float, default=12.0,
                        help="energy task: local time of the rendered frame, hours in [0, 24) (default 12)")
    parser.set_defaults(func=run_plot)
    return parser


def run_plot(args: argparse.Namespace) -> int:
    """``mentor plot``: write the figures, print their paths; 2 on bad input."""
    import sys

    try:
        paths = plot_run(args.run_dir, out_dir=args.out, compare_with=args.compare or (),
                         scenario=args.scenario, scenarios=args.scenarios,
                         frame_hour=args.frame_hour,
                         log=lambda message: print(message, file=sys.stderr))
    except (FileNotFoundError, ValueError) as error:
        print(f"mentor plot: error: {error}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0
