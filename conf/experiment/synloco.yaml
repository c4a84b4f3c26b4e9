# @package _global_
# SYNLOCO: cloned CPG planner + residual PPO, the paper's reward table.
defaults:
  - override /planner: cloned
  - override /reward: synloco
name: synloco
