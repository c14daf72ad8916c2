"""Baselines and the comparison: the end-to-end table, the scripts, the shared rules."""

import csv
import json
import math
import os
import subprocess
import sys
import types
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3 import PPO, SAC

from baselines import compare
from baselines.common import (
    HYPERPARAMS_DIR,
    WallTimeBudget,
    evaluate_suites,
    field_docstrings,
    load_hyperparameters,
    parse_args,
    policy_size,
)
from mentor_envs.catalog import suite_size

ROOT = Path(__file__).resolve().parents[1]
UGV = "mentor/UGVNavigation-v0"

TINY = {
    "ppo": {
        UGV: dict(n_envs=2, n_timesteps=128, policy="MlpPolicy", n_steps=64, batch_size=32, n_epochs=1),
        "Pendulum-v1": dict(n_envs=2, n_timesteps=128, policy="MlpPolicy", n_steps=64, batch_size=32, n_epochs=1),
    },
    "sac": {
        UGV: dict(n_timesteps=128, policy="MlpPolicy", learning_starts=32, batch_size=16, train_freq=8,
                  policy_kwargs={"net_arch": [8, 8]}),
        "Pendulum-v1": dict(n_timesteps=128, policy="MlpPolicy", learning_starts=32, batch_size=16, train_freq=8,
                            policy_kwargs={"net_arch": [8, 8]}),
    },
    "mentor": {
        # The real entries' preset (it implies env kwargs, see test_every_algorithm_sees_the_same_observation).
        UGV: dict(preset="thesis-ugv", population_size=6, episodes_per_genome=1, top_extra_episodes=1, n_workers=0),
        "Pendulum-v1": dict(population_size=4, episodes_per_genome=1, top_extra_episodes=0, n_workers=0),
    },
}


@pytest.fixture
def tiny_hyperparams(tmp_path):
    folder = tmp_path / "hyperparams"
    folder.mkdir()
    for algo, entries in TINY.items():
        (folder / f"{algo}.yml").write_text(yaml.safe_dump(entries))
    return folder


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.fixture
def fake_clock(monkeypatch):
    """``time.perf_counter`` as a clock the test drives: it reads ``clock["now"]`` and moves
    on by ``clock["tick"]`` seconds at every reading, so a run under a time budget stops
    after a fixed number of readings, however fast the machine is."""
    clock = {"now": 100.0, "tick": 0.0}

    def perf_counter():
        clock["now"] += clock["tick"]
        return clock["now"]

    monkeypatch.setattr("time.perf_counter", perf_counter)
    return clock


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


def test_wall_time_budget_stops_training_and_does_not_count_curve_time(fake_clock):
    clock = fake_clock

    class Curve:
        eval_seconds = 0.0

    curve = Curve()
    budget = WallTimeBudget(10.0, exclude=[curve])
    budget.model = types.SimpleNamespace(num_timesteps=0)  # on_step reads the model's step count
    budget.on_training_start({}, {})
    clock["now"] = 108.0
    assert budget.on_step() is True
    curve.eval_seconds = 5.0  # 5 of the 12 s were learning-curve evaluations: 7 s of training
    clock["now"] = 112.0
    assert budget.on_step() is True and budget.elapsed == pytest.approx(7.0)
    clock["now"] = 115.0
    assert budget.on_step() is False
    with pytest.raises(ValueError, match="seconds must be a positive number"):
        WallTimeBudget(0.0)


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


