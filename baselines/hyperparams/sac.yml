# SAC hyperparameters, RL-Zoo layout (one entry per env id; see docs/baselines.md).
# SAC needs a continuous action space: Pendulum and the navigation tasks (Box(2)).
# policy_kwargs is a YAML mapping (the RL Zoo writes a Python string).

# RL Zoo's entry (hyperparams/sac.yml; not marked "# Tuned" there, the setting behind
# its benchmark table's -157.0 +- 88.7 after 20k steps): lr 1e-3, SB3 defaults otherwise
# (256-256 ReLU MLP, batch 256, one gradient step per env step).
Pendulum-v1:
  n_timesteps: 20000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3

# RL Zoo's entry (hyperparams/sac.yml, LunarLanderContinuous-v3; its benchmark table has
# 260.4 +- 65.5 after 5e5 steps on v2). lin_7.3e-4: 7.3e-4 decayed linearly to 0.
LunarLanderContinuous-v3:
  n_timesteps: !!float 5e5
  policy: 'MlpPolicy'
  batch_size: 256
  learning_rate: lin_7.3e-4
  buffer_size: 1000000
  ent_coef: 'auto'
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 1
  learning_starts: 10000
  policy_kwargs:
    net_arch: [400, 300]

# Navigation: no RL Zoo entry. Set here, NOT tuned. lr 1e-3 as Pendulum; a 64-64 MLP
# (the RL Zoo's choice for its small robot tasks, FetchReach and donkey) and one
# gradient step per 4 env steps (2 every 8): SB3's default ratio of 1 makes SAC many
# times slower in wall time than PPO for the same env steps (docs/results.md has both).
mentor/UGVNavigation-v0:
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  train_freq: 8
  gradient_steps: 2
  policy_kwargs:
    net_arch: [64, 64]

mentor/SwarmNavigation-v0:
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  train_freq: 8
  gradient_steps: 2
  policy_kwargs:
    net_arch: [64, 64]

# The energy task (v1; v0 below has the same settings): no RL Zoo entry. Set here, NOT
# tuned: as the navigation entries (64-64 MLP, lr 1e-3, 2 gradient steps per 8 env
# steps), with gamma 0.995 for the long day (see ppo.yml) and a start of 2000 random
# steps, about three days of decisions, before learning.
mentor/SolarExploration-v1:
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  gamma: 0.995
  tau: 0.01
  train_freq: 8
  gradient_steps: 2
  policy_kwargs:
    net_arch: [64, 64]

# v0: the same settings.
mentor/SolarExploration-v0:
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  gamma: 0.995
  tau: 0.01
  train_freq: 8
  gradient_steps: 2
  policy_kwargs:
    net_arch: [64, 64]
