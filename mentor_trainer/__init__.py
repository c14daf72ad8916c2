"""MENTOR: multi-criteria evolution of neural topologies, with Stable-Baselines3's API.

>>> from mentor_trainer import MENTOR
>>> model = MENTOR("CartPole-v1", seed=0).learn(n_generations=5)   # doctest: +SKIP

The package's folders are its architecture (docs/architecture.md): ``method`` (genomes,
variation, niching, selection, objectives), ``evaluation`` (the batched network, encoding,
the runners, scoring), ``run`` (the generation loop, schedule, validation pick, refinement,
state, files) and ``figures``; the public API (this module's ``__all__``, the config, the
presets, save/load and export) stands at the top.
"""

from mentor_trainer.algorithm import MENTOR
from mentor_trainer.config import MENTORConfig
from mentor_trainer.method.genome import ACTIVATIONS, ConnectionGene, Genome, InnovationRegistry, NodeGene, NodeKind
from mentor_trainer.moved_modules import install as _install_moved_modules
from mentor_trainer.presets import PRESETS, Preset, get_preset, make_config
from mentor_trainer.run.generation import GenerationStats

_install_moved_modules()  # old import paths keep working, with a DeprecationWarning

__all__ = [
    "ACTIVATIONS",
    "MENTOR",
    "PRESETS",
    "Preset",
    "ConnectionGene",
    "GenerationStats",
    "Genome",
    "InnovationRegistry",
    "MENTORConfig",
    "NodeGene",
    "NodeKind",
    "get_preset",
    "make_config",
]
__version__ = "0.1.0"