@pytest.mark.parametrize("script", ["ppo", "sac"])
def test_script_smoke_in_a_subprocess(script, tmp_path, tiny_hyperparams):
    out = tmp_path / script
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(
        [sys.executable, "-m", f"baselines.{script}", "--env-id", UGV, "--total-timesteps", "128",
         "--out", str(out), "--hyperparams", str(tiny_hyperparams), "--train-eval-episodes", "2",
         "--curve-points", "1", "--curve-episodes", "1"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path, env=env,
    )
    assert done.returncode == 0, done.stderr
    assert "[unseen, 10 episodes] success" in done.stdout
    assert (out / "model.zip").is_file() and (out / "result.json").is_file()
    assert [p.name for p in (out / "tensorboard").iterdir()] == [f"{script.upper()}_1"]


@pytest.mark.parametrize("algo", ["ppo", "sac", "mentor"])
def test_every_hyperparameter_entry_builds_a_model(algo):
    from mentor_trainer import MENTOR

    entries = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
    assert set(entries) >= {UGV, "mentor/SwarmNavigation-v0", "Pendulum-v1"}
    for env_id in entries:
        hp = load_hyperparameters(algo, env_id)
        if algo == "mentor":
            hp.pop("preset", None)
            MENTOR(env_id, preset=entries[env_id].get("preset"), n_workers=0,
                   **{k: v for k, v in hp.items() if k != "n_workers"}).close()
            continue
        hp.pop("n_envs", None)
        assert int(hp.pop("n_timesteps")) > 0
        model_class = {"ppo": PPO, "sac": SAC}[algo]
        model_class(hp.pop("policy"), gym.make(env_id), device="cpu", **hp)


@pytest.mark.parametrize("env_id", [UGV, "mentor/SwarmNavigation-v0"])
def test_every_algorithm_sees_the_same_observation(env_id):
    from baselines.common import train_env_kwargs
    from mentor_trainer import MENTOR

    preset = load_hyperparameters("mentor", env_id)["preset"]
    mentor = MENTOR(env_id, preset=preset, env_kwargs=train_env_kwargs(env_id), population_size=2, n_workers=0)
    sb3_env = gym.make(env_id, **train_env_kwargs(env_id))
    assert mentor.observation_space.shape == sb3_env.observation_space.shape
    n_sensors = sb3_env.unwrapped.robot.n_sensors
    assert sb3_env.observation_space.shape == (n_sensors + 3,)  # the thesis's inputs: 11 (UGV) / 6
    mentor.close()


def test_load_hyperparameters_names_what_is_missing(tmp_path):
    with pytest.raises(ValueError, match="no entry for env 'CartPole-v1'"):
        load_hyperparameters("ppo", "CartPole-v1")
    with pytest.raises(ValueError, match="no hyperparameter file"):
        load_hyperparameters("dqn", UGV, tmp_path)


def test_a_hyperparameter_folder_may_hold_one_algorithm_only(tmp_path):
    (tmp_path / "mentor.yml").write_text(f"{UGV}:\n  preset: thesis-ugv\n  population_size: 12\n")
    assert load_hyperparameters("mentor", UGV, tmp_path) == {"preset": "thesis-ugv", "population_size": 12}
    assert load_hyperparameters("ppo", UGV, tmp_path) == load_hyperparameters("ppo", UGV)  # the default file
    with pytest.raises(ValueError, match="no entry for env"):
        load_hyperparameters("mentor", "Pendulum-v1", tmp_path)  # the folder's own file, not the default
    with pytest.raises(ValueError, match="hyperparams: no folder"):
        load_hyperparameters("ppo", UGV, tmp_path / "typo")  # a mistyped folder is no silent default


def test_policy_size_counts_the_actor_path_only():
    env = gym.make(UGV)
    ppo = PPO("MlpPolicy", env, device="cpu")
    # 15 -> 64 -> 64 -> 2: weights + biases, 2 FLOPs each, + 128 tanh units at 12 FLOPs;
    # the value network (another 5,249 parameters) is not on the acting path.
    weights = 15 * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2
    assert policy_size(ppo) == (weights, 2 * weights + 128 * 12)
    sac = SAC("MlpPolicy", env, device="cpu", policy_kwargs={"net_arch": [32, 32]})
    # actor: 15 -> 32 -> 32 (ReLU), mean and log-std heads, tanh squashing of 2 actions.
    weights = 15 * 32 + 32 + 32 * 32 + 32 + 2 * (32 * 2 + 2)
    assert policy_size(sac) == (weights, 2 * weights + 64 * 1 + 2 * 12)


def test_one_evaluation_rule_for_every_policy():
    class Constant:
        def predict(self, obs, deterministic=True):
            return np.tile(np.array([0.0, 0.1], dtype=np.float32), (len(obs), 1)), None

    results = evaluate_suites(Constant(), UGV, train_episodes=4)
    assert set(results) == {"train", "unseen", "unseen-large"}
    assert results["train"].episodes == 4 and results["unseen"].episodes == suite_size(UGV, scenarios="unseen") == 10
    assert results["unseen-large"].episodes == 50
    for suite in results.values():
        assert 0 <= suite.success_rate <= 1 and math.isfinite(suite.mean_performance)
    again = evaluate_suites(Constant(), UGV, train_episodes=4)
    assert again == results


def test_dataclass_cli_reads_field_docstrings():
    from baselines.ppo import Args

    docs = field_docstrings(Args)
    assert docs["total_timesteps"].startswith("env-step budget")
    args = parse_args(Args, ["--env-id", "Pendulum-v1", "--total-timesteps", "64", "--train-eval-episodes", "3"])
    assert (args.env_id, args.total_timesteps, args.train_eval_episodes, args.seed) == ("Pendulum-v1", 64, 3, 0)


NARROW = {"rotate_range": [-1.5, 1.5], "translate_range": [0.1, 0.5]}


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


def test_evaluation_suites_use_the_env_kwargs():
    from baselines.common import evaluation_suites

    for name, plan in evaluation_suites(UGV, 5, train_episodes=3, env_kwargs=NARROW).items():
        assert plan["env_kwargs"]["translate_range"] == [0.1, 0.5]
        assert plan["env_kwargs"]["scenarios"] == name and plan["env_kwargs"]["include_pose"] is False

    class Far:  # always asks for the longest translation
        def predict(self, obs, deterministic=True):
            return np.tile(np.array([0.0, 2.0], dtype=np.float32), (len(obs), 1)), None

    wide = evaluate_suites(Far(), UGV, train_episodes=3)["train"]
    narrow = evaluate_suites(Far(), UGV, train_episodes=3, env_kwargs=NARROW)["train"]
    assert narrow.mean_return != wide.mean_return  # the 2.0 m asked for is clipped to 0.5 m


def test_compare_rejects_bad_env_kwargs(tmp_path, capsys):
    base = ["--env", UGV, "--algos", "ppo", "--budget-timesteps", "10", "--out", str(tmp_path)]
    assert compare.main(base + ["--env-kwargs", "[1, 2]"]) == 2
    assert "env-kwargs must be a JSON object" in capsys.readouterr().err
    assert compare.main(base + ["--env-kwargs", "{not json"]) == 2
    assert "env-kwargs must be a JSON object" in capsys.readouterr().err
    assert compare.main(base + ["--env-kwargs", '{"scenarios": "unseen"}']) == 2
    assert "must not set scenarios" in capsys.readouterr().err


def test_mentor_policy_size_counts_the_squashing_it_uses():
    from mentor_trainer import MENTOR
    from mentor_trainer.network import forward_flops

    # Pendulum has one action dimension: one tanh, no cost for a clip, a multiply-add for the linear map.
    for squashing, squash_flops in (("tanh", 12), ("clip", 0), ("linear", 2)):
        model = MENTOR("Pendulum-v1", population_size=2, n_workers=0, seed=0, action_squashing=squashing)
        genome = model.population[0]
        assert policy_size(model) == (genome.num_enabled_connections, forward_flops(genome) + squash_flops)
        model.close()


def test_mentor_policy_size_counts_the_proximity_map():
    from mentor_trainer import MENTOR
    from mentor_trainer.network import forward_flops
    from mentor_trainer.spaces import PROXIMITY_FLOPS

    model = MENTOR("mentor/SwarmNavigation-v0", preset="tuned", population_size=2, n_workers=0, seed=0)
    assert model.config.sensor_encoding == "proximity" and model.config.action_squashing == "clip"
    genome = model.population[0]
    assert policy_size(model) == (genome.num_enabled_connections, forward_flops(genome) + 3 * PROXIMITY_FLOPS)
    model.close()


def test_sensor_encoding_puts_mentors_proximity_map_inside_an_sb3_policy(tmp_path):
    import torch

    from baselines.features import apply_sensor_encoding
    from mentor_trainer.spaces import PROXIMITY_FLOPS, ObservationAdapter

    env_kwargs = {"include_pose": False}
    hp = {"policy_kwargs": {"net_arch": [8, 8]}}
    apply_sensor_encoding("proximity", UGV, env_kwargs, hp)
    env = gym.make(UGV, **env_kwargs)
    model = SAC("MlpPolicy", env, device="cpu", seed=0, **hp)
    obs = np.stack([env.reset(seed=k)[0] for k in range(8)])
    # The actor's inputs are MENTOR's: sensors as proximities, the rest as observed.
    features = model.policy.actor.features_extractor(torch.as_tensor(obs)).numpy()
    assert np.allclose(features, ObservationAdapter(env.observation_space, "none", "proximity", n_sensors=8)(obs),
                       atol=1e-6)
    plain = SAC("MlpPolicy", env, device="cpu", seed=0, policy_kwargs={"net_arch": [8, 8]})
    params, flops = policy_size(plain)
    assert policy_size(model) == (params, flops + 8 * PROXIMITY_FLOPS)
    model.save(tmp_path / "sac")
    loaded = SAC.load(tmp_path / "sac.zip", device="cpu")
    assert np.array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    with pytest.raises(ValueError, match="sensor_encoding"):
        apply_sensor_encoding("proximity", "Pendulum-v1", {}, {})
    with pytest.raises(ValueError, match="sensor_encoding"):
        apply_sensor_encoding("sonar", UGV, env_kwargs, {})
    # Remembered readings (sensor_memory) are sensor entries too.
    memory = {"policy_kwargs": {}}
    apply_sensor_encoding("proximity", UGV, {"sensor_memory": 1}, memory)
    assert memory["policy_kwargs"]["features_extractor_kwargs"] == {"n_sensors": 16}


def test_env_kwargs_reach_the_curve_and_the_final_evaluation_of_every_algorithm(tmp_path, tiny_hyperparams,
                                                                                 monkeypatch):
    import baselines.common as common

    seen = []
    real = common.evaluate_seeded

    def spy(model, env_id, seeds, *, env_kwargs=None, **kwargs):
        seen.append((type(model).__name__, dict(env_kwargs or {})))
        return real(model, env_id, seeds, env_kwargs=env_kwargs, **kwargs)

    monkeypatch.setattr(common, "evaluate_seeded", spy)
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


def test_script_rejects_bad_env_kwargs_before_writing(tmp_path, capsys):
    from baselines import ppo

    out = tmp_path / "never"
    assert ppo.main(["--env-id", UGV, "--out", str(out), "--env-kwargs", '{"scenarios": "unseen"}']) == 2
    assert "must not set scenarios" in capsys.readouterr().err
    assert not out.exists()


def test_train_suite_gives_the_rl_baselines_more_layouts_and_keeps_the_evaluation(tmp_path, tiny_hyperparams,
                                                                                  monkeypatch):
    import baselines.common as common
    import baselines.sb3_run as sb3_run

    made, evaluated = [], []
    real_make, real_evaluate = sb3_run.make_native_vec_env, common.evaluate_seeded

    def make_spy(env_id, n_envs, *, env_kwargs=None, **kwargs):
        made.append(dict(env_kwargs))
        return real_make(env_id, n_envs, env_kwargs=env_kwargs, **kwargs)

    def evaluate_spy(model, env_id, seeds, *, env_kwargs=None, **kwargs):
        evaluated.append(dict(env_kwargs or {})["scenarios"])
        return real_evaluate(model, env_id, seeds, env_kwargs=env_kwargs, **kwargs)

    monkeypatch.setattr(sb3_run, "make_native_vec_env", make_spy)
    monkeypatch.setattr(common, "evaluate_seeded", evaluate_spy)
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
