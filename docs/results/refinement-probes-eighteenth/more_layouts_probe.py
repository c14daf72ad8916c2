"""Throw-away probe of the eighteenth session (docs/results.md): python more_layouts_probe.py 0 2 4 6 8
beside python more_layouts_probe.py 1 3 5 7 9; each seed writes /tmp/exp18/row-SEED.json.

Is the UGV refinement limited by its 80 training scenarios?

Per seed: tuned-ugv dual, 50 generations (the preset run up to its refinement), then from
the same start and the same random stream:
  Y  the preset's refinement (train suite, 80 scenarios every iteration)
  D  the same env-step budget on train + 80 new scenarios of the training designs (160)
  E  80 scenarios every iteration, drawn afresh from train + 720 new ones (same cost as Y)
"""
import copy, json, sys, time
import numpy as np, torch
import mentor_envs  # noqa
from mentor_envs.layouts import ScenarioSuite, _design_scenarios
from mentor_envs.robots import get_robot
from mentor_trainer import MENTOR
from mentor_trainer.algorithm import _one_torch_thread, GenerationRecord
from mentor_trainer.network import compile_population
from mentor_trainer.refinement import WeightSearch
from mentor_trainer.evaluation import make_runner
from mentor_trainer.cli import assess

ENV = "mentor/UGVNavigation-v0"
SUITES = ["train", "unseen", "unseen-large"]


def extra_suite(n_layouts, pairs, seed):
    return _design_scenarios(np.random.default_rng(seed), get_robot("UGV"), n_layouts, pairs)


def refine(model, step_budget, pick):
    """The preset's _refine_until with the scenarios of each iteration from pick(rng)."""
    cfg = model.config
    start = model.best_genome.copy()
    search = WeightSearch(start, cfg.refinement_sigma, cfg.refinement_popsize, model.rng, cfg.weight_limit)
    objective = model.objectives[0]
    info_keys = sorted(objective.info_keys)
    used = 0
    while True:
        scenarios = pick(model.rng)
        seeds = model.rng.integers(0, 2**31 - 1, size=len(scenarios))
        cands = search.ask()
        genomes = [search.genome(x, key=i) for i, x in enumerate(cands)]
        with _one_torch_thread():
            net = compile_population(genomes, model.layout, max_nodes=cfg.max_nodes)
            gi, res = model._run_common_episodes(net, np.arange(len(genomes)), seeds, scenarios, info_keys, False)
        rec = GenerationRecord(len(genomes), gi, res.returns, res.lengths, res.info, transitions=None,
                               phase=np.zeros(len(gi), dtype=np.int64), rng=model.rng)
        fit = np.asarray(objective(rec), dtype=np.float64)
        search.tell(fit)
        steps = int(res.lengths.sum())
        used += steps
        if used + 0.5 * steps >= step_budget:
            break
    model.best_genome = search.genome(search.mean, key=start.key)
    model._best_network = None
    return search.iterations, used


def main(seed):
    torch.set_num_threads(1)
    model = MENTOR(ENV, preset="tuned-ugv", schedule="dual", objectives=["performance", "experience"], seed=seed,
                   n_workers=1)
    captured = {}
    model._refine = lambda step_budget, seconds_until, progress_bar=False: captured.update(step_budget=step_budget)
    t0 = time.perf_counter()
    model.learn(n_generations=75)
    ga_s = time.perf_counter() - t0
    budget = captured["step_budget"]
    start_genome, start_rng = model.best_genome.copy(), copy.deepcopy(model.rng)
    train = list(ScenarioSuite.builtin("train", "UGV"))
    big = ScenarioSuite("train-plus-80", train + extra_suite(16, 5, 777_000 + 0))
    pool = ScenarioSuite("train-plus-720", train + extra_suite(144, 5, 888_000 + 0))
    kw = {k: v for k, v in model.env_kwargs.items() if k != "scenarios"}
    runners = {"Y": (model._runner, lambda rng: np.arange(80)),
               "D": (make_runner(ENV, {**kw, "scenarios": big}, 1, model._io_settings()), lambda rng: np.arange(160)),
               "E": (make_runner(ENV, {**kw, "scenarios": pool}, 1, model._io_settings()),
                     lambda rng: rng.choice(800, size=80, replace=False))}
    row = {"seed": seed, "ga_seconds": round(ga_s, 1), "budget": budget}
    r = assess(model, ENV, None, 0, SUITES)
    row["start"] = [r[s]["mean_is_success"] for s in SUITES]
    base_runner = model._runner
    for name, (runner, pick) in runners.items():
        model.best_genome, model.rng = start_genome.copy(), copy.deepcopy(start_rng)
        model._runner = runner
        t1 = time.perf_counter()
        it, used = refine(model, budget, pick)
        model._runner = base_runner
        r = assess(model, ENV, None, 0, SUITES)
        row[name] = [r[s]["mean_is_success"] for s in SUITES]
        row[name + "_iters"] = it
        row[name + "_seconds"] = round(time.perf_counter() - t1, 1)
        print(seed, name, row[name], it, flush=True)
    with open(f"/tmp/exp18/row-{seed}.json", "w") as f:
        json.dump(row, f)
    print(json.dumps(row), flush=True)


if __name__ == "__main__":
    for s in sys.argv[1:]:
        main(int(s))
