"""``mentor compare`` / ``python -m baselines.compare``: the end-to-end table, the
budgets it gives every algorithm, the env kwargs and train suite it passes on, and the
arguments it refuses."""

import json
import math
import sys

import numpy as np
import pytest
import yaml
from stable_baselines3 import PPO

from baselines import compare
from tests.baselines_fixtures import NARROW, UGV, patch_evaluate_seeded, read_csv


def test_compare_end_to_end_writes_a_complete_table(tmp_path, tiny_hyperparams):
    out = tmp_path / "cmp"
    algos = ["mentor-single", "mentor-dual", "ppo", "sac"]
    code = compare.main([
        "--env", UGV, "--algos", ",".join(algos), "--seeds", "2", "--budget-timesteps", "160",
        "--out", str(out), "--train-eval-episodes", "3", "--curve-points", "2", "--curve-episodes", "10",
        "--hyperparams", str(tiny_hyperparams),
    ])
    assert code == 0
    summary = read_csv(out / "summary.csv")
    assert [row["algo"] for row in summary] == algos
    metrics = ["success_train", "performance_train", "return_train", "success_unseen", "performance_unseen",
               "return_unseen", "success_unseen-large", "performance_unseen-large", "return_unseen-large",
               "env_steps", "wall_seconds", "parameters", "flops"]
    expected = ["algo", "seeds"] + [f"{m}_{s}" for m in metrics for s in ("mean", "std")] + ["notes"]
    assert list(summary[0]) == expected
    runs = read_csv(out / "runs.csv")
    assert [(r["algo"], r["seed"]) for r in runs] == [(a, str(s)) for a in algos for s in (0, 1)]
    for row in summary:
        assert row["seeds"] == "2"
        # Every cell is the mean and std over the algorithm's rows of runs.csv.
        own = [r for r in runs if r["algo"] == row["algo"]]
        for metric in metrics:
            values = [float(r[metric]) for r in own]
            assert float(row[f"{metric}_mean"]) == pytest.approx(np.mean(values)), (row["algo"], metric)
            assert float(row[f"{metric}_std"]) == pytest.approx(np.std(values), abs=1e-12), (row["algo"], metric)
        assert float(row["env_steps_mean"]) >= 160 and float(row["flops_mean"]) > 0
        assert 0 <= float(row["success_unseen_mean"]) <= 1

    table = (out / "summary.md").read_text()
    assert "python -m baselines.compare --env mentor/UGVNavigation-v0" in table
    lines = [line for line in table.splitlines() if line.startswith("|")]
    assert len(lines) == 2 + len(algos)
    assert all(line.count("|") == lines[0].count("|") for line in lines)
    assert "nan" not in table.lower()

    curves = read_csv(out / "curves.csv")
    for algo in algos:
        for seed in ("0", "1"):
            points = [int(c["env_steps"]) for c in curves if c["algo"] == algo and c["seed"] == seed]
            assert points[0] == 0 and len(points) >= 2 and points == sorted(points)
    assert (out / "curves.png").stat().st_size > 0
    # The curve ends on the final policy: with the whole unseen suite as curve episodes
    # (and no sensor noise) its last point is the final unseen evaluation, for SAC too,
    # whose last on_step (step 160, a curve point) comes before its last gradient steps.
    for run in json.loads((out / "runs.json").read_text()):
        assert run["curve"][-1][0] == run["env_steps"]
        assert run["curve"][-1][1] == pytest.approx(run["suites"]["unseen"]["mean_return"])
    logged = sorted(p.name for p in (out / "tensorboard").iterdir())
    assert logged == sorted(f"{a}_s{s}_1" for a in algos for s in (0, 1))
    assert sorted(p.name for p in (out / "models").iterdir()) == sorted(f"{a}_s{s}.zip" for a in algos for s in (0, 1))


