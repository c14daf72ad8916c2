"""Per-call latency of an exported policy in onnxruntime, beside ``model.predict``.

For LunarLander-v3 and the UGV (its tuned preset: bounds scaling, sensor proximities,
clipped actions) the policy is exported to ONNX (docs/export.md) and both are called on
one observation and on a batch of 256, the median over many calls; the torch module of
``MENTOR.policy_module`` is timed beside them. Without ``--models`` the policies are the
first genome of a fresh model grown by ``--grow`` node and edge additions (hidden nodes of
every activation, several layers deep); with it, saved models (LunarLander's, then the
UGV's). Every runtime gets one thread.

    python benchmarks/export_latency.py [--calls 2000] [--grow 8] [--models LANDER.zip UGV.zip]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
import onnxruntime as ort
import torch

import mentor_envs  # noqa: F401  (registers mentor/... ids)
from mentor_trainer import MENTOR
from mentor_trainer.export import INPUT_NAME, OUTPUT_NAME
from mentor_trainer.method.genome import ACTIVATIONS
from mentor_trainer.method.variation import add_edge, add_node

ENVS = (("LunarLander-v3", None), ("mentor/UGVNavigation-v0", "tuned"))
BATCHES = (1, 256)


@dataclass
class Args:
    calls: int = 2000
    """timed calls per measurement (the median is reported)"""
    grow: int = 8
    """node and edge additions to the fresh models' genome"""


def grown_model(env_id: str, preset: str | None, grow: int) -> MENTOR:
    model = MENTOR(env_id, preset=preset, seed=0, n_workers=0, population_size=4)
    genome = model.population[0].copy()
    rng = np.random.default_rng(0)
    for i in range(grow):
        add_node(rng, genome, model.registry, i % len(ACTIVATIONS))
        add_edge(rng, genome, model.registry, model.config.weight_init_std)
    model.best_genome = genome
    return model


def median_seconds(call, calls: int) -> float:
    for _ in range(min(50, calls)):
        call()
    times = np.empty(calls)
    for i in range(calls):
        start = time.perf_counter()
        call()
        times[i] = time.perf_counter() - start
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=Args.calls)
    parser.add_argument("--grow", type=int, default=Args.grow)
    parser.add_argument("--models", nargs=2, default=None, metavar=("LANDER", "UGV"), help="saved models to time")
    args = parser.parse_args()
    torch.set_num_threads(1)
    options = ort.SessionOptions()
    options.intra_op_num_threads = options.inter_op_num_threads = 1
    print(f"{'env':24s} {'batch':>5s} {'depth':>5s} {'predict us':>11s} {'torch module us':>16s} "
          f"{'onnxruntime us':>15s} {'x predict':>9s}")
    with tempfile.TemporaryDirectory() as folder:
        for index, (env_id, preset) in enumerate(ENVS):
            if args.models:
                model = MENTOR.load(args.models[index], n_workers=0)
            else:
                model = grown_model(env_id, preset, args.grow)
            path = model.export(Path(folder) / f"policy{index}.onnx")
            runtime = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
            module = model.policy_module()
            space = model.observation_space
            space.seed(0)
            for batch in BATCHES:
                raw = np.stack([space.sample() for _ in range(batch)])
                flat = raw.reshape(batch, -1).astype(np.float32)
                obs = raw[0] if batch == 1 else raw  # predict's single-observation form
                tensor = torch.from_numpy(flat)
                predict = median_seconds(partial(model.predict, obs), args.calls)
                with torch.no_grad():
                    torch_module = median_seconds(partial(module, tensor), args.calls)
                onnx = median_seconds(partial(runtime.run, [OUTPUT_NAME], {INPUT_NAME: flat}), args.calls)
                print(f"{env_id:24s} {batch:5d} {module.depth:5d} {predict * 1e6:11.1f} {torch_module * 1e6:16.1f} "
                      f"{onnx * 1e6:15.1f} {predict / onnx:9.1f}")
            model.close()


if __name__ == "__main__":
    main()
