# @package _global_
# The learning loop's sanity anchor: legged_gym's flat-ground velocity tracker. No planner, the actor
# observes the true trunk velocity (as legged_gym's actor does), the paper's uniform commands and
# reward terms without the planner's foot target. NOT the paper's policy (its actor lacks the velocity).
# legged_gym and Isaac Lab train this to track within about 30 M env steps.
defaults:
  - override /planner: none
  - override /reward: no_foot_position
  - override /recipe: none  # legged_gym's fixed setting throughout
name: anchor_legged_gym
policy:
  actor_privileged: [base_lin_vel]
# under a recipe (recipe=synloco on the command line): none of the planner's keys (no planner here)
recipe:
  hold: [planner.stance_width, reward.terms.foot_position, reward.terms.swing_contact,
         reward.foot_position_sigma, reward.foot_position_stride_speed,
         reward.foot_position_stride]
