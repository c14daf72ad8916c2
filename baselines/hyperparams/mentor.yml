# MENTOR settings used by `baselines/compare.py` (keyword arguments of MENTOR; `preset`
# names a set of mentor_trainer/config.py). Same layout as the baselines' files.
# The budget comes from --budget-timesteps; these are per-generation settings.

# Thesis table (SPEC 3): population 100, elite 2%, p_weight 0.25, p_node 0.05, p_edge 0.03.
# Evaluations are cut to fit small budgets: 2 episodes per genome (+4 for the top 20%).
mentor/UGVNavigation-v0:
  preset: thesis-ugv
  episodes_per_genome: 2
  top_extra_episodes: 4

# Thesis table: population 100, elite 2%, p_weight 0.25, p_node 0.08, p_edge 0.5.
mentor/SwarmNavigation-v0:
  preset: thesis-swarm
  episodes_per_genome: 2
  top_extra_episodes: 4

# Thesis presets, population cut to 100 so that small budgets give tens of generations.
Pendulum-v1:
  preset: thesis-pendulum
  population_size: 100
  episodes_per_genome: 2
  top_extra_episodes: 4
  n_workers: 1

LunarLander-v3:
  preset: thesis-lunarlander
  population_size: 100
  episodes_per_genome: 2
  top_extra_episodes: 4
  n_workers: 1
