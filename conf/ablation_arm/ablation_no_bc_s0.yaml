# @package _global_
# one job of the ablation sweep (results/ablation/): the arm's experiment and seed
defaults:
  - /experiment: ablation_no_bc
seed: 0
