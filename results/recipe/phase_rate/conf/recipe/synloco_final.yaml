# @package _global_
# recipe=synloco's last phase from the first iteration: every phase's settings at once, for runs that
# start (init_from=) from a policy the recipe trained to its end
recipe:
  name: synloco_final
  phases:
  - name: final
    at_iteration: 1
    set:
      env.task.vx_range:
      - 0.0
      - 1.0
      env.task.vy_range:
      - -0.5
      - 0.5
      curriculum.enabled: false
      algo.noise_std_max: 0.3
      reward.foot_position_sigma: 0.002
      reward.foot_position_stride_speed: 0.93
      reward.foot_position_stride: twist
      planner.stance_width: 0.2535
      reward.terms.foot_position: 0.6
      reward.terms.swing_contact: -1.0
      env.task.push_interval_s: 5.0
      algo.lr_min: 0.0003
      reward.terms.tracking_ang_vel: 1.0
      reward.terms.feet_clearance: -1.0
      algo.symmetry_coef: 1.0
      reward.tracking_sigma: 0.1
      env.task.slope_prob: 0.5
      env.task.slope_deg_range:
      - 0.0
      - 12.0
env:
  model:
    ground: tilted
reward:
  foot_position_floor: -0.247
planner:
  symmetric: true
