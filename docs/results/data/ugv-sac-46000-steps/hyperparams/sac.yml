Pendulum-v1:
  n_timesteps: 20000
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3

mentor/UGVNavigation-v0:
  sensor_encoding: proximity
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
  sensor_encoding: proximity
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
