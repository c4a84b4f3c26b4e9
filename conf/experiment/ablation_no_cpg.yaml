# @package _global_
# RL from scratch: no planner; the residual acts on the default pose.
# The foot-end-position term has no planner target, so it is off.
defaults:
  - override /planner: none
  - override /reward: no_foot_position
name: ablation_no_cpg
# under a recipe: everything but what this arm removes (the planner's stance, the terms that read it)
recipe:
  hold: [planner.stance_width, reward.terms.foot_position, reward.terms.swing_contact,
         reward.foot_position_sigma, reward.foot_position_stride_speed,
         reward.foot_position_stride]
