policy: outputs/policy.pt
model: ../shared/data/unitree_go1/go1.xml
script: null
timestep: null
kp: 75.0
kd: 1.5
torque_limits:
  hip: 23.7
  thigh: 23.7
  calf: 35.55
spawn_height: 0.35
spawn_pose:
- 0.0
- 0.9
- -1.8
transient_s: 1.0
out_dir: results/sim2sim/go1_xml
video: false
gl: null
fps: 25
width: 480
height: 360
camera:
  distance: 1.6
  azimuth: 135.0
  elevation: -20.0
torch_threads: 1
