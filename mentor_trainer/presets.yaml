# MENTOR's named presets: the only place their values are written down.
#
# Every preset is one record, read by mentor_trainer.presets.load_presets:
#   description      why the preset is as it is (required)
#   env              the env id the preset was made for (optional)
#   family           "thesis" or "tuned": what preset="thesis" / preset="tuned" means for
#                    that env (optional; needs env)
#   hyperparameters  fields of mentor_trainer.config.MENTORConfig; the rest keep its
#                    defaults (required, may be empty)
#   env_kwargs       keyword arguments for gymnasium.make of the env id; the user's
#                    env_kwargs win (optional)
#   generations      the preset's generation budget for learn(n_generations=...), which
#                    is a budget, not a hyperparameter (optional)
#   quick_generations a shorter budget `mentor train` runs unless --full (optional)
#   objectives       what MENTOR(objectives=None) optimises with this preset (optional)
#   constraints      the final-info constraint keys it trains under (optional)
#   schedule         "single", "dual" or "multi": MENTOR(schedule=None) (optional)
# Floats are written with a decimal point and all digits of the float they stand for,
# so that loading gives exactly that float (1/3 is 0.3333333333333333).

default:
  description: >-
    MENTORConfig's defaults: less crossover and fewer, larger weight changes than NEAT's
    usual settings, chosen on short LunarLander sweeps.
  hyperparameters: {}

thesis-lunarlander:
  description: >-
    The thesis's parameter table for LunarLander; the weight mutation power and the
    tournament size, which the table leaves open, are set here (0.3 and 3).
  env: LunarLander-v3
  family: thesis
  generations: 100
  hyperparameters:
    population_size: 500
    elite_fraction: 0.05
    crossover_prob: 0.85
    weight_mutation_prob: 0.085
    add_node_prob: 0.05
    add_edge_prob: 0.01
    weight_mutation_power: 0.3
    tournament_size: 3

thesis-pendulum:
  description: >-
    The thesis's parameter table for Pendulum; the weight mutation power and the
    tournament size, which the table leaves open, are set here (0.3 and 3).
  env: Pendulum-v1
  family: thesis
  generations: 100
  hyperparameters:
    population_size: 400
    elite_fraction: 0.05
    crossover_prob: 0.85
    weight_mutation_prob: 0.085
    add_node_prob: 0.05
    add_edge_prob: 0.01
    weight_mutation_power: 0.3
    tournament_size: 3

thesis-ugv:
  description: >-
    The thesis's parameter table for the UGV, fed the thesis's network inputs (no pose),
    all mapped to [-1, 1] so that one small weight mutation power suits every input; every
    genome runs a quarter of the training scenarios and the best fifth all of them.
  env: mentor/UGVNavigation-v0
  family: thesis
  generations: 50
  env_kwargs:
    include_pose: false
  hyperparameters:
    population_size: 100
    elite_fraction: 0.02
    crossover_prob: 0.85
    weight_mutation_prob: 0.25
    add_node_prob: 0.05
    add_edge_prob: 0.03
    weight_mutation_power: 0.1
    episodes_per_genome: 20
    top_fraction: 0.2
    top_extra_episodes: 60
    tournament_size: 3
    observation_scaling: bounds

thesis-swarm:
  description: >-
    The thesis's parameter table for the Swarm-robot, fed the thesis's network inputs (no
    pose), all mapped to [-1, 1] so that one small weight mutation power suits every input;
    every genome runs half the training scenarios and the best fifth all of them.
  env: mentor/SwarmNavigation-v0
  family: thesis
  generations: 50
  env_kwargs:
    include_pose: false
  hyperparameters:
    population_size: 100
    elite_fraction: 0.02
    crossover_prob: 0.85
    weight_mutation_prob: 0.25
    add_node_prob: 0.08
    add_edge_prob: 0.5
    weight_mutation_power: 0.1
    episodes_per_genome: 10
    top_fraction: 0.2
    top_extra_episodes: 10
    tournament_size: 3
    observation_scaling: bounds

tuned-lunarlander:
  description: >-
    NEAT's minimal start, a linear policy that grows hidden nodes by mutation; the run
    ends with the validation pick among the last generations' bests. The command line
    runs 25 generations unless --full.
  env: LunarLander-v3
  family: tuned
  generations: 60
  quick_generations: 25
  hyperparameters:
    initial_topology: minimal
    validation_champions: 12
    validation_episodes: 30

tuned-lunarlander-continuous:
  description: >-
    The minimal start with a small population, so that a short budget holds many
    generations, and outputs clipped to the bounds as the env itself does; the run ends
    with the validation pick.
  env: LunarLanderContinuous-v3
  family: tuned
  hyperparameters:
    initial_topology: minimal
    population_size: 30
    tournament_size: 3
    action_squashing: clip
    validation_champions: 12
    validation_episodes: 30

