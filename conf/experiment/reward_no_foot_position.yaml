# @package _global_
defaults:
  - override /reward: no_foot_position
name: reward_no_foot_position
# under a recipe: the term stays off
recipe:
  hold: [reward.terms.foot_position, reward.foot_position_sigma, reward.foot_position_stride_speed, reward.foot_position_stride]
