# PPO-Lagrangian hyperparameters (baselines/ppo_lag.py), RL-Zoo layout as ppo.yml: one
# entry per env id that reports a per-step cost in info["cost"] (see docs/baselines.md).
# An entry holds PPO's keys, as in ppo.yml, and the Lagrangian ones:
#   cost_limit                  the largest allowed mean episode cost (sum of info["cost"])
#   lagrangian_multiplier_init  lambda at the start
#   lambda_lr                   learning rate of lambda's optimizer
#   lambda_optimizer            a torch.optim class name
#   lagrangian_upper_bound      lambda's largest value (null: unbounded)
# A Lagrangian key an entry leaves out takes OmniSafe's PPOLag default (cost_limit 25.0,
# lagrangian_multiplier_init 0.001, lambda_lr 0.035, lambda_optimizer Adam, no upper bound).

# The energy task with its battery constraint as a cost: info["cost"] is 1 per decision
# step that ends under the battery threshold, the steps lost to an empty battery added at
# the terminal step, so an episode cost of 0 means the constraint held. PPO's settings are
# ppo.yml's mentor/SolarExploration-v1 entry (set there, not tuned). cost_limit is 0.0, not
# OmniSafe's 25: the task's constraint is never to go under the threshold, so any cost is a
# violation. The other Lagrangian settings are OmniSafe's PPOLag defaults.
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
  cost_limit: 0.0
  lagrangian_multiplier_init: 0.001
  lambda_lr: 0.035
  lambda_optimizer: 'Adam'
  lagrangian_upper_bound: null