tuned-pendulum:
  description: >-
    More episodes per genome, since random starts make a few a noisy fitness, and a wider
    hidden layer than the prescribed two neurons, which swings up better; the run ends with
    the validation pick.
  env: Pendulum-v1
  family: tuned
  hyperparameters:
    episodes_per_genome: 6
    hidden_alpha: 3.0
    validation_champions: 12
    validation_episodes: 30

tuned-ugv:
  description: >-
    The thesis's UGV hyperparameters on moves narrowed to a quarter turn and half the
    longest translation, with sensor proximities, clipped actions, stage 2 by tournament and
    the pick on held-out layouts; a third of the budget refines the weights on fresh draws
    from train-large and leaves the search's final mean.
  env: mentor/UGVNavigation-v0
  family: tuned
  generations: 75
  env_kwargs:
    include_pose: false
    rotate_range: [-1.5707963267948966, 1.5707963267948966]
    translate_range: [0.1, 1.0]
  hyperparameters:
    population_size: 100
    elite_fraction: 0.02
    crossover_prob: 0.85
    weight_mutation_prob: 0.25
    add_node_prob: 0.05
    add_edge_prob: 0.03
    weight_mutation_power: 0.1
    episodes_per_genome: 20
    top_fraction: 0.2
    top_extra_episodes: 60
    tournament_size: 3
    observation_scaling: bounds
    action_squashing: clip
    sensor_encoding: proximity
    stage2_selection: tournament
    validation_episodes: 80
    validation_champions: 5
    validation_per_generation: 10
    validation_scenarios: validation
    refinement_fraction: 0.3333333333333333
    refinement_result: mean
    refinement_scenarios: train-large
    refinement_episodes: 80

tuned-swarm:
  description: >-
    The thesis's Swarm-robot hyperparameters on moves narrowed to a quarter turn and half
    the longest translation, with sensor proximities, clipped actions and the pick on
    held-out layouts; stage 2 stays the thesis's and there is no weight refinement.
  env: mentor/SwarmNavigation-v0
  family: tuned
  generations: 50
  env_kwargs:
    include_pose: false
    rotate_range: [-1.5707963267948966, 1.5707963267948966]
    translate_range: [0.01, 0.04]
  hyperparameters:
    population_size: 100
    elite_fraction: 0.02
    crossover_prob: 0.85
    weight_mutation_prob: 0.25
    add_node_prob: 0.08
    add_edge_prob: 0.5
    weight_mutation_power: 0.1
    episodes_per_genome: 10
    top_fraction: 0.2
    top_extra_episodes: 10
    tournament_size: 3
    observation_scaling: bounds
    action_squashing: clip
    sensor_encoding: proximity
    validation_episodes: 40
    validation_champions: 5
    validation_per_generation: 10
    validation_scenarios: validation

tuned-solar:
  description: >-
    The energy-autonomy task (v1): selection on task completion under the battery
    constraint (Deb's constrained domination: feasible genomes first), with the solar
    map's uncertainty reduction as a second objective that is computed, logged and drawn
    on the front; inputs scaled to their bounds and actions clipped, so that a zero
    output steers on the coverage target; a start that moves (small initial weights: the
    first networks follow the target, none stands still by construction) and small
    weight steps; each genome on four scenario-days of the wide train suite and the best
    fifth on four more; the final pick among the last generations' champions on the
    validation suite.
  env: mentor/SolarExploration-v1
  family: tuned
  generations: 30
  quick_generations: 10
  objectives: [tasks, map]
  constraints: [constraint_violation]
  schedule: single
  hyperparameters:
    population_size: 100
    episodes_per_genome: 4
    top_extra_episodes: 4
    top_fraction: 0.2
    weight_init_std: 0.1
    weight_mutation_power: 0.1
    observation_scaling: bounds
    action_squashing: clip
    validation_scenarios: validation
    validation_champions: 5
    validation_per_generation: 4
    validation_episodes: 6

tuned-solar-v0:
  description: >-
    The energy-autonomy task's first version (v0): selection on task completion under the
    battery constraint (Deb's constrained domination: feasible genomes first), with the
    solar map's uncertainty reduction as a second objective that is computed, logged and
    drawn on the front; each genome on three scenario-days and the best fifth on three more.
  env: mentor/SolarExploration-v0
  family: tuned
  generations: 50
  quick_generations: 15
  objectives: [tasks, map]
  constraints: [constraint_violation]
  schedule: single
  hyperparameters:
    population_size: 100
    episodes_per_genome: 3
    top_extra_episodes: 3
    top_fraction: 0.2
