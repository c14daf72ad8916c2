"""Robot-steps per second of the batched solar exploration env, beside the navigation env's.

Random actions on the built-in ``train`` suite of ``mentor/SolarExploration-v1`` (its
coverage target, every step folding a measurement into every robot's belief), of v1 with
``belief_terms=True`` (the belief also read at the observation's pattern: what that
option costs) and of v0, beside the navigation env. The vector envs run in Gymnasium's
default NEXT_STEP autoreset mode; only simulated robot-steps are counted. Then the wall
time of one whole-day episode (720 decisions of 120 s) for ``--day-robots`` robots at
once (autoreset DISABLED, all robots start together). Then the assessment of a policy on
every scenario-day of the unseen suite (a saved MENTOR model with ``--assess-model``,
else the reference controller), replayed on the native vector env and on single envs
(as ``evaluate_seeded`` does with one of ``gymnasium.make``'s own keywords), with the
same per-day results. Last, MENTOR's evaluation on the same env: generations of a
population of ``--population`` genomes with ``--episodes`` scenario-days each (plus the
top genomes' extra episode) in one process, beside the raw vector env at N = population
x episodes, and what ``--project`` such generations would take at that pace.

    OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 python benchmarks/solar_throughput.py \
        [--seconds 2] [--sizes 1 64 1024] [--day-robots 1024] \
        [--population 100] [--episodes 3] [--generations 3] [--project 50] [--assess-model MODEL.zip]

Single-threaded numpy is what is measured; set the thread variables to 1 to be sure.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import mentor_envs  # noqa: F401  (registers the envs)

SOLAR_ID = "mentor/SolarExploration-v1"
V0_ID = "mentor/SolarExploration-v0"
NAVIGATION_ID = "mentor/UGVNavigation-v0"


def vector_rate(env_id: str, n: int, seconds: float, **kwargs) -> float:
    venv = gym.make_vec(env_id, num_envs=n, **kwargs)
    rng = np.random.default_rng(0)
    space = venv.single_action_space
    actions = [rng.uniform(space.low, space.high, (n, *space.shape)).astype(np.float32) for _ in range(8)]
    venv.reset(seed=0)
    venv.step(actions[0])  # warm-up
    steps, calls, start = 0, 0, time.perf_counter()
    while time.perf_counter() - start < seconds or calls < 3:
        _, _, _, _, info = venv.step(actions[calls % 8])
        steps += int(info["_is_success"].sum())
        calls += 1
    return steps / (time.perf_counter() - start)


def day_seconds(n: int) -> tuple[float, int]:
    """Wall time of one whole episode for ``n`` robots, and the steps it took."""
    venv = gym.make_vec(SOLAR_ID, num_envs=n, autoreset_mode="Disabled")
    rng = np.random.default_rng(0)
    venv.reset(seed=0)
    space = venv.single_action_space
    steps, start = 0, time.perf_counter()
    for _ in range(venv.unwrapped.episode_steps):
        _, _, terminated, truncated, _ = venv.step(rng.uniform(space.low, space.high, (n, 3)).astype(np.float32))
        steps += 1
        if (terminated | truncated).all():
            break
    return time.perf_counter() - start, steps


def assessment_seconds(model_path: str | None) -> tuple[float, float, int]:
    """Seconds to replay a policy on every unseen scenario-day on the native vector env and
    on single envs, and the days; ``ValueError`` if the two replays differ."""
    from baselines.solar_reference import SolarReferenceController
    from mentor_trainer import MENTOR
    from mentor_trainer.evaluation.assessment import evaluate_seeded, fresh_seeds

    if model_path:
        policy = MENTOR.load(model_path, n_workers=0)
    else:
        policy = SolarReferenceController.for_env(gym.make(SOLAR_ID))
    n = len(gym.make(SOLAR_ID, scenarios="unseen").unwrapped.scenarios)
    plan = dict(scenarios=list(range(n)), info_keys=("task_completion", "constraint_violation"))
    times, results = [], []
    # ``disable_env_checker`` is one of make's own keywords: the assessment then replays on single envs.
    for env_kwargs in ({"scenarios": "unseen"}, {"scenarios": "unseen", "disable_env_checker": False}):
        start = time.perf_counter()
        results.append(evaluate_seeded(policy, SOLAR_ID, fresh_seeds(n), env_kwargs=env_kwargs, **plan))
        times.append(time.perf_counter() - start)
    if not np.array_equal(results[0].info["task_completion"], results[1].info["task_completion"]):
        raise ValueError("the vector and single-env replays differ")
    return times[0], times[1], n


def mentor_generations(population: int, episodes: int, generations: int) -> tuple[float, int]:
    """Mean wall time and robot-steps of a MENTOR generation on the solar env (one process,
    the objectives and the constraint of docs/solar.md); the first generation, which
    builds the vector envs, is not counted."""
    from mentor_trainer import MENTOR
    from mentor_trainer.method.objectives import InfoMean

    model = MENTOR(SOLAR_ID, objectives=[InfoMean("task_completion", "tasks"), InfoMean("uncertainty_reduction", "map")],
                   constraints=["constraint_violation"], schedule="dual", seed=0, population_size=population,
                   episodes_per_genome=episodes, top_extra_episodes=1, n_workers=1)
    model.learn(n_generations=1)
    start = time.perf_counter()
    model.learn(n_generations=generations)
    wall = (time.perf_counter() - start) / generations
    steps = sum(h["env_steps"] for h in model.history[-generations:]) // generations
    return wall, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--day-robots", type=int, default=1024)
    parser.add_argument("--population", type=int, default=100, help="0: no MENTOR rows")
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--project", type=int, default=50)
    parser.add_argument("--assess-model", default=None, help="a saved MENTOR model of v1 to time the assessment of")
    args = parser.parse_args()
    print(f"{'N':>6s} {'v1 robot-steps/s':>17s} {'v1 + belief terms':>18s} {'v0':>10s} {'navigation':>11s} "
          f"{'v1 / navigation':>16s}")
    for n in args.sizes:
        solar = vector_rate(SOLAR_ID, n, args.seconds)
        belief = vector_rate(SOLAR_ID, n, args.seconds, belief_terms=True)
        v0 = vector_rate(V0_ID, n, args.seconds)
        navigation = vector_rate(NAVIGATION_ID, n, args.seconds)
        print(f"{n:6d} {solar:17,.0f} {belief:18,.0f} {v0:10,.0f} {navigation:11,.0f} {solar / navigation:16.2f}")
    if args.day_robots:
        wall, steps = day_seconds(args.day_robots)
        print(f"whole day, {args.day_robots} robots: {steps} steps in {wall:.1f} s "
              f"({args.day_robots * steps / wall:,.0f} robot-steps/s)")
    vector_s, single_s, days = assessment_seconds(args.assess_model)
    print(f"assessment on the {days} unseen scenario-days ({'the model' if args.assess_model else 'the reference'}): "
          f"{vector_s:.1f} s on the native vector env, {single_s:.1f} s on single envs "
          f"({single_s / vector_s:.1f}x), the same per-day results")
    if args.population:
        n = args.population * args.episodes
        raw = vector_rate(SOLAR_ID, n, args.seconds)
        day, day_steps = day_seconds(n)
        wall, steps = mentor_generations(args.population, args.episodes, args.generations)
        print(f"raw vector env, N={n}: {raw:,.0f} robot-steps/s (NEXT_STEP), "
              f"{n * day_steps / day:,.0f} robot-steps/s (whole day, DISABLED)")
        print(f"MENTOR evaluation, population {args.population} x {args.episodes} episodes: {steps:,} robot-steps "
              f"in {wall:.2f} s a generation ({steps / wall:,.0f} robot-steps/s, {raw * wall / steps:.2f}x the raw "
              f"vector env's time); {args.project} generations: {args.project * wall / 60:.1f} min")


if __name__ == "__main__":
    main()
