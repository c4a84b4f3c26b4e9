# The CPG planner with the behaviour-cloned weights (SYNLOCO Sec. III); weights: null = shipped file.
enabled: true
weights: null
init: cloned
# Extensions (not in the paper), at most one of them: the planner's stance. The cloned dog's hips sit
# 0.15-0.30 rad inward, its feet 0.05-0.10 m from the midline; the Go1's legs stand 0.127 m out.
# stance_width [m]: the feet moved out to +-width/2 (0.2535: the Go1's), their path in x and z kept
# (a constant joint offset from inverse kinematics). hip_mean [rad]: each hip's mean over the cycle
# (0.0: about the Go1's width, the trunk about 1 cm lower). null = the clone's.
stance_width: null
hip_mean: null
# Extension (not in the paper): true replaces the clone's motor weights by their left-right symmetric
# part, so the left legs play the right legs' mirror image half a cycle later (the dog swings its left
# thighs 6-10 % wider; synloco.modules.cpg_network.CPGNetwork.symmetrise). false = the clone.
symmetric: false
# Extension (not in the paper, whose rhythm is fixed at the clone's 1.5 Hz): > 0 gives the policy a 13th
# action that sets the planner's rate, (1 + phase_rate clip(a, -1, 1)) times the clone's, at every step
# (e.g. 0.5: 0.75-2.25 Hz), so a pushed robot may step sooner. 0 = the paper's 12 actions.
# 0.3 on seed 1 of recipe=synloco from scratch: 1.18-1.63 Hz rising with speed, v_x within 10 % and 2-3 deg
# of heading change on the 10 deg slopes on both presets, but falls 9.1 / 14.3 % against 7.9 / 12.6 % and
# no trot at 0.25 m/s (results/recipe/phase_rate/scratch/)
phase_rate: 0.0
