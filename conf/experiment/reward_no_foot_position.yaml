# @package _global_
defaults:
  - override /reward: no_foot_position
name: reward_no_foot_position
