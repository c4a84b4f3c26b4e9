name: synloco
seed: 0
resume: runs/clear_s0/checkpoint_007400.pt
run_dir: runs/push_s0
checkpoint_every: 100
torch_threads: 2
env:
  nthread: 2
  action_clip: 10.0
  model:
    contact: fast
    ground: flat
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
    - 0.0
    - 1.0
    vy_range:
    - 0.0
    - 0.0
    wz_range:
    - -1.0
    - 1.0
    command_resample_s: 10.0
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
    push_interval_s: 5.0
    push_max_vel: 1.8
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
  enabled: true
  weights: null
  init: cloned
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
    foot_position: 0.3
  tracking_sigma: 0.05
  base_height_target: 0.27
  base_height_sigma: 0.00081
  air_time_target: 0.5
  air_time_min_command: 0.1
  foot_position_sigma: 0.002
  foot_position_stride_speed: 0.93
algo:
  num_envs: 256
  steps_per_env: 24
  num_minibatches: 4
  epochs: 5
  iterations: 9500
  lr: 0.001
  adaptive_lr: true
  desired_kl: 0.01
  lr_min: 1.0e-05
  lr_max: 0.01
  gamma: 0.99
  lmbda: 0.95
  entropy_coef: 0.001
  clip_epsilon: 0.2
  value_coef: 1.0
  max_grad_norm: 1.0
  noise_std_max: 0.3
curriculum:
  enabled: false
  start_interval_s: 15.0
  start_max_vel: 1.8
  threshold: 0.7
  interval_factor: 0.9
  vel_step: 0.1
  min_interval_s: 5.0
  max_vel: 3.0
logger:
  mode: offline
  project: synloco
  entity: null
  log_every: 1
  progress: true
