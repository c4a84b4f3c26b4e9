# The dog clip's own cycle, 0.533 s (1.875 Hz), at the 50 Hz policy rate.
defaults:
  - synloco
  - _self_
frequency_hz: 1.875    # [Hz]
