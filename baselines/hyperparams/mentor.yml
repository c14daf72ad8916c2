# MENTOR settings used by `baselines/compare.py` (keyword arguments of MENTOR; `preset`
# names a set of mentor_trainer/config.py). Same layout as the baselines' files.
# The budget comes from --budget-timesteps; these are per-generation settings.

# Thesis table (SPEC 3): population 100, elite 2%, p_weight 0.25, p_node 0.05, p_edge 0.03.
# Cut here to fit budgets of a few hundred thousand env steps (a thesis generation of 100
# genomes on many scenarios costs about 100k-200k steps alone): population 40, 5 episodes
# per genome (+5 for the top 20%). Chosen by one 300k-step Swarm-robot run per setting
# (seed 0, success on unseen-large): 2 episodes (+4) 0.38, 5 (+5) 0.52, population 20
# with 10 (+10) 0.28. Not tuned further.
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

# Thesis presets (population 400 / 500, 100 generations: millions of env steps). Cut
# here so that a budget of 1e5 steps gives about ten generations (a Pendulum episode is
# 200 steps): population 40, 1 episode per genome (+2 for the top 20%). Not tuned.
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
