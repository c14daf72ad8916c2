# MENTOR settings used by `baselines/compare.py` (keyword arguments of MENTOR; `preset`
# names a set of mentor_trainer/config.py). Same layout as the baselines' files.
# The budget comes from --budget-timesteps; these are per-generation settings.

# The thesis's table (population 100, elite 2%, p_weight 0.25, p_node 0.05, p_edge 0.03),
# cut to fit budgets of a few hundred thousand env steps (a thesis generation of 100
# genomes on many scenarios is a large share of such a budget alone): population 40, 5
# episodes per genome (+5 for the top 20%), the best of a few settings tried on the
# Swarm-robot (docs/results.md). Not tuned further.
mentor/UGVNavigation-v0:
  preset: thesis-ugv
  population_size: 40
  episodes_per_genome: 5
  top_extra_episodes: 5

# Thesis table: population 100, elite 2%, p_weight 0.25, p_node 0.08, p_edge 0.5; cut as above.
mentor/SwarmNavigation-v0:
  preset: thesis-swarm
  population_size: 40
  episodes_per_genome: 5
  top_extra_episodes: 5

# The thesis presets (population 400 / 500, 100 generations: millions of env steps), cut
# so that a budget of 1e5 steps gives about ten generations (a Pendulum episode is 200
# steps): population 40, 1 episode per genome (+2 for the top 20%). Not tuned.
Pendulum-v1:
  preset: thesis-pendulum
  population_size: 40
  episodes_per_genome: 1
  top_extra_episodes: 2
  n_workers: 1

LunarLander-v3:
  preset: thesis-lunarlander
  population_size: 40
  episodes_per_genome: 1
  top_extra_episodes: 2
  n_workers: 1

# The energy task's tuned preset (v1: selection on tasks under the battery constraint, map
# logged; population 100, 4 scenario-days per genome, 4 more for the best fifth, the pick on
# the validation suite), cut like the others to fit budgets of a few hundred thousand env
# steps: population 40, 2 scenario-days per genome (+2 for the top 20%); a genome's day is
# 720 env steps.
mentor/SolarExploration-v1:
  preset: tuned-solar
  population_size: 40
  episodes_per_genome: 2
  top_extra_episodes: 2

# v0, the same cut of its own preset.
mentor/SolarExploration-v0:
  preset: tuned-solar-v0
  population_size: 40
  episodes_per_genome: 2
  top_extra_episodes: 2
