"""MENTOR: multi-criteria evolution of neural topologies, with Stable-Baselines3's API.

>>> from mentor_trainer import MENTOR
>>> model = MENTOR("CartPole-v1", seed=0).learn(n_generations=5)   # doctest: +SKIP
"""

from mentor_trainer.algorithm import MENTOR
from mentor_trainer.config import MENTORConfig
from mentor_trainer.generation import GenerationStats
from mentor_trainer.genome import ACTIVATIONS, ConnectionGene, Genome, InnovationRegistry, NodeGene, NodeKind
from mentor_trainer.presets import PRESETS, make_config

__all__ = [
    "ACTIVATIONS",
    "MENTOR",
    "PRESETS",
    "ConnectionGene",
    "GenerationStats",
    "Genome",
    "InnovationRegistry",
    "MENTORConfig",
    "NodeGene",
    "NodeKind",
    "make_config",
]
__version__ = "0.1.0"
