# The CPG planner with the behaviour-cloned weights (SYNLOCO Sec. III); weights: null = shipped file.
enabled: true
weights: null
init: cloned
# Extension (not in the paper): each hip's mean over the gait cycle [rad]. The cloned dog's hips sit
# 0.15-0.30 rad inward (its feet 0.05-0.10 m from the midline); 0.0 gives the planner the Go1's own
# stance (feet at +-0.127 m), keeping every joint's swing. null = the clone's.
hip_mean: null
