# PPO hyperparameters, RL-Zoo layout (one entry per env id; see docs/baselines.md).
# Differences from the RL Zoo's files: policy_kwargs is a YAML mapping (not a Python
# string), and n_timesteps is only the default budget of `python -m baselines.ppo`
# (`compare` replaces it with --budget-timesteps).

# RL Zoo, tuned there (hyperparams/ppo.yml, "# Tuned"; its benchmark table: -172.2 +- 104.2
# after 1e5 steps).
Pendulum-v1:
  n_envs: 4
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 1024
  gae_lambda: 0.95
  gamma: 0.9
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 1e-3
  clip_range: 0.2
  use_sde: True
  sde_sample_freq: 4

# RL Zoo's LunarLander-v3 entry, not marked tuned there (its benchmark table: 242.1 +- 31.8
# after 1e6 steps on v2).
LunarLander-v3:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  n_steps: 1024
  batch_size: 64
  gae_lambda: 0.98
  gamma: 0.999
  n_epochs: 4
  ent_coef: 0.01

# RL Zoo's LunarLanderContinuous-v3 entry, not marked tuned there (its benchmark table:
# 270.9 +- 32.1 after 1e6 steps on v2).
LunarLanderContinuous-v3:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  n_steps: 1024
  batch_size: 64
  gae_lambda: 0.98
  gamma: 0.999
  n_epochs: 4
  ent_coef: 0.01

# Navigation: no RL Zoo entry. Set here, NOT tuned: SB3's PPO defaults (64-64 tanh
# MLP, lr 3e-4, clip 0.2) with shorter rollouts (4 envs x 256 steps) so that small
# budgets still give several updates; gamma 0.99 (UGV episodes last tens of moves).
mentor/UGVNavigation-v0:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_steps: 256
  batch_size: 64
  gae_lambda: 0.95
  gamma: 0.99
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4

# Same as the UGV (set here, not tuned); Swarm-robot episodes are longer (up to hundreds of moves).
mentor/SwarmNavigation-v0:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_steps: 256
  batch_size: 64
  gae_lambda: 0.95
  gamma: 0.99
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4

# The energy task (v1; v0 below has the same settings): no RL Zoo entry. Set here, NOT
# tuned: SB3's PPO defaults (64-64 tanh MLP, lr 3e-4, clip 0.2) with 8 envs x 256 steps
# a rollout (a day is 720 decisions, so a rollout spans a third of one per env); gamma
# 0.995 (a horizon of ~200 decisions, about 7 hours: the battery's consequences come
# hours after the choice); a small entropy bonus keeps the panel command from
# collapsing early.
mentor/SolarExploration-v1:
  n_envs: 8
  n_timesteps: !!float 5e5
  policy: 'MlpPolicy'
  n_steps: 256
  batch_size: 128
  gae_lambda: 0.95
  gamma: 0.995
  n_epochs: 10
  ent_coef: 0.001
  learning_rate: !!float 3e-4

# v0: the same settings.
mentor/SolarExploration-v0:
  n_envs: 8
  n_timesteps: !!float 5e5
  policy: 'MlpPolicy'
  n_steps: 256
  batch_size: 128
  gae_lambda: 0.95
  gamma: 0.995
  n_epochs: 10
  ent_coef: 0.001
  learning_rate: !!float 3e-4
