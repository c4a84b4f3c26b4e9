# The paper's phi = pi/60 with the resolved alpha = 1.01: 120.4 updates per cycle
# (2.41 s at 50 Hz, 0.60 s at 200 Hz) (docs/paper_readings.md Sec. 2).
defaults:
  - synloco
  - _self_
frequency_hz: null
phi: 0.05235987755982988   # pi / 60 [rad]
