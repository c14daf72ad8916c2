# MENTOR at the thesis's scale for comparisons at equal wall time
# (`--budget-seconds`, of the order of a full navigation run's few minutes), with
# what the tuned navigation presets add to the thesis's hyperparameters except the env
# kwargs, which the comparison passes to every algorithm alike (--env-kwargs): actions
# clipped to the bounds, the sensor readings as proximities and the pick on held-out
# layouts (mentor_trainer/config.py, docs/results.md). Use with
#   python -m baselines.compare ... --hyperparams baselines/hyperparams/full-scale
# (ppo.yml and sac.yml then come from baselines/hyperparams).
mentor/UGVNavigation-v0:
  preset: thesis-ugv
  action_squashing: clip
  sensor_encoding: proximity
  # As tuned-ugv. The equal-wall-time tables in docs/results.md that predate it ran with
  # the thesis's rank-proportionate stage 2 (their folders hold the file they used).
  stage2_selection: tournament
  validation_champions: 5
  validation_per_generation: 10
  validation_scenarios: validation
  validation_episodes: 80
  # As tuned-ugv: the last third of the budget refines the picked genome's weights by
  # CMA-ES and the search's final mean is the policy.
  refinement_fraction: 0.3333333333333333
  refinement_result: mean
  # As tuned-ugv: its candidates run on 80 scenarios drawn afresh every iteration from
  # the 800 of the train-large suite.
  refinement_scenarios: train-large
  refinement_episodes: 80

mentor/SwarmNavigation-v0:
  preset: thesis-swarm
  action_squashing: clip
  sensor_encoding: proximity
  validation_champions: 5
  validation_per_generation: 10
  validation_scenarios: validation
  validation_episodes: 40

# The tuned preset (6 episodes a genome, the wider hidden layer, the validation pick) in
# both worker processes, as benchmarks/gym_quality.py runs it. Tried at 150 s and not
# kept: weight refinement in the last 40 % of the time, population 50, hidden_alpha 6
# (docs/results.md, Pendulum at 150 s).
Pendulum-v1:
  preset: tuned-pendulum
  n_workers: 2
