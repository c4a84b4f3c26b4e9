# @package _global_
# one job of the ablation sweep (results/ablation/): the arm's experiment and seed
defaults:
  - /experiment: reward_no_air_time
seed: 0
