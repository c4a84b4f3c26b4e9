# The paper's values as printed: alpha = 0.01, phi = pi/60 (Sec. III-A). alpha <= 1 decays to
# zero, so building a planner from this preset raises an error; it reproduces the typo only.
defaults:
  - synloco
  - _self_
alpha: 0.01
frequency_hz: null
phi: 0.05235987755982988   # pi / 60 [rad]
