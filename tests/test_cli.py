"""The mentor command line, end to end on tiny budgets."""

import json

from mentor_trainer.cli import main

TINY = ["population_size=8", "episodes_per_genome=2", "top_extra_episodes=1", "n_workers=0"]


def test_train_evaluate_plot_on_a_gymnasium_env(tmp_path, capsys):
    out = tmp_path / "cartpole"
    assert main(["train", "--env", "CartPole-v1", "--generations", "2", "--out", str(out), "--no-progress",
                 "--eval-episodes", "3", "--set", *TINY]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["generations"] == 2 and summary["evaluation"]["episodes"] == 3
    for name in ("model.zip", "history.json", "generations.jsonl"):
        assert (out / name).exists()
    assert list((out / "tensorboard").glob("MENTOR_*"))

    assert main(["evaluate", str(out / "model.zip"), "--episodes", "2"]) == 0
    assert json.loads(capsys.readouterr().out)["evaluation"]["episodes"] == 2

    assert main(["plot", str(out), "--out", str(tmp_path / "plots")]) == 0
    assert (tmp_path / "plots" / "convergence.png").exists()


def test_train_dual_stage_on_navigation_reports_both_suites(tmp_path, capsys):
    out = tmp_path / "swarm"
    assert main(["train", "--env", "mentor/SwarmNavigation-v0", "--schedule", "dual", "--generations", "2",
                 "--out", str(out), "--no-progress", "--set", *TINY]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["schedule"] == "dual"
    assert summary["preset"] == "tuned-swarm"  # the thesis's hyperparameters on narrower moves
    from mentor_trainer import MENTOR

    assert MENTOR.load(out / "model.zip").env_kwargs["translate_range"] == [0.01, 0.04]
    assert summary["evaluation"]["train"]["episodes"] == 20  # every train scenario once
    assert summary["evaluation"]["unseen"]["episodes"] == 10  # every unseen start/goal pair
    assert summary["evaluation"]["unseen-large"]["episodes"] == 50
    records = [json.loads(line) for line in (out / "generations.jsonl").read_text().splitlines()]
    assert records[0]["objective_names"] == ["performance", "experience"]
    assert [r["stage"] for r in records] == [1, 2]


def test_train_uses_the_tuned_preset_of_a_gymnasium_benchmark(tmp_path, capsys):
    out = tmp_path / "pendulum"
    assert main(["train", "--env", "Pendulum-v1", "--generations", "2", "--out", str(out), "--no-progress",
                 "--eval-episodes", "2", "--set", *TINY]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["preset"] == "tuned-pendulum"
    # The tuned preset ends with the validation pick: 30 episodes of 200 steps for each
    # of the 2 generations' champions.
    assert summary["validation_env_steps"] == 2 * 30 * 200
    assert main(["train", "--env", "Pendulum-v1", "--preset", "default", "--generations", "1", "--out",
                 str(tmp_path / "plain"), "--no-progress", "--eval-episodes", "1", "--set", *TINY]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["preset"] == "default" and summary["validation_env_steps"] == 0


def test_bad_hyperparameter_is_a_clear_error(tmp_path, capsys):
    code = main(["train", "--env", "CartPole-v1", "--generations", "1", "--out", str(tmp_path), "--no-progress",
                 "--set", "population_size=1"])
    assert code == 2
    assert "population_size" in capsys.readouterr().err


def test_bad_env_kwargs_are_a_clear_error(tmp_path, capsys):
    for text in ("[1]", "{oops"):
        code = main(["train", "--env", "CartPole-v1", "--generations", "1", "--out", str(tmp_path), "--no-progress",
                     "--env-kwargs", text])
        assert code == 2
        assert "--env-kwargs must be a JSON object" in capsys.readouterr().err
