"""Frozen, validated hyperparameters of MENTOR.

A :class:`MENTORConfig` holds numbers and names only: no run state (the innovation
registry, niches and generators live in the trainer). Every field is checked at
construction, so a bad value fails before any work starts, with a message naming the
argument and what is allowed. The named presets built from it are in
:mod:`mentor_trainer.presets`.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from typing import Any

import torch

from mentor_trainer.evaluation.spaces import ACTION_SQUASHINGS, OBSERVATION_SCALINGS, SENSOR_ENCODINGS
from mentor_trainer.evaluation.workers import SHARD_EPISODES
from mentor_trainer.method.genome import ACTIVATIONS

_PROBABILITIES = (
    "elite_fraction",
    "crossover_prob",
    "weight_mutation_prob",
    "weight_replace_prob",
    "activation_mutation_prob",
    "add_node_prob",
    "add_edge_prob",
    "remove_node_prob",
    "remove_edge_prob",
    "disable_inherit_prob",
    "interniche_mating_prob",
    "top_fraction",
    "stage1_fraction",
    "stage2_seed_fraction",
)


@dataclass(frozen=True)
class MENTORConfig:
    """All hyperparameters of a MENTOR run.

    Population and schedule
    :param population_size: genomes per generation (>= 2).
    :param elite_fraction: share of the population copied unchanged (at least one genome
        when > 0).
    :param tournament_size: candidates per tournament (>= 1).
    :param initial_topology: ``"prescribed"`` (the thesis's start: one hidden layer of
        ``round(hidden_alpha * sqrt(N_i * N_o))`` neurons, fully connected) or ``"minimal"``
        (NEAT's start: inputs wired straight to outputs).
    :param hidden_alpha: the ``alpha`` of the prescribed hidden-layer size.

    Variation
    :param crossover_prob: probability that a child is a crossover of two parents.
    :param disable_inherit_prob: NEAT's rule: a gene disabled in either parent stays
        disabled in the child with this probability (0.75).
    :param weight_mutation_prob: per connection gene, probability of a weight change.
    :param weight_mutation_power: standard deviation of a weight perturbation.
    :param weight_replace_prob: share of weight changes that draw a fresh weight instead
        of perturbing the old one.
    :param weight_init_std: standard deviation of fresh weights.
    :param weight_limit: weights are clipped to ``[-weight_limit, weight_limit]``.
    :param activation_mutation_prob: per hidden node, probability of a new activation.
    :param activation_options: activations a mutation may choose (names of
        :data:`mentor_trainer.method.genome.ACTIVATIONS`).
    :param hidden_activation: activation of the prescribed hidden layer's neurons and of
        hidden nodes added by mutation.
    :param add_node_prob: probability of the add-node mutation (what it applies to
        depends on ``structural_mutation``, as for the three below).
    :param add_edge_prob: probability of the add-connection mutation.
    :param remove_node_prob: probability of the remove-node mutation.
    :param remove_edge_prob: probability of the remove-connection mutation.
    :param structural_mutation: ``"per_genome"``: each structural mutation happens at most
        once per child with its probability (NEAT); ``"per_gene"``: the thesis's per-gene
        reading, each enabled edge is split with ``add_node_prob``, each node sprouts an
        edge with ``add_edge_prob``, each edge / hidden node is removed with its
        probability. The default is ``"per_genome"`` because per-gene node addition splits
        a share of every child's edges each generation, which grows networks faster than
        selection can use the new nodes.

    Niching (:mod:`mentor_trainer.method.niching`)
    :param compatibility_disjoint_coefficient: the ``c2`` of the compatibility distance.
    :param compatibility_excess_coefficient: its ``c1``.
    :param compatibility_weight_coefficient: its ``c3``.
    :param compatibility_threshold: initial niche radius in distance units.
    :param target_niches: the threshold is adapted each generation toward this many
        niches (0 keeps it fixed).
    :param interniche_mating_prob: probability that the second parent comes from another
        niche.

    Fitness under randomness
    :param episodes_per_genome: episodes every genome runs per generation (fresh,
        common seeds for all genomes of a generation).
    :param top_fraction: share of the population (best by the first episodes) that runs
        ``top_extra_episodes`` more; a genome's fitness is the mean over all its episodes.
    :param top_extra_episodes: the extra episodes of the top genomes.

    Final pick (:mod:`mentor_trainer.run.validation`)
    :param validation_champions: when ``learn`` ends, the best genomes of the last this
        many generations are replayed on ``validation_episodes`` episodes of their own and
        the best of them becomes ``best_genome``; 0 (the default) keeps the last
        generation's best. Validation steps are counted in ``validation_timesteps``, not
        in ``num_timesteps``.
    :param validation_episodes: episodes per champion for the validation pick (>= 1).
    :param validation_per_generation: how many of each generation's most-evaluated
        genomes, best first, the archive keeps (1: the generation's best only).
    :param validation_scenarios: for an env with a scenario suite (the navigation envs),
        the suite the champions are replayed on, e.g. ``"validation"`` (new layouts of
        the training designs); ``None`` replays them on the training suite. Needs the env
        given by id or made by ``gymnasium.make`` (it is made again with ``scenarios``
        replaced).

    Dual-stage schedule
    :param stage1_fraction: share of the generation budget spent in stage 1.
    :param stage2_seed_fraction: share of stage 1's final population (best first) that
        seeds stage 2; the rest of stage 2's first population are their mutated children.
    :param stage2_selection: parent selection in stage 2: ``"rank_proportionate"`` (the
        thesis's, linear ranking: the best has twice the average chance) or
        ``"tournament"`` (``tournament_size``, as in the single stage).

    Weight refinement (not in the thesis; :mod:`mentor_trainer.run.refinement`)
    :param refinement_fraction: share of ``learn``'s budget (of its generations, env
        steps and seconds) spent after the generations on CMA-ES over the weights of the
        best genome (after the validation pick, when there is one); 0 (the default)
        turns it off. The generations get the rest, and the dual stage's switch is
        planned on their share. With ``n_generations=G`` the generations are
        ``round((1 - fraction) * G)`` and the refinement runs as many env steps as the
        other generations would have (their mean so far). Every candidate runs each
        scenario of the training suite once (or, without a suite, ``episodes_per_genome
        + top_extra_episodes`` common fresh episodes); with ``validation_champions`` > 0
        the run ends with the pick among the refinement's start, its search mean every 10
        iterations and at the end, and its best candidate, on the validation episodes.
    :param refinement_result: what the refinement leaves as the policy: ``"pick"`` (the
        above) or ``"mean"`` (the search distribution's final mean, whatever validates;
        ``best_fitness`` is then its validation mean, or NaN without a pick).
    :param refinement_popsize: CMA-ES candidates per iteration (>= 2).
    :param refinement_sigma: CMA-ES's initial step size on the weights.
    :param refinement_scenarios: for an env with a scenario suite, the suite the
        candidates run on, e.g. ``"train-large"`` (many layouts of the training designs);
        ``None`` (the default): the training suite. Needs the env given by id or made by
        ``gymnasium.make`` (it is made again with ``scenarios`` replaced).
    :param refinement_episodes: episodes every candidate runs per iteration, on scenarios
        drawn afresh each iteration (without replacement, the same for all candidates);
        ``None`` (the default): every scenario of the suite once, the same each iteration.
        Without a suite: that many common fresh episodes per iteration.

    Evaluation
    :param observation_scaling: ``"none"`` (network inputs are the observations) or
        ``"bounds"`` (Box entries with finite bounds mapped to ``[-1, 1]``; see
        :mod:`mentor_trainer.evaluation.spaces`). The navigation presets use ``"bounds"``.
    :param sensor_encoding: ``"distance"`` (a navigation robot's sensor readings enter
        the network as the other inputs do) or ``"proximity"`` (they enter as
        ``2 exp(-d / c) - 1``, ``c`` an eighth of the sensor range, which spreads the near
        field over the input range; only for envs whose robot has sensors). The tuned
        navigation presets use ``"proximity"``.
    :param action_squashing: how outputs become ``Box`` actions: ``"tanh"`` (squashed
        into the bounds), ``"clip"`` (clipped to them; the raw output inside) or
        ``"linear"`` (``[-1, 1]`` mapped linearly onto the bounds, clipped outside). The
        continuous lander's tuned preset uses ``"clip"``.
    :param n_workers: processes stepping the envs (``None``: one per CPU core). Envs
        without a native vector env run single envs in each process (0: in this
        process); the navigation envs run one native batched env per process (0 or 1:
        one, in this process). See :mod:`mentor_trainer.evaluation.episodes`.
    :param max_nodes: capacity of a compiled network; a genome with more nodes is an
        error, reported, never truncated.
    :param device: torch device of the batched forward pass and of the experience MSTs
        (``"cpu"``, ``"cuda"``, ``"cuda:1"``, ``"mps"``). A device other than the CPU runs
        the forward pass in this process (``n_workers`` 0, or 1 for native vector
        envs): worker processes cannot share it. Not saved with the model: loading gives
        ``"cpu"`` unless ``MENTOR.load(..., device=...)`` says otherwise.
    :param backend: where the episodes run: ``"local"`` (this machine's processes,
        ``n_workers``) or ``"ray"`` (Ray actors on this machine or a cluster, see
        :mod:`mentor_trainer.evaluation.ray_backend` and docs/cluster.md; needs the ``ray`` extra;
        ``n_workers`` is not used then).
    :param ray_address: with ``backend="ray"``: ``None`` starts a Ray of this machine's
        cores when Ray is not initialised in this process yet; ``"auto"`` (the cluster
        ``ray start`` runs on this machine) or ``"host:port"`` joins a cluster.
    :param ray_actors: with ``backend="ray"``: Ray actors stepping the envs, one CPU each
        (``None``: one per CPU of the cluster).
    :param ray_shard_episodes: with ``backend="ray"``: episodes per shard, the unit of
        work an actor takes; with ``sensor_noise`` the noise draws follow the shards, so
        the same seed and ``ray_shard_episodes`` give the same run on any number of actors.
    """

    population_size: int = 150
    elite_fraction: float = 0.05
    tournament_size: int = 5
    initial_topology: str = "prescribed"
    hidden_alpha: float = 1.0

    # Defaults from short LunarLander sweeps (docs/results.md): less crossover and fewer,
    # larger weight changes than NEAT's usual settings; the thesis presets keep p_c 0.85.
    crossover_prob: float = 0.3
    disable_inherit_prob: float = 0.75
    weight_mutation_prob: float = 0.3
    weight_mutation_power: float = 0.5
    weight_replace_prob: float = 0.05
    weight_init_std: float = 1.0
    weight_limit: float = 8.0
    activation_mutation_prob: float = 0.02
    activation_options: tuple[str, ...] = ("linear", "sigmoid", "tanh", "relu")
    hidden_activation: str = "tanh"
    add_node_prob: float = 0.05
    add_edge_prob: float = 0.1
    remove_node_prob: float = 0.02
    remove_edge_prob: float = 0.05
    structural_mutation: str = "per_genome"

    compatibility_disjoint_coefficient: float = 1.0
    compatibility_excess_coefficient: float = 1.0
    compatibility_weight_coefficient: float = 0.5
    compatibility_threshold: float = 3.0
    target_niches: int = 6
    interniche_mating_prob: float = 0.02

    episodes_per_genome: int = 3
    top_fraction: float = 0.2
    top_extra_episodes: int = 7

    validation_champions: int = 0
    validation_episodes: int = 30
    validation_per_generation: int = 1
    validation_scenarios: str | None = None

    stage1_fraction: float = 0.5
    stage2_seed_fraction: float = 0.5
    stage2_selection: str = "rank_proportionate"

    refinement_fraction: float = 0.0
    refinement_popsize: int = 12
    refinement_result: str = "pick"
    refinement_sigma: float = 0.1
    refinement_scenarios: str | None = None
    refinement_episodes: int | None = None

    observation_scaling: str = "none"
    action_squashing: str = "tanh"
    sensor_encoding: str = "distance"
    n_workers: int | None = None
    max_nodes: int = 512
    device: str = "cpu"
    backend: str = "local"
    ray_address: str | None = None
    ray_actors: int | None = None
    ray_shard_episodes: int = SHARD_EPISODES

    def __post_init__(self) -> None:
        _check_int("population_size", self.population_size, minimum=2)
        _check_int("tournament_size", self.tournament_size, minimum=1)
        _check_int("episodes_per_genome", self.episodes_per_genome, minimum=1)
        _check_int("top_extra_episodes", self.top_extra_episodes, minimum=0)
        _check_int("target_niches", self.target_niches, minimum=0)
        _check_int("validation_champions", self.validation_champions, minimum=0)
        _check_int("validation_episodes", self.validation_episodes, minimum=1)
        _check_int("validation_per_generation", self.validation_per_generation, minimum=1)
        for name, example in (("validation_scenarios", "validation"), ("refinement_scenarios", "train-large")):
            value = getattr(self, name)
            if value is not None and (not isinstance(value, str) or not value):
                raise ValueError(
                    f"{name} must be None or the name of a scenario suite of the env (e.g. '{example}'), got {value!r}"
                )
        if self.refinement_episodes is not None:
            _check_int("refinement_episodes", self.refinement_episodes, minimum=1)
        _check_int("refinement_popsize", self.refinement_popsize, minimum=2)
        if self.refinement_result not in ("pick", "mean"):
            raise ValueError(f"refinement_result must be 'pick' or 'mean', got {self.refinement_result!r}")
        if (isinstance(self.refinement_fraction, bool) or not isinstance(self.refinement_fraction, (int, float))
                or not 0.0 <= float(self.refinement_fraction) < 1.0):
            raise ValueError(f"refinement_fraction must be in [0, 1) (0: no refinement), got {self.refinement_fraction!r}")
        if (isinstance(self.refinement_sigma, bool) or not isinstance(self.refinement_sigma, (int, float))
                or not (math.isfinite(self.refinement_sigma) and self.refinement_sigma > 0)):
            raise ValueError(f"refinement_sigma must be a positive number, got {self.refinement_sigma!r}")
        _check_int("max_nodes", self.max_nodes, minimum=2)
        if self.n_workers is not None:
            _check_int("n_workers", self.n_workers, minimum=0)
        _check_device(self.device, self.n_workers)
        _check_backend(self)
        for name in _PROBABILITIES:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0.0 <= float(value) <= 1.0 or math.isnan(value):
                raise ValueError(f"{name} must be a probability in [0, 1], got {value!r}")
        for name in (
            "hidden_alpha",
            "weight_mutation_power",
            "weight_init_std",
            "weight_limit",
            "compatibility_threshold",
        ):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not value > 0 or math.isinf(value):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        for name in (
            "compatibility_disjoint_coefficient",
            "compatibility_excess_coefficient",
            "compatibility_weight_coefficient",
        ):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or value < 0 or math.isinf(value):
                raise ValueError(f"{name} must be a non-negative finite number, got {value!r}")
        if self.stage2_selection not in ("rank_proportionate", "tournament"):
            raise ValueError(
                f"stage2_selection must be 'rank_proportionate' or 'tournament', got {self.stage2_selection!r}"
            )
        if self.observation_scaling not in OBSERVATION_SCALINGS:
            raise ValueError(f"observation_scaling must be one of {OBSERVATION_SCALINGS}, got {self.observation_scaling!r}")
        if self.action_squashing not in ACTION_SQUASHINGS:
            raise ValueError(f"action_squashing must be one of {ACTION_SQUASHINGS}, got {self.action_squashing!r}")
        if self.sensor_encoding not in SENSOR_ENCODINGS:
            raise ValueError(f"sensor_encoding must be one of {SENSOR_ENCODINGS}, got {self.sensor_encoding!r}")
        if self.initial_topology not in ("prescribed", "minimal"):
            raise ValueError(f"initial_topology must be 'prescribed' or 'minimal', got {self.initial_topology!r}")
        if self.structural_mutation not in ("per_genome", "per_gene"):
            raise ValueError(
                f"structural_mutation must be 'per_genome' or 'per_gene', got {self.structural_mutation!r}"
            )
        if self.hidden_activation not in ACTIVATIONS:
            raise ValueError(f"hidden_activation must be one of {ACTIVATIONS}, got {self.hidden_activation!r}")
        options = tuple(self.activation_options)
        if not options or any(a not in ACTIVATIONS for a in options):
            raise ValueError(f"activation_options must be a non-empty subset of {ACTIVATIONS}, got {options!r}")
        object.__setattr__(self, "activation_options", options)

    @property
    def n_elite(self) -> int:
        """Genomes copied unchanged per generation."""
        if self.elite_fraction == 0:
            return 0
        return min(self.population_size - 1, max(1, int(round(self.elite_fraction * self.population_size))))

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["activation_options"] = list(self.activation_options)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> MENTORConfig:
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown MENTOR hyperparameters {unknown}; allowed: {sorted(known)}")
        values = dict(data)
        if "activation_options" in values:
            values["activation_options"] = tuple(values["activation_options"])
        return cls(**values)

    def replace(self, **changes: Any) -> MENTORConfig:
        """A copy with some fields changed (validated again)."""
        return self.from_dict({**self.to_dict(), **changes})


def _check_device(device: object, n_workers: int | None) -> None:
    """``device`` names a torch device that is there; off the CPU, no worker processes."""
    if not isinstance(device, str):
        raise ValueError(f"device must be a torch device name such as 'cpu' or 'cuda', got {device!r}")
    try:
        parsed = torch.device(device)
    except (RuntimeError, ValueError) as error:
        raise ValueError(f"device must be a torch device name such as 'cpu' or 'cuda', got {device!r} ({error})") from None
    if parsed.type == "cpu":
        return
    if parsed.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"device={device!r}, but torch finds no CUDA device here; use device='cpu'")
    if parsed.type == "mps" and not torch.backends.mps.is_available():
        raise ValueError(f"device={device!r}, but torch finds no MPS device here; use device='cpu'")
    if n_workers is not None and n_workers > 1:
        raise ValueError(
            f"device={device!r} runs the forward pass in this process: n_workers must be 0 or 1 (or None), got {n_workers}")


def _check_int(name: str, value: Any, *, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")


#: Values of ``backend``.
BACKENDS = ("local", "ray")
_RAY_ADDRESS = re.compile(r"(ray://)?[^\s:/]+:\d+")


def _check_backend(config: MENTORConfig) -> None:
    if config.backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {config.backend!r}")
    address = config.ray_address
    if address is not None and not (address == "auto" or (isinstance(address, str) and _RAY_ADDRESS.fullmatch(address))):
        raise ValueError(f"ray_address must be None (a Ray of this machine), 'auto' (the cluster `ray start` runs here) "
                         f"or 'host:port' of a cluster's head, got {address!r}")
    if config.ray_actors is not None:
        _check_int("ray_actors", config.ray_actors, minimum=1)
    _check_int("ray_shard_episodes", config.ray_shard_episodes, minimum=1)
    if config.backend == "ray" and config.device != "cpu":
        raise ValueError(f"backend='ray' runs the forward pass in the actors, on their CPUs: device must be 'cpu', "
                         f"got {config.device!r}")