def test_compare_on_a_benchmark_skips_what_does_not_apply(tmp_path, tiny_hyperparams, capsys):
    out = tmp_path / "pendulum"
    rows = compare.compare_algorithms(
        compare.build_parser().parse_args([
            "--env", "Pendulum-v1", "--algos", "mentor-single,mentor-dual,sac", "--seeds", "1",
            "--budget-timesteps", "200", "--out", str(out), "--eval-episodes", "2", "--curve-points", "1",
            "--curve-episodes", "1", "--hyperparams", str(tiny_hyperparams),
        ])
    )
    assert [r["algo"] for r in rows] == ["mentor-single", "sac"]
    assert "skipping mentor-dual" in capsys.readouterr().out
    assert {"success_test_mean", "return_test_mean"} <= set(rows[0]) and "performance_test_mean" not in rows[0]
    assert all(math.isfinite(v) for r in rows for k, v in r.items() if k.endswith(("_mean", "_std")))


def test_compare_plugs_into_another_cli(tmp_path, tiny_hyperparams, monkeypatch):
    import argparse

    # register() is what the mentor.commands entry point names: any CLI can take it.
    parser = argparse.ArgumentParser(prog="other")
    compare.register(parser.add_subparsers(dest="command", required=True))
    argv = ["compare", "--env", "Pendulum-v1", "--algos", "mentor-single", "--seeds", "1", "--budget-timesteps", "50",
            "--out", str(tmp_path / "other"), "--eval-episodes", "1", "--curve-points", "1", "--curve-episodes", "1",
            "--hyperparams", str(tiny_hyperparams)]
    monkeypatch.setattr(sys, "argv", ["other", *argv])
    args = parser.parse_args(argv)
    assert args.func(args) == 0
    assert "other compare --env Pendulum-v1" in (tmp_path / "other" / "summary.md").read_text()

    # mentor compare: the same command through mentor's entry-point group, quoted as typed.
    from mentor_trainer.cli import main

    argv[argv.index("--out") + 1] = str(tmp_path / "mentor")
    assert main(argv) == 0
    assert "mentor compare --env Pendulum-v1 --algos mentor-single" in (tmp_path / "mentor" / "summary.md").read_text()


@pytest.mark.parametrize("algo", ["mentor-single", "ppo"])
def test_compare_at_equal_wall_time_stops_every_algorithm_by_the_clock(algo, tmp_path, tiny_hyperparams, fake_clock):
    fake_clock["tick"] = 0.01
    out = tmp_path / "wall"
    cap = 10**9
    rows = compare.compare_algorithms(
        compare.build_parser().parse_args([
            "--env", "Pendulum-v1", "--algos", algo, "--seeds", "1", "--budget-timesteps", str(cap),
            "--budget-seconds", "1.5", "--out", str(out), "--eval-episodes", "2", "--curve-points", "3",
            "--curve-episodes", "1", "--hyperparams", str(tiny_hyperparams),
        ])
    )
    # Stopped by the clock, long before the step cap; the curve has points in between.
    assert 0 < rows[0]["env_steps_mean"] < cap
    assert 1.5 <= rows[0]["wall_seconds_mean"]
    assert "1.5 s of training (at most 1,000,000,000 env steps)" in (out / "summary.md").read_text()
    curve = json.loads((out / "runs.json").read_text())[0]["curve"]
    assert len(curve) >= 3 and curve[-1][0] == rows[0]["env_steps_mean"]


def test_compare_at_equal_wall_time_gives_mentor_the_time_budget(monkeypatch, tmp_path, tiny_hyperparams, fake_clock):
    from mentor_trainer import MENTOR

    fake_clock["tick"] = 0.01
    # The dual stage's switch must follow the time budget, not half of an unreached step cap.
    seen = []
    learn = MENTOR.learn

    def spy(self, *args, **kwargs):
        seen.append(kwargs.get("max_seconds"))
        return learn(self, *args, **kwargs)

    monkeypatch.setattr(MENTOR, "learn", spy)
    compare.compare_algorithms(
        compare.build_parser().parse_args([
            "--env", UGV, "--algos", "mentor-dual", "--seeds", "1", "--budget-timesteps", "10000000",
            "--budget-seconds", "1", "--out", str(tmp_path / "dual"), "--eval-episodes", "2", "--curve-points", "2",
            "--curve-episodes", "1", "--hyperparams", str(tiny_hyperparams),
        ])
    )
    assert seen == [1.0]


