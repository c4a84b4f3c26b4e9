"""The key contract between the env, the planner, the reward terms and the metrics.

The env writes every quantity below once per step (at ``reset`` and under
``"next"`` after ``step``), all float32 unless noted, batch shape ``[N]``.
Reward terms and evaluation metrics only *read* these keys, so a user's own
env can reuse a term by writing the same keys (the key contract below).

Frames: "body" is the trunk frame (x forward, y left, z up); foot positions
are relative to the trunk frame origin, expressed in that frame.
Legs are ordered FR, FL, RR, RL; joints per leg (hip abduction, thigh, calf).
"""

# ---- written by the env -------------------------------------------------
OBSERVATION = "observation"  # (N, 49) noisy, scaled policy input (docs/paper_readings.md Sec. 4)
OBSERVATION_HISTORY = "observation_history"  # (N, H * 49) the H observations before this one, oldest first
#   (only with Go1Env(obs_history=H), H > 0; at an episode's start each is its first observation)
COMMANDS = "commands"  # (N, 3) v*_x [m/s], v*_y [m/s], w*_z [rad/s]
BASE_LIN_VEL = "base_lin_vel"  # (N, 3) trunk linear velocity, body frame [m/s]
BASE_ANG_VEL = "base_ang_vel"  # (N, 3) trunk angular velocity, body frame [rad/s]
PROJECTED_GRAVITY = "projected_gravity"  # (N, 3) unit gravity in body frame
BASE_HEIGHT = "base_height"  # (N, 1) trunk height above the terrain below it [m]
JOINT_POS = "joint_pos"  # (N, 12) [rad]
JOINT_VEL = "joint_vel"  # (N, 12) [rad/s]
JOINT_ACC = "joint_acc"  # (N, 12) (qdot_t - qdot_{t-1}) / dt_policy [rad/s^2]
LAST_ACTION = "last_action"  # (N, 12) the action a_t applied at this step
PREV_ACTION = "prev_action"  # (N, 12) the action a_{t-1} of the step before
JOINT_BASE = "joint_base"  # (N, 12) baseline q_base used this step (q_CPG or default) [rad]
JOINT_TARGET = "joint_target"  # (N, 12) q_t = q_base + scale * a, before the filter [rad]
FOOT_CONTACT = "foot_contact"  # (N, 4) bool, foot touches the ground
FOOT_FIRST_CONTACT = "foot_first_contact"  # (N, 4) bool, touchdown at this step
FOOT_AIR_TIME = "foot_air_time"  # (N, 4) [s] time since lift-off; at a touchdown
#   step it holds the duration of the swing that just ended, then restarts at 0.
FOOT_POS_B = "foot_pos_b"  # (N, 4, 3) actual foot positions, body frame [m]
FOOT_POS_DES_B = "foot_pos_des_b"  # (N, 4, 3) FK(JOINT_BASE), body frame [m]
LEG_VELOCITY = "leg_velocity"  # (N, 3) trunk velocity estimated from the noisy joint readings, gyro and
#   foot contacts by leg odometry (kinematics.leg_odometry), body frame [m/s]: what a robot can measure
FOOT_COLLISIONS = "foot_collisions"  # (N, 1) number of foot-foot contacts
PUSH_AGE = "push_age"  # (N, 1) time since the episode's latest trunk push [s]; PUSH_AGE_NONE before its first
PUSH_AGE_NONE = 1000.0  # [s] the push age of an episode not pushed yet
PHYSICS_UNSTABLE = "physics_unstable"  # (N, 1) bool, state blew up at this step
TERMINATED = "terminated"  # (N, 1) bool, torchrl's done key: the episode ended by a fall (not the time limit)
#   (the env terminates and resets that robot; it never emits NaN)

# ---- read by the env (optional input written by the policy graph) --------
Q_BASE_INPUT = "q_cpg"  # (N, 12) planner output; the default pose when absent

# ---- written by the planner TensorDictModule ------------------------------
CPG_STATE = "cpg_state"  # (N, 2) oscillator state carried across steps
CPG_SIGNAL = "cpg_signal"  # (N, 2) (o0, o1) at this step
Q_CPG = "q_cpg"  # (N, 12) baseline joint positions [rad]
IS_INIT = "is_init"  # (N, 1) bool, written by torchrl's InitTracker

# ---- reward terms ----------------------------------------------------------
REWARD_TERMS = "reward_terms"  # nested: (REWARD_TERMS, name) -> (N, 1) unweighted value

LEG_NAMES = ("FR", "FL", "RR", "RL")
JOINT_NAMES = tuple(f"{leg}_{j}_joint" for leg in LEG_NAMES for j in ("hip", "thigh", "calf"))
