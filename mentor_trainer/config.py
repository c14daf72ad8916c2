"""Frozen, validated hyperparameters of MENTOR and the thesis presets (SPEC 3).

A :class:`MENTORConfig` holds numbers and names only: no run state (the innovation
registry, niches and generators live in the trainer). Every field is checked at
construction, so a bad value fails before any work starts, with a message naming the
argument and what is allowed.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from mentor_trainer.genome import ACTIVATIONS
from mentor_trainer.spaces import ACTION_SQUASHINGS, OBSERVATION_SCALINGS, SENSOR_ENCODINGS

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
    :param initial_topology: ``"prescribed"`` (SPEC 2: one hidden layer of
        ``round(hidden_alpha * sqrt(N_i * N_o))`` neurons, fully connected) or ``"minimal"``
        (NEAT's start: inputs wired straight to outputs).
    :param hidden_alpha: the ``alpha`` of the prescribed hidden-layer size.

    Variation (SPEC 3)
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
        :data:`mentor_trainer.genome.ACTIVATIONS`).
    :param hidden_activation: activation of the prescribed hidden layer's neurons and of
        hidden nodes added by mutation.
    :param add_node_prob, add_edge_prob, remove_node_prob, remove_edge_prob: probabilities
        of the structural mutations; what they apply to depends on ``structural_mutation``.
    :param structural_mutation: ``"per_genome"``: each structural mutation happens at most
        once per child with its probability (NEAT); ``"per_gene"``: the thesis's per-gene
        reading, each enabled edge is split with ``add_node_prob``, each node sprouts an
        edge with ``add_edge_prob``, each edge / hidden node is removed with its
        probability. The default is ``"per_genome"`` because per-gene node addition at the
        thesis's 0.05 adds about four nodes per generation to a 78-edge network, which
        bloats networks without improving them (measured in the benchmarks).

    Niching (SPEC 4)
    :param compatibility_disjoint_coefficient, compatibility_excess_coefficient,
        compatibility_weight_coefficient: the ``c2``, ``c1`` and ``c3`` of the distance.
    :param compatibility_threshold: initial niche radius in distance units.
    :param target_niches: the threshold is adapted each generation toward this many
        niches (0 keeps it fixed).
    :param interniche_mating_prob: probability that the second parent comes from another
        niche.

    Fitness under randomness (SPEC 6)
    :param episodes_per_genome: episodes every genome runs per generation (fresh,
        common seeds for all genomes of a generation).
    :param top_fraction: share of the population (best by the first episodes) that runs
        ``top_extra_episodes`` more; a genome's fitness is the mean over all its episodes.
    :param top_extra_episodes: the extra episodes of the top genomes.

    Final pick (:mod:`mentor_trainer.validation`)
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

    Dual-stage schedule (SPEC 8)
    :param stage1_fraction: share of the generation budget spent in stage 1.
    :param stage2_seed_fraction: share of stage 1's final population (best first) that
        seeds stage 2; the rest of stage 2's first population are their mutated children.
    :param stage2_selection: parent selection in stage 2: ``"rank_proportionate"`` (the
        thesis's, linear ranking: the best has twice the average chance) or
        ``"tournament"`` (``tournament_size``, as in the single stage).

    Weight refinement (not in the thesis; :mod:`mentor_trainer.refinement`)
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
        :mod:`mentor_trainer.spaces`). The navigation presets use ``"bounds"``.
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
        one, in this process). See :mod:`mentor_trainer.evaluation`.
    :param max_nodes: capacity of a compiled network; a genome with more nodes is an
        error, reported, never truncated.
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


def _check_int(name: str, value: Any, *, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")


#: The tuned presets end with the validation pick among the last 12 generations' bests,
#: 30 episodes each (chosen on Pendulum-v1: the same pick with 30 or 100 episodes, from
#: the last 6, 12 or 20 champions; docs/results.md).
_VALIDATION_PICK: dict[str, Any] = dict(validation_champions=12, validation_episodes=30)

#: The thesis's parameter tables (SPEC 3) as named presets, plus settings tuned here.
#: Values not in the thesis tables keep the defaults above. "Generations" of the thesis
#: is a budget, not a hyperparameter: it is given to ``learn(n_generations=...)`` and
#: recorded in :data:`PRESET_GENERATIONS`.
PRESETS: dict[str, dict[str, Any]] = {
    "default": {},
    "thesis-lunarlander": dict(
        population_size=500,
        elite_fraction=0.05,
        crossover_prob=0.85,
        weight_mutation_prob=0.085,
        add_node_prob=0.05,
        add_edge_prob=0.01,
        # Not in the thesis table; the value the measured runs used (docs/results.md).
        weight_mutation_power=0.3,
        # Not in the thesis table: the tournament size of the measured runs (docs/results.md).
        tournament_size=3,
    ),
    "thesis-pendulum": dict(
        population_size=400,
        elite_fraction=0.05,
        crossover_prob=0.85,
        weight_mutation_prob=0.085,
        add_node_prob=0.05,
        add_edge_prob=0.01,
        # Not in the thesis table; the value the measured runs used (docs/results.md).
        weight_mutation_power=0.3,
        # Not in the thesis table: the tournament size of the measured runs (docs/results.md).
        tournament_size=3,
    ),
    "thesis-ugv": dict(
        population_size=100,
        elite_fraction=0.02,
        crossover_prob=0.85,
        weight_mutation_prob=0.25,
        add_node_prob=0.05,
        add_edge_prob=0.03,
        # Not in the thesis table; tuned here: 0.1 instead of 0.3 took the Swarm-robot's
        # unseen success from 0.1 to 0.6 and the UGV's from 0.0 to 0.4 (seed 0).
        weight_mutation_power=0.1,
        # 80 training scenarios: every genome runs 20, the best fifth the other 60 too.
        episodes_per_genome=20,
        top_fraction=0.2,
        top_extra_episodes=60,
        # Not in the thesis table: the tournament size of the measured runs (docs/results.md).
        tournament_size=3,
        # Not in the thesis: sensors (0-4 m), signal (0-10) and gradients (-1..1) mapped to
        # [-1, 1], so one mutation power suits every input (docs/results.md).
        observation_scaling="bounds",
    ),
    "thesis-swarm": dict(
        population_size=100,
        elite_fraction=0.02,
        crossover_prob=0.85,
        weight_mutation_prob=0.25,
        add_node_prob=0.08,
        add_edge_prob=0.5,
        # Not in the thesis table; tuned here: 0.1 instead of 0.3 took the Swarm-robot's
        # unseen success from 0.1 to 0.6 and the UGV's from 0.0 to 0.4 (seed 0).
        weight_mutation_power=0.1,
        # 20 training scenarios: every genome runs 10, the best fifth the other 10 too.
        episodes_per_genome=10,
        top_fraction=0.2,
        top_extra_episodes=10,
        # Not in the thesis table: the tournament size of the measured runs (docs/results.md).
        tournament_size=3,
        # Not in the thesis: sensors (0-0.5 m), signal (0-25) and gradients mapped to [-1, 1].
        observation_scaling="bounds",
    ),
    # Settings measured here for the Gymnasium benchmarks (benchmarks/gym_quality.py,
    # docs/results.md); ``preset="tuned"`` picks the one of the env.
    "tuned-lunarlander": dict(
        # NEAT's minimal start: a linear policy that grows hidden nodes by mutation. In
        # 3 minutes it beat the prescribed hidden layer on every seed measured.
        initial_topology="minimal",
        **_VALIDATION_PICK,
    ),
    "tuned-lunarlander-continuous": dict(
        # The minimal start again, and a small population: 90 s hold 30-47 generations of
        # 30 (fresh-seed means, seeds 0-1: 232.5 / 219.4 with 30 genomes, 203.8 / 224.4
        # with 60, 170.6 / 110.3 with 150; the prescribed layer at 150: 80.5 for seed 0).
        initial_topology="minimal",
        population_size=30,
        tournament_size=3,
        # Outputs clipped to the bounds, as the env itself does, instead of tanh-squashed:
        # seeds 0-4 in 90 s, mean 244.9 against 228.3 (seed 3: 276.1).
        action_squashing="clip",
        **_VALIDATION_PICK,
    ),
    "tuned-pendulum": dict(
        # Random starts make 3 episodes a noisy fitness (seed 0, 40 generations: fresh-seed
        # mean -274 with 3, -236 with 6); the prescribed layer of round(sqrt(3 * 1)) = 2
        # neurons swings up less well than 5 (seed 0, 420 s: -200.7 vs -189.0); the last
        # generation's best alone scored -280.0 in one 420 s run, the pick -200.7.
        episodes_per_genome=6,
        hidden_alpha=3.0,
        **_VALIDATION_PICK,
    ),
}

# The tuned navigation presets: the thesis's hyperparameters, on narrower moves
# (PRESET_ENV_KWARGS below), ending with the pick on held-out layouts: the 10 best of the
# top group of each of the last 5 generations, replayed once on every scenario of the
# env's "validation" suite (new layouts of the training designs; the unseen suites stay
# the test), the best mean f becomes the model's policy (mentor_trainer.validation). Over
# 5 seeds it lifted unseen-large success from 0.39 / 0.44 to 0.48 / 0.48 (UGV single /
# dual) and from 0.57 / 0.62 to 0.66 / 0.64 (Swarm-robot), for 2-4% more env steps.
# Actions clipped to the bounds instead of tanh-squashed (a saturated output is exactly
# a quarter turn, the direction a side sensor measured, or the shortest move): with the
# pick, 5 seeds, unseen-large 0.56 / 0.49 (UGV) and 0.72 / 0.66 (Swarm-robot).
# Sensor readings fed as proximities 2 exp(-d / (range/8)) - 1 instead of linearly
# scaled distances (mentor_trainer.spaces), so that the near field where collisions are
# decided spans the input range: 5 seeds, unseen / unseen-large success 0.80 / 0.74
# (UGV single, from 0.56 / 0.56) and 0.66 / 0.62 (dual, from 0.52 / 0.49).
_NAVIGATION_PICK: dict[str, Any] = dict(validation_champions=5, validation_per_generation=10,
                                        validation_scenarios="validation")
# The UGV's stage 2 selects parents by tournament (as the single stage does) instead of the
# thesis's rank-proportionate selection: with proximities, 5 seeds, dual-stage unseen /
# unseen-large success 0.76 / 0.74 against 0.66 / 0.62 (not measured on the Swarm-robot,
# whose dual stage reached 0.88 / 0.94 with the thesis's rule).
# The UGV's run ends with weight refinement (mentor_trainer.refinement): 50 generations,
# then CMA-ES for as many env steps as 25 more would have run, leaving the search's final
# mean. Over ten seeds on one machine, paired with the same runs unrefined: dual stage
# unseen / unseen-large 0.71 / 0.79 against 0.68 / 0.70 (higher on the 50 pairs on nine
# seeds of ten), single stage 0.74 / 0.75 against 0.72 / 0.74 (level). Not on the
# Swarm-robot, whose genetic search already fits its training suite (0.95-1.00): level.
# Those were single streams: over four / three refinement streams a seed the preset's
# refinement gives 0.70 / 0.75 (dual) and 0.71 / 0.77 (single). The refinement's candidates
# run on 80 scenarios drawn afresh every iteration from the 800 of "train-large" (the
# training suite and 144 more layouts of its designs) instead of the 80 training
# scenarios, which it had fitted ever better as its success on new layouts fell: ten
# seeds, two streams each, dual 0.75 / 0.78 (+0.05 / +0.03), single 0.79 / 0.79 (+0.08 /
# +0.02, against the three-stream means), for the same env steps (nineteenth session).
# Around these settings, 160 or 40 draws a candidate, 24 candidates an iteration or a
# first step of 0.2 were level or lower (dual stage, ten seeds, two streams each:
# twenty-third session), and so were refining on f without its time bonus and with a
# 0.05 m collision margin (twenty-fourth session; docs/results.md also locates the
# remaining failures: front-corner collisions in a zone no sensor covered). All of these
# were measured with the UGV's sensor pairs along their edges' normals; with the pairs
# fanned out (twenty-fifth session, mentor_envs/robots.py) the dual stage reached 0.85 /
# 0.86 over ten seeds, two streams each.
PRESETS["tuned-ugv"] = dict(PRESETS["thesis-ugv"], action_squashing="clip", sensor_encoding="proximity",
                            stage2_selection="tournament", validation_episodes=80, **_NAVIGATION_PICK,
                            refinement_fraction=1 / 3, refinement_result="mean",
                            refinement_scenarios="train-large", refinement_episodes=80)
# The Swarm-robot's preset keeps the thesis's stage 2 and no refinement. Over twenty seeds
# its dual stage is below its single stage (unseen / unseen-large 0.84 / 0.86 against
# 0.92 / 0.91, twenty-sixth session), as the thesis found ("single safer"); stage 2 by
# tournament (ten seeds) was level, and the UGV's refinement on draws from train-large
# (20 a candidate; seeds 10-19) lifted both schedules, the single stage more (dual 0.83 /
# 0.83 -> 0.86 / 0.87, single 0.90 / 0.90 -> 0.96 / 0.98; the single stage on seeds 0-9
# +-0.01 / +0.03): a lead for this preset, the dual stage not yet run on seeds 0-9.
PRESETS["tuned-swarm"] = dict(PRESETS["thesis-swarm"], action_squashing="clip", sensor_encoding="proximity",
                              validation_episodes=40, **_NAVIGATION_PICK)

#: Env keyword arguments a preset implies when the env is given by id (user
#: ``env_kwargs`` win). The navigation presets feed the thesis's network inputs (11 for
#: the UGV, 6 for the Swarm-robot): no pose. With the pose, 8 generations of dual-stage
#: evolution on the Swarm-robot reached a best f of 0.51, without it 0.84. The tuned ones
#: also narrow the moves to a quarter turn either way and half the thesis's longest
#: translation (UGV 2.0 -> 1.0 m, Swarm-robot 0.08 -> 0.04 m): a shorter move sweeps the
#: body through less space its sensors did not see, and turning round takes two moves.
#: Over 5 seeds (``benchmarks/generalization.py --preset tuned``) the UGV's unseen-large
#: success rose from 0.34 / 0.27 (single / dual) to 0.39 / 0.44 (docs/results.md).
PRESET_ENV_KWARGS: dict[str, dict[str, Any]] = {
    "thesis-ugv": {"include_pose": False},
    "thesis-swarm": {"include_pose": False},
    "tuned-ugv": {"include_pose": False, "rotate_range": [-math.pi / 2, math.pi / 2], "translate_range": [0.1, 1.0]},
    "tuned-swarm": {"include_pose": False, "rotate_range": [-math.pi / 2, math.pi / 2], "translate_range": [0.01, 0.04]},
}

PRESET_GENERATIONS: dict[str, int] = {
    "thesis-lunarlander": 100,
    "thesis-pendulum": 100,
    "thesis-ugv": 50,
    "thesis-swarm": 50,
    # 50 generations and the refinement's third (the preset's refinement_fraction).
    "tuned-ugv": 75,
    "tuned-swarm": 50,
}


#: What ``preset="thesis"`` means for each env of the thesis.
THESIS_PRESET_OF_ENV: dict[str, str] = {
    "LunarLander-v3": "thesis-lunarlander",
    "Pendulum-v1": "thesis-pendulum",
    "mentor/UGVNavigation-v0": "thesis-ugv",
    "mentor/SwarmNavigation-v0": "thesis-swarm",
}


#: What ``preset="tuned"`` means for each env with settings measured here.
TUNED_PRESET_OF_ENV: dict[str, str] = {
    "LunarLander-v3": "tuned-lunarlander",
    "LunarLanderContinuous-v3": "tuned-lunarlander-continuous",
    "Pendulum-v1": "tuned-pendulum",
    "mentor/UGVNavigation-v0": "tuned-ugv",
    "mentor/SwarmNavigation-v0": "tuned-swarm",
}

_PRESET_FAMILIES = {"thesis": THESIS_PRESET_OF_ENV, "tuned": TUNED_PRESET_OF_ENV}


def resolve_preset(preset: str | None, env_id: str | None) -> str | None:
    """``"thesis"`` / ``"tuned"`` become the thesis / tuned preset of ``env_id``; other
    names pass through."""
    if preset not in _PRESET_FAMILIES:
        return preset
    of_env = _PRESET_FAMILIES[preset]
    if env_id not in of_env:
        raise ValueError(
            f"preset {preset!r} is defined for {sorted(of_env)}, not for {env_id!r}; "
            f"name one of {sorted(PRESETS)}"
        )
    return of_env[env_id]


def make_config(preset: str | None = None, **overrides: Any) -> MENTORConfig:
    """The config of ``preset`` (a name of :data:`PRESETS`) with ``overrides`` applied."""
    name = preset or "default"
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {sorted(PRESETS)}, 'thesis' or 'tuned', got {preset!r}")
    return MENTORConfig.from_dict({**PRESETS[name], **overrides})
