"""The trainer's public names and the import paths users rely on."""

import importlib
import subprocess
import sys
import warnings

import pytest

import mentor_trainer
from mentor_trainer.moved_modules import MOVED


def test_the_public_names_are_pinned():
    assert sorted(mentor_trainer.__all__) == sorted([
        "ACTIVATIONS", "MENTOR", "PRESETS", "ConnectionGene", "GenerationStats", "Genome", "InnovationRegistry",
        "MENTORConfig", "NodeGene", "NodeKind", "Preset", "get_preset", "make_config"])
    for name in mentor_trainer.__all__:
        assert getattr(mentor_trainer, name) is not None


def test_the_figures_namespace_loads_its_functions_on_first_use():
    from mentor_trainer import figures

    assert sorted(figures.__all__) == sorted([
        "GENERATIONS_FILE", "MODEL_FILE", "PLOTS_DIR", "load_generations", "plot_pareto_front", "plot_convergence",
        "plot_niche_sizes", "plot_performance_vs_complexity", "plot_run", "figure_pareto", "figure_niches",
        "add_plot_arguments", "run_plot"])
    from mentor_trainer.figures.run_plots import plot_run

    assert figures.plot_run is plot_run
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        figures.nothing  # noqa: B018


def test_an_old_import_path_gives_the_moved_module_with_a_deprecation_warning():
    # One fresh interpreter for all of them: none of the moved modules is loaded yet there.
    code = (
        "import importlib, json, sys, warnings\n"
        "from mentor_trainer.moved_modules import MOVED\n"
        "warnings.simplefilter('always')\n"
        "bad = []\n"
        "for old, new in sorted(MOVED.items()):\n"
        "    with warnings.catch_warnings(record=True) as caught:\n"
        "        module = importlib.import_module(old)\n"
        "    messages = [str(w.message) for w in caught if w.category is DeprecationWarning]\n"
        "    if module is not importlib.import_module(new) or module.__spec__.name != new \\\n"
        "            or not any(new in m for m in messages):\n"
        "        bad.append(old)\n"
        "print(json.dumps(bad))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
    assert len(MOVED) >= 20
    for new in MOVED.values():
        assert importlib.import_module(new).__name__ == new


def test_the_documented_import_paths_raise_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        from mentor_trainer import MENTOR, MENTORConfig  # noqa: F401
        from mentor_trainer.evaluation.assessment import evaluate_seeded  # noqa: F401
        from mentor_trainer.method.objectives import Objective  # noqa: F401
        from mentor_trainer.presets import get_preset  # noqa: F401