def test_compare_rejects_bad_arguments(tmp_path, capsys):
    base = ["--env", UGV, "--budget-timesteps", "10", "--out", str(tmp_path)]
    assert compare.main(base + ["--algos", "ppo,dqn"]) == 2
    assert "unknown algorithm 'dqn'" in capsys.readouterr().err
    assert compare.main(["--env", "NoSuchEnv-v0", "--budget-timesteps", "10", "--out", str(tmp_path)]) == 2
    assert compare.main(base + ["--seeds", "0"]) == 2
    assert compare.main(base + ["--budget-seconds", "0"]) == 2
    assert "budget-seconds must be a positive number" in capsys.readouterr().err
    assert compare.skip_reason("sac", "LunarLander-v3") == "SAC needs a continuous action space"
    assert compare.skip_reason("ppo", "LunarLander-v3") is None


def test_env_kwargs_reach_every_algorithm_and_every_suite(tmp_path, tiny_hyperparams):
    from mentor_trainer import MENTOR

    out = tmp_path / "narrow"
    compare.compare_algorithms(
        compare.build_parser().parse_args([
            "--env", UGV, "--algos", "mentor-single,ppo", "--seeds", "1", "--budget-timesteps", "128",
            "--out", str(out), "--train-eval-episodes", "2", "--curve-points", "1", "--curve-episodes", "2",
            "--hyperparams", str(tiny_hyperparams), "--env-kwargs", json.dumps(NARROW),
        ])
    )
    # Both trained on the narrowed action space: MENTOR keeps the kwargs in its model, PPO its action space.
    mentor = MENTOR.load(out / "models" / "mentor-single_s0.zip")
    assert mentor.env_kwargs["translate_range"] == [0.1, 0.5] and mentor.env_kwargs["scenarios"] == "train"
    assert mentor.action_space.high.tolist() == pytest.approx([1.5, 0.5])
    ppo = PPO.load(out / "models" / "ppo_s0.zip", device="cpu")
    assert ppo.action_space.high.tolist() == pytest.approx([1.5, 0.5])
    assert json.dumps(NARROW) in (out / "summary.md").read_text()


def test_compare_rejects_bad_env_kwargs(tmp_path, capsys):
    base = ["--env", UGV, "--algos", "ppo", "--budget-timesteps", "10", "--out", str(tmp_path)]
    assert compare.main(base + ["--env-kwargs", "[1, 2]"]) == 2
    assert "env-kwargs must be a JSON object" in capsys.readouterr().err
    assert compare.main(base + ["--env-kwargs", "{not json"]) == 2
    assert "env-kwargs must be a JSON object" in capsys.readouterr().err
    assert compare.main(base + ["--env-kwargs", '{"scenarios": "unseen"}']) == 2
    assert "must not set scenarios" in capsys.readouterr().err


def test_env_kwargs_reach_the_curve_and_the_final_evaluation_of_every_algorithm(tmp_path, tiny_hyperparams,
                                                                                 monkeypatch):
    import baselines.suites as suites

    seen = []
    real = suites.evaluate_seeded

    def spy(model, env_id, seeds, *, env_kwargs=None, **kwargs):
        seen.append((type(model).__name__, dict(env_kwargs or {})))
        return real(model, env_id, seeds, env_kwargs=env_kwargs, **kwargs)

    patch_evaluate_seeded(monkeypatch, spy)
    compare.compare_algorithms(
        compare.build_parser().parse_args([
            "--env", UGV, "--algos", "mentor-single,ppo", "--seeds", "1", "--budget-timesteps", "64",
            "--out", str(tmp_path), "--train-eval-episodes", "2", "--curve-points", "1", "--curve-episodes", "1",
            "--hyperparams", str(tiny_hyperparams), "--env-kwargs", json.dumps(NARROW),
        ])
    )
    # Curve points (unseen) and the three final suites, for both algorithms, all on the narrowed moves.
    assert {name for name, _ in seen} == {"MENTOR", "PPO"}
    assert all(kwargs["translate_range"] == [0.1, 0.5] for _, kwargs in seen)
    assert {kwargs["scenarios"] for _, kwargs in seen} == {"train", "unseen", "unseen-large"}


