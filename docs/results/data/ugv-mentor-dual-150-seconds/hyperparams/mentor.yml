mentor/UGVNavigation-v0:
  preset: thesis-ugv
  n_workers: 1
  action_squashing: clip
  sensor_encoding: proximity
  stage2_selection: tournament
  validation_champions: 5
  validation_per_generation: 10
  validation_scenarios: validation
  validation_episodes: 80
  refinement_fraction: 0.33333
  refinement_result: mean
  refinement_scenarios: train-large
  refinement_episodes: 80

mentor/SwarmNavigation-v0:
  preset: thesis-swarm
  n_workers: 1
  action_squashing: clip
  sensor_encoding: proximity
  validation_champions: 5
  validation_per_generation: 10
  validation_scenarios: validation
  validation_episodes: 40
