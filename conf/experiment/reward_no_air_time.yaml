# @package _global_
defaults:
  - override /reward: no_air_time
name: reward_no_air_time
