# @package _global_
# SYNLOCO with a leg-odometry estimate of the trunk velocity in the actor's observation
# (synloco.modules.kinematics.leg_odometry: the stance feet's velocity from the noisy joint
# readings, gyro and contacts the actor already gets). Not the paper's observation (docs/paper_readings.md Sec. 4),
# but nothing a robot cannot measure, unlike synloco_linvel's simulator truth.
defaults:
  - override /planner: cloned
  - override /reward: synloco
name: synloco_legvel
policy:
  actor_privileged: [leg_velocity]