def test_compare_refuses_a_mentor_preset_that_changes_the_env(tmp_path, tiny_hyperparams, capsys):
    entries = yaml.safe_load((tiny_hyperparams / "mentor.yml").read_text())
    entries[UGV]["preset"] = "tuned"  # the narrower moves for MENTOR alone would not be a fair comparison
    (tiny_hyperparams / "mentor.yml").write_text(yaml.safe_dump(entries))
    code = compare.main(["--env", UGV, "--algos", "mentor-single", "--seeds", "1", "--budget-timesteps", "10",
                         "--out", str(tmp_path), "--hyperparams", str(tiny_hyperparams)])
    assert code == 2
    assert "changes the env" in capsys.readouterr().err


def test_train_suite_gives_the_rl_baselines_more_layouts_and_keeps_the_evaluation(tmp_path, tiny_hyperparams,
                                                                                  monkeypatch):
    import baselines.sb3_run as sb3_run
    import baselines.suites as suites

    made, evaluated = [], []
    real_make, real_evaluate = sb3_run.make_native_vec_env, suites.evaluate_seeded

    def make_spy(env_id, n_envs, *, env_kwargs=None, **kwargs):
        made.append(dict(env_kwargs))
        return real_make(env_id, n_envs, env_kwargs=env_kwargs, **kwargs)

    def evaluate_spy(model, env_id, seeds, *, env_kwargs=None, **kwargs):
        evaluated.append(dict(env_kwargs or {})["scenarios"])
        return real_evaluate(model, env_id, seeds, env_kwargs=env_kwargs, **kwargs)

    monkeypatch.setattr(sb3_run, "make_native_vec_env", make_spy)
    patch_evaluate_seeded(monkeypatch, evaluate_spy)
    compare.compare_algorithms(
        compare.build_parser().parse_args([
            "--env", UGV, "--algos", "ppo", "--seeds", "1", "--budget-timesteps", "64", "--out", str(tmp_path),
            "--train-eval-episodes", "2", "--curve-points", "1", "--curve-episodes", "1",
            "--hyperparams", str(tiny_hyperparams), "--train-suite", "train-large",
        ])
    )
    # PPO's training envs run the 800 scenarios of train-large; its table is on the same suites as ever.
    assert [kwargs["scenarios"] for kwargs in made] == ["train-large"]
    assert set(evaluated) == {"train", "unseen", "unseen-large"}
    assert read_csv(tmp_path / "runs.csv")[0]["algo"] == "ppo"
    assert "PPO and SAC trained on the `train-large` suite" in (tmp_path / "summary.md").read_text()


def test_train_suite_is_checked_before_anything_runs(tmp_path, tiny_hyperparams, capsys):
    from baselines import ppo

    base = ["--budget-timesteps", "10", "--out", str(tmp_path / "c"), "--hyperparams", str(tiny_hyperparams)]
    assert compare.main(["--env", UGV, "--algos", "sac", "--train-suite", "unseen", *base]) == 2
    assert "train-suite must be one of" in capsys.readouterr().err
    # MENTOR would run every genome on all 800 scenarios: refused, with what to do instead.
    assert compare.main(["--env", UGV, "--algos", "mentor-dual,sac", "--train-suite", "train-large", *base]) == 2
    assert "refinement_scenarios" in capsys.readouterr().err
    assert compare.main(["--env", "Pendulum-v1", "--algos", "sac", "--train-suite", "train-large", *base]) == 2
    assert "navigation envs only" in capsys.readouterr().err
    assert not (tmp_path / "c" / "runs.csv").exists()
    out = tmp_path / "never"
    assert ppo.main(["--env-id", UGV, "--out", str(out), "--train-suite", "unseen-large"]) == 2
    assert "train-suite must be one of" in capsys.readouterr().err
    assert not out.exists()
