# Sim-to-sim deployment of an exported controller in a plain MuJoCo loop:
#   python -m synloco.export out=outputs/policy.pt
#   python -m synloco.deploy policy=outputs/policy.pt model=menagerie [key=value ...]
# Schema: synloco.deploy.DeployConfig.
defaults:
  - deploy_schema
  - override hydra/job_logging: stdout
  - _self_

policy: null            # required: an exported controller (TorchScript with synloco_export.json)
model: fast             # fast | menagerie (the project's Go1), or a path to an MJCF with Menagerie's names
script: null            # YAML of timed commands and pushes; null: conf/deploy/commands.yaml
timestep: null          # physics step [s]; null: the scene's own (project 0.005, Menagerie's go1.xml 0.002)
kp: 75.0                # N m / rad (paper Sec. IV)
kd: 1.5                 # N m s / rad
torque_limits:          # N m, the Go1's motors
  hip: 23.7
  thigh: 23.7
  calf: 35.55
spawn_height: 0.35      # m: trunk above the floor at t = 0, level, at rest (the env's spawn)
spawn_pose: [0.0, 0.9, -1.8]  # rad: hip, thigh, calf of every leg
transient_s: 1.0        # dropped from the start of every command segment in the metrics
out_dir: null           # null: outputs/deploy/<policy stem>__<model name>
video: true             # where an OpenGL backend renders; MP4 with imageio-ffmpeg, else GIF
gl: null                # egl | osmesa | glfw tried first; null: egl, then osmesa
fps: 25
width: 480
height: 360
camera:                 # tracks the trunk
  distance: 1.6         # m
  azimuth: 135.0        # deg
  elevation: -20.0      # deg, negative looks down
torch_threads: 1

# Hydra writes nothing of its own (no run folder, no log file): the outputs are out_dir's.
hydra:
  output_subdir: null
  run:
    dir: .
  job:
    chdir: false
