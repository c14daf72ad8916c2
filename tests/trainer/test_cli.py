"""The mentor command line, end to end on tiny budgets; how the packages layer under it."""

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

from mentor_trainer.cli import main

ROOT = Path(__file__).resolve().parents[2]
TINY = ["population_size=8", "episodes_per_genome=2", "top_extra_episodes=1", "n_workers=0"]


def test_train_evaluate_plot_on_a_gymnasium_env(tmp_path, capsys):
    out = tmp_path / "cartpole"
    assert main(["train", "--env", "CartPole-v1", "--generations", "2", "--out", str(out), "--no-progress",
                 "--eval-episodes", "3", "--json", "--set", *TINY]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["generations"] == 2 and summary["evaluation"]["episodes"] == 3
    for name in ("model.zip", "history.json", "generations.jsonl"):
        assert (out / name).exists()
    assert summary["model"] == str(out / "model.zip") and summary["tensorboard"] == str(out / "tensorboard")
    assert list((out / "tensorboard").glob("MENTOR_*"))

    assert main(["evaluate", str(out / "model.zip"), "--episodes", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["evaluation"]["episodes"] == 2

    assert main(["plot", str(out), "--out", str(tmp_path / "plots")]) == 0
    assert (tmp_path / "plots" / "convergence.png").exists()


def test_train_says_where_its_files_went_and_what_to_run_next(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["train", "--env", "CartPole-v1", "--generations", "1", "--out", str(out), "--no-progress",
                 "--eval-episodes", "2", "--set", *TINY]) == 0
    text = capsys.readouterr().out
    assert "CartPole-v1, MENTOR's defaults, single stage: 1 generations" in text
    assert "fresh seeds (2 episodes): mean return" in text
    for path in (out / "model.zip", out / "history.json", out / "tensorboard"):
        assert str(path) in text and path.exists()
    assert f"mentor evaluate {out / 'model.zip'}" in text
    assert f"mentor plot {out}" in text
    assert f"tensorboard --logdir {out / 'tensorboard'}" in text
    assert "--full" not in text  # the generations asked for: no shorter run to point beyond


def test_train_dual_stage_on_navigation_then_evaluate_counts_the_outcomes(tmp_path, capsys):
    out = tmp_path / "swarm"
    assert main(["train", "--env", "mentor/SwarmNavigation-v0", "--schedule", "dual", "--generations", "2",
                 "--out", str(out), "--no-progress", "--json", "--set", *TINY]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["schedule"] == "dual"
    assert summary["preset"] == "tuned-swarm"  # the thesis's hyperparameters on narrower moves
    from mentor_trainer import MENTOR

    assert MENTOR.load(out / "model.zip").env_kwargs["translate_range"] == [0.01, 0.04]
    sizes = {"train": 20, "unseen": 10, "unseen-large": 50}  # every scenario of each suite once
    for suite, n in sizes.items():
        report = summary["evaluation"][suite]
        assert report["episodes"] == n
        assert sum(report["outcomes"].values()) == n
        assert report["outcomes"]["success"] / n == pytest.approx(report["mean_is_success"], abs=1e-3)
    records = [json.loads(line) for line in (out / "generations.jsonl").read_text().splitlines()]
    assert records[0]["objective_names"] == ["performance", "experience"]
    assert [r["stage"] for r in records] == [1, 2]

    # mentor evaluate on the unseen suite: the same outcomes, as counts and shares.
    assert main(["evaluate", str(out / "model.zip"), "--scenarios", "unseen", "--json"]) == 0
    unseen = json.loads(capsys.readouterr().out)["evaluation"]["unseen"]
    assert unseen == summary["evaluation"]["unseen"]
    counts, shares = unseen["outcomes"], unseen["outcome_shares"]
    assert set(counts) == {"success", "collision", "time_out"} and sum(counts.values()) == 10
    assert shares == {k: pytest.approx(v / 10) for k, v in counts.items()}
    assert main(["evaluate", str(out / "model.zip"), "--scenarios", "unseen"]) == 0
    text = capsys.readouterr().out
    assert "unseen (10 episodes)" in text
    assert (f"success {counts['success']} ({shares['success']:.0%}), collision {counts['collision']} "
            f"({shares['collision']:.0%}), time-out {counts['time_out']} ({shares['time_out']:.0%})") in text


def test_train_uses_the_tuned_preset_of_a_gymnasium_benchmark(tmp_path, capsys):
    out = tmp_path / "pendulum"
    assert main(["train", "--env", "Pendulum-v1", "--generations", "2", "--out", str(out), "--no-progress",
                 "--eval-episodes", "2", "--json", "--set", *TINY]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["preset"] == "tuned-pendulum"
    # The tuned preset ends with the validation pick: 30 episodes of 200 steps for each
    # of the 2 generations' champions.
    assert summary["validation_env_steps"] == 2 * 30 * 200
    assert main(["train", "--env", "Pendulum-v1", "--preset", "default", "--generations", "1", "--out",
                 str(tmp_path / "plain"), "--no-progress", "--eval-episodes", "1", "--json", "--set", *TINY]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["preset"] == "default" and summary["validation_env_steps"] == 0


class _Stop(Exception):
    pass


@pytest.fixture
def learn_calls(monkeypatch):
    """The budgets ``mentor train`` passes to ``learn``, which then stops the command."""
    from mentor_trainer import MENTOR

    calls = []

    def learn(self, **kwargs):
        calls.append({"preset": self.preset, **kwargs})
        raise _Stop

    monkeypatch.setattr(MENTOR, "learn", learn)
    return calls


def test_the_default_run_is_the_quick_budget_and_the_full_one_is_a_flag_away(tmp_path, learn_calls, capsys):
    from mentor_trainer.cli import DEFAULT_GENERATIONS, QUICK_GENERATIONS
    from mentor_trainer.presets import PRESET_GENERATIONS

    for argv in ([], ["--full"], ["--generations", "7"], ["--preset", "thesis"]):
        with pytest.raises(_Stop):
            main(["train", "--out", str(tmp_path / "run"), "--no-progress", *argv, "--set", "n_workers=0"])
    quick, full, given, thesis = learn_calls
    assert quick["preset"] == "tuned-lunarlander" and quick["n_generations"] == QUICK_GENERATIONS["tuned-lunarlander"]
    assert full["n_generations"] == DEFAULT_GENERATIONS > quick["n_generations"]  # the preset records none of its own
    assert given["n_generations"] == 7
    # A preset without a quick budget runs its own full count.
    assert thesis["preset"] == "thesis-lunarlander" and thesis["n_generations"] == PRESET_GENERATIONS["thesis-lunarlander"]
    assert main(["train", "--out", str(tmp_path / "run"), "--full", "--generations", "3"]) == 2
    assert "--full" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["train", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--full" in text and f"tuned-lunarlander {QUICK_GENERATIONS['tuned-lunarlander']}" in text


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


# --- the layering -------------------------------------------------------------------------------
def _imported_after(code: str) -> list[str]:
    """The project modules of baselines, benchmarks and examples imported after ``code`` runs."""
    script = (
        "import sys\n" + code + "\n"
        "print('modules:', *sorted(m for m in sys.modules if m.split('.')[0] in ('baselines', 'benchmarks', 'examples')))"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    return done.stdout.rsplit("modules:", 1)[1].split()


def test_mentor_train_does_not_import_the_baselines():
    assert _imported_after("from mentor_trainer.cli import build_parser\nbuild_parser(['train'])") == []
    run_help = "from mentor_trainer.cli import main\ntry:\n    main(['train', '--help'])\nexcept SystemExit:\n    pass"
    assert _imported_after(run_help) == []


def test_compare_is_a_mentor_command_from_its_entry_point(capsys):
    from mentor_trainer.cli import COMMAND_GROUP, command_entry_points

    assert command_entry_points()["compare"].value == "baselines.compare:register"
    assert _imported_after("from mentor_trainer.cli import build_parser\nbuild_parser(['compare'])") != []
    with pytest.raises(SystemExit):
        main(["compare", "--help"])
    text = capsys.readouterr().out
    assert "--budget-timesteps" in text and "--algos" in text
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "compare" in capsys.readouterr().out
    assert COMMAND_GROUP == "mentor.commands"


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_the_trainer_imports_none_of_the_packages_above_it():
    for path in sorted((ROOT / "mentor_trainer").rglob("*.py")):
        above = {name for name in _imports(path) if name.split(".")[0] in ("baselines", "benchmarks", "examples")}
        assert not above, (path.name, above)


def test_nothing_imports_the_command_line_module():
    for folder in ("baselines", "benchmarks", "examples", "mentor_trainer", "mentor_envs"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            assert "mentor_trainer.cli" not in _imports(path), path
