checkpoint: outputs/ablation_no_cpg_s1/checkpoint_last.pt
out_dir: outputs/ablation_no_cpg_s1/eval_fast
protocols:
- fixed
- robustness
- joystick
num_robots: 8
repeats: 5
seed: 0
contact: fast
quick: false
durations:
  settle: 1.0
  ramp: 5.0
  hold: 1.0
  fixed: 10.0
  discard: 2.0
  robustness: 10.0
  joystick: 20.0
quick_durations:
  settle: 0.3
  ramp: 0.8
  hold: 0.2
  fixed: 1.2
  discard: 0.2
  robustness: 0.6
  joystick: 1.0
speeds:
- 0.25
- 0.5
- 0.75
- 1.0
gait_plot_speed: 0.5
task:
  termination: non_foot
  spawn_yaw_range: 0.0
  push_interval_s: 0.0
robustness:
  nominal:
    vx: 0.5
    model: {}
    task: {}
    duration_s: null
    num_robots: null
  payload_11kg:
    vx: 0.8
    model:
      payloads:
      - mass: 4.5
        pos:
        - 0.0
        - 0.0
        - -0.07
      - mass: 6.5
        pos:
        - 0.0
        - 0.0
        - 0.07
    task: {}
    duration_s: null
    num_robots: null
  slope_up_10deg:
    vx: 0.5
    model:
      ground: slope
      slope_deg: 10.0
    task: {}
    duration_s: null
    num_robots: null
  slope_down_10deg:
    vx: 0.5
    model:
      ground: slope
      slope_deg: -10.0
    task: {}
    duration_s: null
    num_robots: null
  soft_ground:
    vx: 0.5
    model:
      ground: soft
    task: {}
    duration_s: null
    num_robots: null
  pushes:
    vx: 0.5
    model: {}
    task:
      push_interval_s: 2.0
      push_max_vel: 1.0
    duration_s: null
    num_robots: null
  menagerie_contact:
    vx: 0.5
    model:
      contact: menagerie
    task: {}
    duration_s: null
    num_robots: null
  training_pushes:
    vx: 0.5
    model: {}
    task:
      push_interval_s: 15.0
      push_max_vel: 1.8
      push_jitter_s: 1.0
    duration_s: 20.0
    num_robots: 256
  training_pushes_phase_locked:
    vx: 0.5
    model: {}
    task:
      push_interval_s: 15.0
      push_max_vel: 1.8
      push_jitter_s: 0.0
    duration_s: 20.0
    num_robots: 256
scenarios: null
friction_sweep:
- 0.3
- 0.5
- 0.8
- 1.25
friction_vx: 0.5
joystick:
  vx_max: 1.0
  vx_period_s: 10.0
  vy_max: 0.5
  vy_period_s: 13.0
  wz_max: 1.0
  wz_period_s: 7.0
plots: false
torch_threads: 2
nthread: 2
