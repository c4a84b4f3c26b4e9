# Render a rollout off-screen: python -m synloco.play checkpoint=PATH [key=value ...]
# Schema: synloco.play.PlayConfig. MP4 with imageio + imageio-ffmpeg, else GIF (Pillow).
defaults:
  - play_schema
  - override hydra/job_logging: stdout
  - _self_

checkpoint: null          # null: the shipped policy synloco/assets/policy_synloco.pt
out: null                 # .mp4 | .gif; null: outputs/play/<checkpoint name>.<mp4|gif> (ignored by git)
duration_s: 10.0          # simulated seconds
command: [0.5, 0.0, 0.0]  # v*_x, v*_y [m/s], w*_z [rad/s]
fps: 25                   # frames per simulated second (<= 50, the policy rate)
width: 480
height: 360
seed: 0
gl: null                  # OpenGL backend tried first: egl | osmesa | glfw; null: egl, then osmesa
model: {}                 # ModelConfig overrides, e.g. {ground: slope, slope_deg: 10.0}
task: {}                  # TaskConfig overrides, e.g. {noise: false}
camera:                   # tracks the trunk
  distance: 1.6           # m
  azimuth: 135.0          # deg
  elevation: -20.0        # deg, negative looks down

# Hydra writes nothing of its own (no run folder, no log file): the outputs are the ones above.
hydra:
  output_subdir: null
  run:
    dir: .
  job:
    chdir: false
