# The paper's experiments in simulation (SYNLOCO Sec. V, docs/paper_readings.md Sec. 7):
#   python -m synloco.evaluate checkpoint=runs/<run>/checkpoint_last.pt [key=value ...]
# Schema: synloco.evaluate.EvalConfig. Smoke run: quick=true num_robots=2.
defaults:
  - evaluate_schema
  - override hydra/job_logging: stdout
  - _self_

checkpoint: null        # null: the shipped policy synloco/assets/policy_synloco.pt
out_dir: null           # null: outputs/eval/<checkpoint name> (ignored by git); a study: results/<study>/
protocols: [ramp, fixed, robustness, joystick]
num_robots: 8           # per fixed command, per robustness scenario, joystick
repeats: 5              # ramp repeats, one robot each (the paper: five)
seed: 0
contact: null           # fast | menagerie for every run, that preset's own physics; null: as trained (with env.model.impratio)
quick: false            # true: quick_durations (tests, smoke runs)
durations:              # [s]
  settle: 1.0           # zero command after the spawn, not recorded
  ramp: 5.0             # 0 -> 1 m/s (the paper gives no duration)
  hold: 1.0             # then 1 m/s (paper)
  fixed: 10.0           # per fixed command
  discard: 2.0          # dropped from the start of fixed and robustness runs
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
speeds: [0.25, 0.5, 0.75, 1.0]  # fixed forward commands [m/s] (the paper's table)
gait_plot_speed: 0.5    # contact diagram and RL 3D foot path [m/s]

# TaskConfig overrides for every run (the protocol itself turns command resampling
# and the time limit off): spawn facing +x, no pushes (a scenario adds them); a fall
# is the trunk, a hip or a thigh touching the ground (training ends on the trunk only).
task:
  termination: non_foot
  spawn_yaw_range: 0.0
  push_interval_s: 0.0

robustness:             # name: {vx [m/s], model: ModelConfig overrides, task: TaskConfig overrides}
  nominal: {vx: 0.5}
  payload_11kg:         # Sec. V-B: 4.5 kg under, 6.5 kg on top of the trunk, at 0.8 m/s
    vx: 0.8
    model:
      payloads: [{mass: 4.5, pos: [0.0, 0.0, -0.07]}, {mass: 6.5, pos: [0.0, 0.0, 0.07]}]
  slope_up_10deg: {vx: 0.5, model: {ground: slope, slope_deg: 10.0}}     # walking +x: uphill
  slope_down_10deg: {vx: 0.5, model: {ground: slope, slope_deg: -10.0}}
  soft_ground: {vx: 0.5, model: {ground: soft}}
  pushes: {vx: 0.5, task: {push_interval_s: 2.0, push_max_vel: 1.0}}     # dv_xy uniform +-1 m/s every 2 s
  menagerie_contact: {vx: 0.5, model: {contact: menagerie}}              # sim-to-sim
  # The fall rate: 20 s episodes under the training randomisation on flat ground, with its push
  # (dv_xy uniform +-1.8 m/s at 15 +- 1 s, so at every gait phase); 256 robots: a 5 % fall rate reads
  # with a 95 % interval of 3-8.5 %. _phase_locked: the push at 15 s exactly, so every robot is pushed at one gait phase
  # (the planner restarts at phase 0 with each episode), as with env.task.push_jitter_s=0.
  training_pushes: {vx: 0.5, task: {push_interval_s: 15.0, push_max_vel: 1.8, push_jitter_s: 1.0}, duration_s: 20.0, num_robots: 256}
  training_pushes_phase_locked: {vx: 0.5, task: {push_interval_s: 15.0, push_max_vel: 1.8, push_jitter_s: 0.0}, duration_s: 20.0, num_robots: 256}
scenarios: null         # e.g. [training_pushes]: only these robustness scenarios; null: all
friction_sweep: [0.3, 0.5, 0.8, 1.25]  # foot friction; task.randomize off so it holds
friction_vx: 0.5        # m/s

joystick:               # v*_x = vx_max (1 - cos(2 pi t / vx_period_s)) / 2, v*_y = vy_max sin(2 pi t / vy_period_s),
                        # w*_z = wz_max sin(2 pi t / wz_period_s)
  vx_max: 1.0           # m/s
  vx_period_s: 10.0
  vy_max: 0.5           # m/s; 0: the paper's joystick (forward and yaw only)
  vy_period_s: 13.0
  wz_max: 1.0           # rad/s
  wz_period_s: 7.0

plots: true
torch_threads: 1
nthread: 1              # MuJoCo batch threads

# Hydra writes nothing of its own (no run folder, no log file): the outputs are the ones above.
hydra:
  output_subdir: null
  run:
    dir: .
  job:
    chdir: false
