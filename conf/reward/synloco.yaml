# SYNLOCO Table I (reward functions and weights): reward = sum(weight * term * dt).
# The keys are the arguments of synloco.rewards.make_reward_transform, so
# hydra.utils.instantiate(cfg.reward) builds the reward transform.
# Each term's unweighted value is logged under ("reward_terms", name).
_target_: synloco.rewards.make_reward_transform
_convert_: all

dt: 0.02  # [s] policy period: 4 physics steps of 0.005 s (docs/paper_readings.md Sec. 1)

terms:  # name: weight; weight 0 = computed and logged, not added
  tracking_lin_vel: 1.0
  tracking_ang_vel: 0.5
  lin_vel_z: -2.0
  ang_vel_xy: -0.05
  orientation: -5.0
  base_height: -1.0
  joint_acc: -1.0e-7
  action_rate: -0.005
  self_collision: -0.001
  feet_air_time: 1.5
  foot_position: 0.3

# Clip the weighted sum at 0 each step (legged_gym's only_positive_rewards, its default; the paper
# does not say). Without it a robot losing its balance earns less than nothing per step, so falling
# early pays; clipped, pushed robots fell more, not less (26.6 % against 18.0 % of 20 s episodes;
# docs/paper_readings.md Sec. 5).
only_positive: false

# Term parameters (each goes to the selected terms that accept it).
tracking_sigma: 0.25  # [m^2/s^2] linear, [rad^2/s^2] angular velocity tracking
tracking_ang_sigma: null  # [rad^2/s^2] the angular kernel alone (an extension); null = tracking_sigma
# docs/paper_readings.md Sec. 5: h* is the Go1's nominal trunk height in the simulator
# (about 0.26-0.27 m in the MuJoCo home pose); the paper's 0.317 m is the real robot's.
base_height_target: 0.27  # [m]
base_height_sigma: 8.1e-4  # [m^2]
air_time_target: 0.5  # [s] air time that breaks even
# Gate of legged_gym (not in the paper's table): no air-time reward while
# ||v*_xy|| <= this [m/s]. null = no gate, the paper's formula taken literally.
air_time_min_command: 0.1
foot_position_sigma: 0.02  # [m^2]
# Extension (not in the paper): the planner's planted feet sweep back at about 0.93 m/s
# whatever the command; with a speed here [m/s] the foot target's stride is scaled by
# v*_x / speed (synloco.rewards.FootPosition). null = the paper's p_d (FK of q_CPG).
foot_position_stride_speed: null
# With a stride speed: forward = the stride scaled by v*_x; twist = each foot's stride by its own velocity
# under the commanded (v*_x, v*_y, w*_z), so turning and sideways steps have targets too (an extension).
foot_position_stride: forward
# Extension (not in the paper): with a stride speed, the stride is planned for the command plus this share
# in [0, 1] of the trunk's velocity error (measured minus commanded twist; the reward reads the true trunk
# velocity, the actor does not): 1 asks a pushed robot for the stride its speed needs. 0 = the command's.
foot_position_stride_feedback: 0.0
# Extension (not in the paper): the cloned planner keeps the dog's narrow stance (feet 0.05-0.10 m
# from the midline); a width here [m] sets every foot target's lateral position to +-width/2
# (0.253: the Go1's hips at zero). null = the planner's.
foot_position_width: null
# Extension (not in the paper): the lowest foot-target height in the body frame [m]; the planner's
# stance dips below it are raised to it. -0.247 = a Go1 foot (radius 0.023 m) on flat ground under a level
# trunk at 0.27 m (base_height_target), where the clone's stance dips lie 3-4.4 cm deeper. null = the planner's.
foot_position_floor: null
# Extension (not in the paper): the weight in [0, 1] of the lateral part of the foot-position distance.
# 1 = the paper's isotropic distance; 0 = a foot may step sideways (to catch a push) at no cost.
foot_position_lateral_scale: 1.0
# Extension (not in the paper): for this long after each trunk push [s] the planner's terms (foot_position,
# swing_contact) are 0, so a pushed robot may step off the planned path to catch itself. 0 = always on.
push_grace_s: 0.0
# Extension (not in the paper; its term swing_contact is off unless added, e.g.
# +reward.terms.swing_contact=-1.0, or a recipe phase): the feet's body-frame heights [m] (FR, FL, RR, RL) above which the
# planner's foot is in swing. null = each foot's mid height over the planner's cycle (make_env).
swing_z: null
# Extension (not in the paper; its term feet_clearance is off unless added, e.g.
# +reward.terms.feet_clearance=-1.0, or a recipe phase): the sole height [m] a foot moving over the ground
# is charged its distance from, times the root of its speed (synloco.rewards.FeetClearance).
clearance_height: 0.08
