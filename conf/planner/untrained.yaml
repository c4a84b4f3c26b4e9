# The CPG structure without behaviour cloning: the motor layer plays the default pose at every
# phase (least squares on the RBF features), so the baseline stands still while the networks
# still see the oscillator state (a gait clock) - the no-BC ablation.
enabled: true
weights: null
init: default_pose
