# The Go1 task (docs/paper_readings.md Sec. 1, 4, 6); fields of synloco.envs.{go1_model.ModelConfig, task.TaskConfig}.
nthread: 2            # MuJoCo batched stepping threads
action_clip: 10.0     # |a| limit before the residual scale
model:
  contact: fast       # fast (pyramidal, impratio 1, condim 3) | menagerie (elliptic, 100, condim 6)
  impratio: null      # null: the preset's; 100 holds a standing Go1 on 10 deg under fast (0.013 m/s creep)
  noslip_iterations: 0  # MuJoCo's no-slip sweeps; 2 hold it (under 0.001 m/s) at about 0.8 of the speed
  # (the recipe trained with 2 turned worse, joystick w_z error 0.22-0.26 rad/s, and fell more under
  # menagerie, 18.8 %: results/recipe/noslip/)
  ground: flat        # flat | slope | soft | tilted (each robot's own slope, task.slope_prob)
  slope_deg: 10.0
  foot_friction: 0.8
  added_trunk_mass: 0.0
  kp: 75.0            # N m / rad
  kd: 1.5             # N m s / rad
  timestep: 0.005     # s
task:
  n_substeps: 4
  episode_length_s: 20.0
  action_scale: 0.25  # rad per unit action
  filter_alpha: 0.7
  vx_range: [-1.0, 1.0]
  vy_range: [-1.0, 1.0]
  wz_range: [-1.0, 1.0]
  command_resample_s: 10.0
  heading_prob: 0.0   # share of command draws that hold a target heading: w* = clip(heading_gain * error)
  heading_gain: 0.5   # 1/s (legged_gym's)
  termination: trunk  # trunk | non_foot
  randomize: true
  trunk_mass_range: [-1.0, 1.0]
  friction_range: [0.5, 1.25]
  push_interval_s: 15.0
  push_max_vel: 1.8
  push_jitter_s: 1.0  # each episode's pushes shift by U(-1, 1) s, so they land at every gait phase (0: at two)
  slope_prob: 0.0     # with model.ground=tilted: the share of episodes on a slope
  slope_deg_range: [0.0, 10.0]  # its angle, uniform [deg]; uphill towards a uniform direction
  mix_contact: menagerie  # a contact preset (model.contact's choices) that ...
  mix_contact_prob: 0.0   # ... this share of the episodes runs under instead of model.contact's, drawn per robot
  noise: true
