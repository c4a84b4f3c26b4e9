# @package _global_
# SYNLOCO with the trunk's linear velocity in the actor's observation: NOT the paper's
# policy (docs/paper_readings.md Sec. 4 withholds it on purpose; the paper blames its high-speed tracking
# error on that). Simulation only: on a robot it needs a velocity estimator, and
# synloco.export refuses it. A diagnostic of how much the missing velocity slows learning.
defaults:
  - override /planner: cloned
  - override /reward: synloco
name: synloco_linvel
policy:
  actor_privileged: [base_lin_vel]
