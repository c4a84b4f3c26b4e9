# @package _global_
# RL from scratch: no planner; the residual acts on the default pose.
# The foot-end-position term has no planner target, so it is off.
defaults:
  - override /planner: none
  - override /reward: no_foot_position
name: ablation_no_cpg
