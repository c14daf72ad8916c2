"""Import paths of the trainer's modules from before they were grouped into subpackages
(``method``, ``evaluation``, ``run``, ``figures``), kept working for a deprecation period.

Importing an old path gives the module at its new path, the same module object, with a
``DeprecationWarning`` that names the new path. Two old paths became packages and hold
other things now: ``mentor_trainer.evaluation`` (the episode loop is
``mentor_trainer.evaluation.episodes``) and ``mentor_trainer.figures`` (the drawings from
arrays are ``mentor_trainer.figures.drawing``). The env figures moved to their envs
(``mentor_envs.navigation_figures``, ``mentor_envs.solar.figures``); docs/architecture.md
lists every move.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings
from types import ModuleType

#: old import path -> new import path
MOVED: dict[str, str] = {
    "mentor_trainer.genome": "mentor_trainer.method.genome",
    "mentor_trainer.variation": "mentor_trainer.method.variation",
    "mentor_trainer.niching": "mentor_trainer.method.niching",
    "mentor_trainer.reproduction": "mentor_trainer.method.reproduction",
    "mentor_trainer.selection": "mentor_trainer.method.selection",
    "mentor_trainer.objectives": "mentor_trainer.method.objectives",
    "mentor_trainer.experience": "mentor_trainer.method.experience",
    "mentor_trainer.network": "mentor_trainer.evaluation.network",
    "mentor_trainer.spaces": "mentor_trainer.evaluation.spaces",
    "mentor_trainer.runners": "mentor_trainer.evaluation.runners",
    "mentor_trainer.process_pool": "mentor_trainer.evaluation.process_pool",
    "mentor_trainer.ray_backend": "mentor_trainer.evaluation.ray_backend",
    "mentor_trainer.scoring": "mentor_trainer.evaluation.scoring",
    "mentor_trainer.training_env": "mentor_trainer.evaluation.training_env",
    "mentor_trainer.assessment": "mentor_trainer.evaluation.assessment",
    "mentor_trainer.generation": "mentor_trainer.run.generation",
    "mentor_trainer.schedule": "mentor_trainer.run.schedule",
    "mentor_trainer.validation": "mentor_trainer.run.validation",
    "mentor_trainer.refinement": "mentor_trainer.run.refinement",
    "mentor_trainer.run_state": "mentor_trainer.run.state",
    "mentor_trainer.run_directory": "mentor_trainer.run.directory",
    "mentor_trainer.reports": "mentor_trainer.run.reports",
    "mentor_trainer.run_plots": "mentor_trainer.figures.run_plots",
    "mentor_trainer.run_files": "mentor_trainer.figures.records",
    "mentor_trainer.plot_command": "mentor_trainer.figures.plot_command",
    "mentor_trainer.plotting": "mentor_trainer.figures",
}


class MovedModuleFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old path of :data:`MOVED` and loads it as the module at its new path."""

    def __init__(self) -> None:
        self._specs: dict[str, importlib.machinery.ModuleSpec | None] = {}

    def find_spec(self, fullname: str, path: object = None, target: object = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = MOVED[spec.name]
        warnings.warn(f"{spec.name} moved to {new}; import it from there (the old path will go)",
                      DeprecationWarning, stacklevel=2)
        module = importlib.import_module(new)
        self._specs[spec.name] = module.__spec__
        return module

    def exec_module(self, module: ModuleType) -> None:
        # The import system set the old path's spec on the module; it keeps its own.
        for old, spec in list(self._specs.items()):
            if spec is not None and module.__name__ == spec.name:
                module.__spec__ = spec
                del self._specs[old]


def install() -> None:
    """Put the finder on ``sys.meta_path`` (once)."""
    if not any(isinstance(finder, MovedModuleFinder) for finder in sys.meta_path):
        sys.meta_path.append(MovedModuleFinder())
