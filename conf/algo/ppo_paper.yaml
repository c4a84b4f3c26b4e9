# SYNLOCO Table II: 4096 envs x 24 steps, 4 mini-batches (4096 x 6), 5 epochs, desired KL 0.01.
defaults:
  - ppo_cpu
  - _self_
num_envs: 4096
