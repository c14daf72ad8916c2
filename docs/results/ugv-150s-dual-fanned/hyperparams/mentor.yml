# docs/results/ugv-150s-dual-refined/hyperparams/mentor.yml with the refinement's candidates on
# 80 scenarios drawn afresh every iteration from train-large, as tuned-ugv since the
# nineteenth session.
# docs/results/ugv-150s-dual/hyperparams/mentor.yml with the weight refinement of the
# tuned-ugv preset (seventeenth session): the last third of the budget on CMA-ES, its final mean kept.
# baselines/hyperparams/full-scale/mentor.yml with n_workers: 1, so that two runs side
# by side use one core each (the PPO and SAC rows' condition).
# MENTOR at the thesis's scale for comparisons at equal wall time
# (`--budget-seconds`, e.g. 150 s: a full navigation run takes 2-4 minutes here), with
# what the tuned navigation presets add to the thesis's hyperparameters except the env
# kwargs, which the comparison passes to every algorithm alike (--env-kwargs): actions
# clipped to the bounds, the sensor readings as proximities and the pick on held-out
# layouts (mentor_trainer/config.py, docs/results.md). Use with
#   python -m baselines.compare ... --hyperparams baselines/hyperparams/full-scale
# (ppo.yml and sac.yml then come from baselines/hyperparams).
mentor/UGVNavigation-v0:
  preset: thesis-ugv
  n_workers: 1
  action_squashing: clip
  sensor_encoding: proximity
  # As tuned-ugv since the eleventh session; the 150 s tables in docs/results.md ran
  # with the thesis's rank-proportionate stage 2 (their folders hold the file they used).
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
