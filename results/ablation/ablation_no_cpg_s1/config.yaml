name: ablation_no_cpg
seed: 1
resume: null
init_from: null
run_dir: outputs/ablation_no_cpg_s1
checkpoint_every: 20
torch_threads: 2
env:
  nthread: 2
  action_clip: 10.0
  model:
    contact: fast
    impratio: null
    noslip_iterations: 0
    ground: tilted
    slope_deg: 10.0
    soft_solref:
    - 0.05
    - 0.6
    soft_solimp:
    - 0.5
    - 0.9
    - 0.03
    foot_friction: 0.8
    added_trunk_mass: 0.0
    payloads: []
    kp: 75.0
    kd: 1.5
    timestep: 0.005
    mjcf_path: null
  task:
    n_substeps: 4
    episode_length_s: 20.0
    action_scale: 0.25
    filter_alpha: 0.7
    vx_range:
    - -1.0
    - 1.0
    vy_range:
    - -1.0
    - 1.0
    wz_range:
    - -1.0
    - 1.0
    command_resample_s: 10.0
    heading_prob: 0.0
    heading_gain: 0.5
    spawn_height: 0.35
    spawn_joint_noise: 0.05
    spawn_yaw_range: 3.141592653589793
    termination: trunk
    randomize: true
    trunk_mass_range:
    - -1.0
    - 1.0
    friction_range:
    - 0.5
    - 1.25
    push_interval_s: 15.0
    push_max_vel: 1.8
    push_jitter_s: 1.0
    slope_prob: 0.0
    slope_deg_range:
    - 0.0
    - 10.0
    mix_contact: menagerie
    mix_contact_prob: 0.0
    noise: true
    noise_ang_vel: 0.05
    noise_gravity: 0.05
    noise_joint_pos: 0.01
    noise_joint_vel: 0.075
    scale_lin_cmd: 2.0
    scale_ang: 0.25
    scale_joint_vel: 0.05
    max_abs_qvel: 1000.0
cpg:
  alpha: 1.01
  frequency_hz: 1.5
  phi: null
  update_rate_hz: 50.0
  calibrate: true
  num_rbf: 20
  rbf_sigma: 0.1
  num_joints: 12
planner:
  enabled: false
  weights: null
  init: cloned
  hip_mean: null
  stance_width: null
  symmetric: true
  phase_rate: 0.0
policy:
  actor_hidden:
  - 512
  - 256
  - 128
  critic_hidden:
  - 512
  - 256
  - 128
  activation: elu
  init_noise_std: 1.0
  planner_signal:
  - oscillator
  - q_cpg
  critic_privileged:
  - base_lin_vel
  actor_privileged: []
  obs_history: 0
reward:
  _target_: synloco.rewards.make_reward_transform
  _convert_: all
  dt: 0.02
  terms:
    tracking_lin_vel: 1.0
    tracking_ang_vel: 0.5
    lin_vel_z: -2.0
    ang_vel_xy: -0.05
    orientation: -5.0
    base_height: -1.0
    joint_acc: -1.0e-07
    action_rate: -0.005
    self_collision: -0.001
    feet_air_time: 1.5
    foot_position: 0.0
  only_positive: false
  tracking_sigma: 0.25
  tracking_ang_sigma: null
  base_height_target: 0.27
  base_height_sigma: 0.00081
  air_time_target: 0.5
  air_time_min_command: 0.1
  foot_position_sigma: 0.02
  foot_position_stride_speed: null
  foot_position_stride: forward
  foot_position_stride_feedback: 0.0
  foot_position_width: null
  foot_position_floor: -0.247
  foot_position_lateral_scale: 1.0
  push_grace_s: 0.0
  swing_z: null
  clearance_height: 0.08
algo:
  num_envs: 4096
  steps_per_env: 24
  num_minibatches: 4
  epochs: 5
  iterations: 300
  lr: 0.001
  adaptive_lr: true
  desired_kl: 0.01
  lr_min: 1.0e-05
  lr_max: 0.01
  gamma: 0.99
  lmbda: 0.95
  entropy_coef: 0.01
  clip_epsilon: 0.2
  value_coef: 1.0
  max_grad_norm: 1.0
  noise_std_max: null
  advantage_norm: batch
  value_clip: 0.2
  grad_clip: separate
  minibatch_order: fixed
  precision: float32
  symmetry_coef: 0.0
  augment_symmetry: false
curriculum:
  enabled: true
  start_interval_s: 15.0
  start_max_vel: 1.8
  threshold: 0.7
  interval_factor: 0.9
  vel_step: 0.1
  min_interval_s: 5.0
  max_vel: 3.0
recipe:
  name: synloco
  phases:
  - name: commands
    at_iteration: 1
    when: null
    set:
      env.task.vx_range:
      - 0.0
      - 1.0
      env.task.vy_range:
      - -0.5
      - 0.5
      curriculum.enabled: false
  - name: noise_half
    at_iteration: null
    when:
      metric: train/vx_command_slope
      above: 0.55
      below: null
      for_iterations: 10
    set:
      algo.noise_std_max: 0.5
  - name: noise_low
    at_iteration: null
    when:
      metric: train/vx_command_slope
      above: 0.7
      below: null
      for_iterations: 10
    set:
      algo.noise_std_max: 0.3
  - name: gait
    at_iteration: null
    when:
      metric: train/vx_command_slope
      above: 0.65
      below: null
      for_iterations: 10
    set:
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
  - name: sharp_tracking
    at_iteration: null
    when:
      metric: train/vx_command_slope
      above: 0.65
      below: null
      for_iterations: 20
    set:
      reward.tracking_sigma: 0.1
  - name: slopes
    at_iteration: null
    when:
      metric: train/vx_command_slope
      above: 0.65
      below: null
      for_iterations: 10
    set:
      env.task.slope_prob: 0.5
      env.task.slope_deg_range:
      - 0.0
      - 12.0
  hold:
  - planner.stance_width
  - reward.terms.foot_position
  - reward.terms.swing_contact
  - reward.foot_position_sigma
  - reward.foot_position_stride_speed
  - reward.foot_position_stride
logger:
  mode: offline
  project: synloco
  entity: null
  log_every: 1
  progress: true
