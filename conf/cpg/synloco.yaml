# CPG gait planner, resolved default (docs/paper_readings.md Sec. 2; fields of synloco.modules.cpg_config.CPGConfig).
# A 1.5 Hz trot, the gait frequency the paper reports, updated at the 50 Hz policy rate;
# phi is corrected so the measured limit-cycle period is 1 / frequency_hz.
alpha: 1.01            # > 1 for a limit cycle (the paper's 0.01 decays to zero)
frequency_hz: 1.5      # gait frequency [Hz]
phi: null              # rotation per update [rad]; set it to override frequency_hz
update_rate_hz: 50.0   # oscillator updates per second [Hz]
calibrate: true        # correct phi so the measured period matches frequency_hz
num_rbf: 20            # H
rbf_sigma: 0.1         # RBF width
num_joints: 12
