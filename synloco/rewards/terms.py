"""The eleven SYNLOCO reward terms, one TorchRL transform each.

SYNLOCO Table I (reward functions). Each class names the keys it reads (its
``in_keys``, from :mod:`synloco.keys`), writes its unweighted value under
``("reward_terms", name)`` and calls the math in
:mod:`synloco.rewards.functional`. The paper's weights live in
``conf/reward/synloco.yaml`` and :data:`synloco.rewards.PAPER_WEIGHTS`.

Examples:
    >>> import torch
    >>> from tensordict import TensorDict
    >>> from synloco.rewards import TrackingLinVel
    >>> td = TensorDict(
    ...     {"commands": torch.tensor([[1.0, 0.0, 0.0]]), "base_lin_vel": torch.tensor([[0.5, 0.0, 0.0]])},
    ...     batch_size=[1],
    ... )
    >>> TrackingLinVel()(td)["reward_terms", "tracking_lin_vel"]
    tensor([[0.3679]])

    On an env (here the small one of :mod:`synloco.rewards.testing`, which
    writes every key of the contract):

    >>> from torchrl.envs import TransformedEnv
    >>> from synloco.rewards.testing import KeyContractEnv
    >>> env = TransformedEnv(KeyContractEnv(batch_size=[2]), TrackingLinVel())
    >>> env.rollout(3)["next", "reward_terms", "tracking_lin_vel"].shape
    torch.Size([2, 3, 1])
"""

from __future__ import annotations

import torch
from torch import Tensor

from synloco import keys
from synloco.modules.kinematics import FOOT_RADIUS, LEG_SIGN_Y, foot_velocities, hip_positions
from synloco.rewards import functional as F
from synloco.rewards.base import RewardTerm, check_number
from synloco.rewards.registry import register_term


def _grace(term: RewardTerm, push_grace_s: float, reads: list) -> float:
    """The checked grace after a push [s]; a positive one adds ``push_age`` to the keys ``term`` reads."""
    grace = check_number(term._owner(), "push_grace_s", push_grace_s)
    if grace < 0.0:
        raise ValueError(f"{term._owner()}: push_grace_s is a time after a push [s], >= 0; got {push_grace_s!r}")
    if grace > 0.0:
        reads.append(keys.PUSH_AGE)
    return grace


@register_term
class TrackingLinVel(RewardTerm):
    """exp(-||v*_xy - v_xy||^2 / sigma), paper weight 1.

    Args:
        tracking_sigma: denominator [m^2/s^2], 0.25 in the paper.
    """

    name = "tracking_lin_vel"

    def __init__(self, *, tracking_sigma: float = 0.25):
        super().__init__(reads=[keys.COMMANDS, keys.BASE_LIN_VEL])
        self.sigma = check_number(self._owner(), "tracking_sigma", tracking_sigma, positive=True)

    def compute(self, commands: Tensor, base_lin_vel: Tensor) -> Tensor:
        return F.tracking_lin_vel(commands, base_lin_vel, self.sigma)


@register_term
class TrackingAngVel(RewardTerm):
    """exp(-(w*_z - w_z)^2 / sigma), paper weight 0.5.

    Args:
        tracking_sigma: denominator [rad^2/s^2], 0.25 in the paper (shared
            with :class:`TrackingLinVel` in the flat reward config).
        tracking_ang_sigma: this term's own denominator [rad^2/s^2] (an
            extension); None uses ``tracking_sigma``. A sharper linear kernel
            then leaves the yaw kernel's slope at large errors as it was:
            d/de exp(-e^2/s) at e = 0.5 rad/s is -1.5 with s = 0.25, -0.8 with 0.1.
    """

    name = "tracking_ang_vel"

    def __init__(self, *, tracking_sigma: float = 0.25, tracking_ang_sigma: float | None = None):
        super().__init__(reads=[keys.COMMANDS, keys.BASE_ANG_VEL])
        name, sigma = (("tracking_sigma", tracking_sigma) if tracking_ang_sigma is None
                       else ("tracking_ang_sigma", tracking_ang_sigma))
        self.sigma = check_number(self._owner(), name, sigma, positive=True)

    def compute(self, commands: Tensor, base_ang_vel: Tensor) -> Tensor:
        return F.tracking_ang_vel(commands, base_ang_vel, self.sigma)


@register_term
class LinVelZ(RewardTerm):
    """v_z^2 [m^2/s^2], vertical trunk velocity penalty, paper weight -2."""

    name = "lin_vel_z"

    def __init__(self):
        super().__init__(reads=[keys.BASE_LIN_VEL])

    def compute(self, base_lin_vel: Tensor) -> Tensor:
        return F.lin_vel_z(base_lin_vel)


@register_term
class AngVelXY(RewardTerm):
    """||w_xy||^2 [rad^2/s^2], roll/pitch rate penalty, paper weight -0.05."""

    name = "ang_vel_xy"

    def __init__(self):
        super().__init__(reads=[keys.BASE_ANG_VEL])

    def compute(self, base_ang_vel: Tensor) -> Tensor:
        return F.ang_vel_xy(base_ang_vel)


@register_term
class Orientation(RewardTerm):
    """g_x^2 + g_y^2 of the projected gravity, trunk orientation penalty, paper weight -5."""

    name = "orientation"

    def __init__(self):
        super().__init__(reads=[keys.PROJECTED_GRAVITY])

    def compute(self, projected_gravity: Tensor) -> Tensor:
        return F.orientation(projected_gravity)


@register_term
class BaseHeight(RewardTerm):
    """1 - exp(-(h - h*)^2 / sigma), trunk height penalty, paper weight -1.

    docs/paper_readings.md Sec. 5: h* is the Go1's nominal trunk height *in the
    simulator*. The paper's 0.317 m was measured on the real robot; the MuJoCo
    Go1 stands at about 0.26-0.27 m in its home pose, hence the 0.27 m default.

    Args:
        base_height_target: h* [m].
        base_height_sigma: denominator [m^2], 8.1e-4 in the paper (a width of
            about 2.8 cm).
    """

    name = "base_height"

    def __init__(self, *, base_height_target: float = 0.27, base_height_sigma: float = 8.1e-4):
        super().__init__(reads=[keys.BASE_HEIGHT])
        self.target = check_number(self._owner(), "base_height_target", base_height_target)
        self.sigma = check_number(
            self._owner(), "base_height_sigma", base_height_sigma, positive=True
        )

    def compute(self, base_height: Tensor) -> Tensor:
        return F.base_height(base_height, self.target, self.sigma)


@register_term
class JointAcc(RewardTerm):
    """||qddot||^2 [rad^2/s^4] of the env's finite-difference joint acceleration, paper weight -1e-7."""

    name = "joint_acc"

    def __init__(self):
        super().__init__(reads=[keys.JOINT_ACC])

    def compute(self, joint_acc: Tensor) -> Tensor:
        return F.joint_acc(joint_acc)


@register_term
class ActionRate(RewardTerm):
    """||a_{t-1} - a_t||^2 of the policy actions, paper weight -0.005.

    The paper writes ||q*_{t-1} - q*_t||^2 without defining q*. Read here as
    the policy action, as legged_gym's ``_reward_action_rate`` does: the
    residual joint command is ``action_scale * a`` (docs/paper_readings.md Sec. 1), so this is
    that residual's rate divided by action_scale^2 [rad^2]. The planner's own
    motion (q_CPG) is not penalised.
    """

    name = "action_rate"

    def __init__(self):
        super().__init__(reads=[keys.LAST_ACTION, keys.PREV_ACTION])

    def compute(self, last_action: Tensor, prev_action: Tensor) -> Tensor:
        return F.action_rate(last_action, prev_action)


@register_term
class SelfCollision(RewardTerm):
    """Number of foot-foot collisions at this step, paper weight -0.001."""

    name = "self_collision"

    def __init__(self):
        super().__init__(reads=[keys.FOOT_COLLISIONS])

    def compute(self, foot_collisions: Tensor) -> Tensor:
        return F.self_collision(foot_collisions)


@register_term
class Termination(RewardTerm):
    """1 at the step an episode ends by a fall, 0 otherwise (not at the time limit).

    Not in the paper's table: legged_gym's ``termination`` term, weight 0 here
    (logged only). With a negative weight falling costs more than the
    penalties a robot collects while it fights a push (``docs/paper_readings.md``
    Sec. 5: at ``-200`` it did not lower the falls). It reads torchrl's
    ``"terminated"`` done key, which every torchrl env writes, so it is checked
    in the data, not in the observation spec.
    """

    name = "termination"

    def __init__(self):
        super().__init__(reads=[keys.TERMINATED])

    def check_inputs(self, observation_spec) -> None:
        pass  # "terminated" is a done key, in every torchrl env's done spec

    def compute(self, terminated: Tensor) -> Tensor:
        return F.termination(terminated)


@register_term
class SwingContact(RewardTerm):
    """Feet on the ground while the planner lifts them: an extension, not in the paper's table.

    The value is the number of feet in contact (``foot_contact``) while their
    planned height (``foot_pos_des_b``, FK of q_CPG) is above ``swing_z``, each
    foot's mid height between its lowest and highest planned point over the
    cycle: so a foot dragged through the upper half of its planned swing
    counts 1 per step. Use a negative weight (``+reward.terms.swing_contact=-1.0``, or a recipe phase).
    Without it the trained policies keep the rear feet down at 0.25-0.5 m/s
    (in contact in 94-100 % of their planned swing, ``docs/paper_readings.md``
    Sec. 5), which neither the air-time nor the foot-position term prevents.
    It is gated like the air-time term (``air_time_min_command``): the planner
    steps whatever the command, and a robot told to stand is not charged.
    The threshold is a height, not the plan's direction: on ``recipe=synloco``'s
    planner it flags 33 % of the cycle for a front foot and 47 % for a rear one,
    whose plan rises above it during the last 30 % of its backward sweep (the
    dog's push-off) and stays under it for 36 % of its forward swing.

    Args:
        swing_z: the four feet's swing thresholds, body frame [m] (FR, FL, RR,
            RL). ``synloco.train.make_env`` fills them from the planner
            (``CPGNetwork.swing_heights``) when the config leaves them null.
        air_time_min_command: gate on ||v*_xy|| [m/s], or None for no gate.
        push_grace_s: for this long after a push [s] the term is 0 (:class:`FootPosition`).
    """

    name = "swing_contact"

    def __init__(self, *, swing_z=None, air_time_min_command: float | None = 0.1, push_grace_s: float = 0.0):
        reads = [keys.FOOT_CONTACT, keys.FOOT_POS_DES_B]
        if air_time_min_command is not None:
            reads.append(keys.COMMANDS)
        self.grace = _grace(self, push_grace_s, reads)
        super().__init__(reads=reads)
        if swing_z is None or len(swing_z) != 4:
            raise ValueError(f"{self._owner()}: swing_z must be 4 body-frame heights [m] (FR, FL, RR, RL), got "
                             f"{swing_z!r}; with a planner, leave it null and synloco.train.make_env fills it")
        self.swing_z = torch.tensor([check_number(self._owner(), "swing_z", z) for z in swing_z])
        self.min_command = (
            None
            if air_time_min_command is None
            else check_number(self._owner(), "air_time_min_command", air_time_min_command)
        )

    def compute(self, foot_contact: Tensor, foot_pos_des_b: Tensor, commands: Tensor | None = None,
                push_age: Tensor | None = None) -> Tensor:
        term = F.swing_contact(foot_contact, foot_pos_des_b, self.swing_z, commands, self.min_command)
        return term if push_age is None else F.push_grace(term, push_age, self.grace)


@register_term
class FeetClearance(RewardTerm):
    """Feet moving over the ground away from a swing height: an extension, not in the paper's table.

    Sum over feet of |h_f - clearance_height| sqrt(|v_xy,f|), with h_f the sole's height above
    the ground (:func:`synloco.rewards.functional.foot_heights`) and v_xy,f the foot's
    world-horizontal velocity (:func:`synloco.rewards.functional.foot_world_velocity`, from the
    trunk's velocity and the legs' J(q) qdot). A planted foot costs nothing; a foot that swings
    low or slides on the ground pays. MuJoCo Playground's Go1 joystick task weighs a term of this
    form. Use a negative weight (``+reward.terms.feet_clearance=-1.0``, or a recipe phase). It
    reads the trunk's true velocity, as the tracking terms do.

    Args:
        clearance_height: the sole's swing height [m] (the Go1's foot sphere, 0.023 m, under the
            foot centre).
    """

    name = "feet_clearance"

    def __init__(self, *, clearance_height: float = 0.08):
        super().__init__(reads=[keys.FOOT_POS_B, keys.JOINT_POS, keys.JOINT_VEL, keys.BASE_LIN_VEL,
                                keys.BASE_ANG_VEL, keys.PROJECTED_GRAVITY, keys.BASE_HEIGHT])
        self.height = check_number(self._owner(), "clearance_height", clearance_height, positive=True)

    def compute(self, foot_pos_b: Tensor, joint_pos: Tensor, joint_vel: Tensor, base_lin_vel: Tensor,
                base_ang_vel: Tensor, projected_gravity: Tensor, base_height: Tensor) -> Tensor:
        q, qd = joint_pos.double(), joint_vel.double()  # the central difference of J qdot in float64
        relative = foot_velocities(q, qd).to(foot_pos_b.dtype)
        vel = F.foot_world_velocity(foot_pos_b, relative, base_lin_vel, base_ang_vel)
        heights = F.foot_heights(foot_pos_b, projected_gravity, base_height, FOOT_RADIUS)
        return F.feet_clearance(heights, F.horizontal_speed(vel, projected_gravity), self.height)


@register_term
class FeetAirTime(RewardTerm):
    """Sum over feet of (t_air - 0.5 s), counted at touchdown, paper weight 1.5.

    Edge cases:

    - no touchdown at this step: 0 (the term is non-zero only at touchdowns);
    - first touchdown of an episode: whatever ``foot_air_time`` holds, i.e.
      the time since the reset when the env starts the counter at 0 and the
      robot spawns in the air; a landing quicker than the target is penalised,
      as in legged_gym;
    - zero (small) command: 0 with the default gate, so the robot is not paid
      for stepping in place; ``air_time_min_command=None`` removes the gate.

    The gate is not in the paper's table; it is legged_gym's
    (``_reward_feet_air_time``), whose PPO settings the paper reproduces, and
    it is the default here. Set ``air_time_min_command: null`` for the paper's
    formula taken literally. Without the gate the term does not read
    ``commands``.

    Args:
        air_time_target: air time [s] that breaks even, 0.5 in the paper.
        air_time_min_command: gate on ||v*_xy|| [m/s], or None for no gate.
    """

    name = "feet_air_time"

    def __init__(
        self, *, air_time_target: float = 0.5, air_time_min_command: float | None = 0.1
    ):
        reads = [keys.FOOT_AIR_TIME, keys.FOOT_FIRST_CONTACT]
        if air_time_min_command is not None:
            reads.append(keys.COMMANDS)
        super().__init__(reads=reads)
        self.target = check_number(self._owner(), "air_time_target", air_time_target)
        self.min_command = (
            None
            if air_time_min_command is None
            else check_number(self._owner(), "air_time_min_command", air_time_min_command)
        )

    def compute(
        self, foot_air_time: Tensor, foot_first_contact: Tensor, commands: Tensor | None = None
    ) -> Tensor:
        return F.feet_air_time(
            foot_air_time, foot_first_contact, commands, self.target, self.min_command
        )


@register_term
class FootPosition(RewardTerm):
    """Sum over feet of exp(-||p_f - p_d||^2 / sigma), paper weight 0.3.

    docs/paper_readings.md Sec. 5: p_d is the planner's desired foot position (forward
    kinematics of q_CPG, ``foot_pos_des_b``) and p_f the actual one
    (``foot_pos_b``), both in the body frame [m]. Its maximum is the number of
    feet (4).

    The paper's planner has no command input (Sec. III-A): its planted feet
    sweep back at about 0.93 m/s in the body frame, so a foot that follows p_d
    on the ground pushes the trunk at that speed whatever v*_x is, and at low
    commands the term pays for sliding feet. ``foot_position_stride_speed`` (an
    extension, off by default) scales p_d's forward offset from the hip by
    v*_x / stride_speed (:func:`synloco.rewards.functional.scale_stride`), so
    the target stride matches the commanded speed; the planner itself is
    unchanged. The term then reads ``commands``. ``foot_position_stride``
    ``"twist"`` (an extension) scales each foot's stride by its own velocity
    under the commanded twist, turning and sideways commands included
    (:func:`synloco.rewards.functional.twist_stride`); ``"forward"`` by v*_x only.
    ``foot_position_stride_feedback`` (an extension; 0, the command, by default) plans
    the stride for the command plus that share of the trunk's deviation from it
    (:func:`synloco.rewards.functional.feedback_twist`; the term then reads the
    trunk's velocity): at 1 a robot pushed forward to 2 m/s is asked for the
    stride of 2 m/s, its feet placed further ahead, which brakes it.

    The cloned planner keeps the dog's narrow stance: its feet sit 0.05-0.10 m
    from the trunk's midline (the rear right one 0.05 m), where the Go1's legs,
    hips at zero, stand 0.127 m out. That narrow base tips over under a
    sideways push. ``foot_position_width`` (an extension, off by default) sets
    every target foot's lateral position to half that width, right feet at
    -width/2 and left feet at +width/2 (0.253 m: the Go1's hips at zero).

    A target pinned in y, at sigma 0.002 m^2, charges a foot that steps out
    sideways to catch a lateral push: 4.5 cm off keeps exp(-1) = 0.37 of its
    share. ``foot_position_lateral_scale`` (an extension; 1, the paper's
    isotropic distance, by default) weighs the lateral part of the squared
    distance, so at 0 only the forward and vertical path is tracked.

    The clone's stance feet are not level: on the Go1 (stance width 0.2535 m,
    symmetrised) a planted front foot runs at a median 0.252 m below the trunk
    and dips to 0.277 m at the end of its stance, and a rear one starts its
    stance at 0.291 m and rises to 0.220 m (the dog's push-off). Under a level
    trunk at 0.27 m a foot centre on flat ground is 0.247 m below it, so the
    dips lie 3-4.4 cm under the floor, where no foot can follow them.
    ``foot_position_floor`` (an extension, off by default) raises every target
    height below it to it (:func:`synloco.rewards.functional.floor_feet`):
    -0.247 is a Go1 foot (radius 0.023 m) on the floor under the 0.27 m trunk.

    Args:
        foot_position_sigma: denominator [m^2], 0.02 in the paper.
        foot_position_stride_speed: the planner's stance-foot speed [m/s]
            (0.93 measured on the cloned planner), or None for the paper's p_d.
        foot_position_width: the target distance between left and right feet
            [m], or None for the planner's.
        foot_position_lateral_scale: weight in [0, 1] of the lateral squared
            error (1: the paper's).
        foot_position_stride: with a stride speed, ``"forward"`` (v*_x) or
            ``"twist"`` (each foot's velocity under v*_x, v*_y, w*_z).
        foot_position_floor: the lowest target foot-centre height in the body
            frame [m], or None for the planner's heights.
        foot_position_stride_feedback: in [0, 1], the share of the trunk's
            velocity error (measured minus commanded twist) the stride is
            planned for; needs a stride speed.
        push_grace_s: for this long after a push [s] the term is 0, so a
            pushed robot may step off the planned path to catch itself (an
            extension; 0, the paper's, by default). It reads ``push_age``.
    """

    name = "foot_position"

    def __init__(
        self, *, foot_position_sigma: float = 0.02, foot_position_stride_speed: float | None = None,
        foot_position_width: float | None = None, foot_position_lateral_scale: float = 1.0,
        foot_position_stride: str = "forward", foot_position_floor: float | None = None,
        foot_position_stride_feedback: float = 0.0, push_grace_s: float = 0.0,
    ):
        reads = [keys.FOOT_POS_B, keys.FOOT_POS_DES_B]
        if foot_position_stride_speed is not None:
            reads.append(keys.COMMANDS)
        self.feedback = check_number(self._owner(), "foot_position_stride_feedback",
                                     foot_position_stride_feedback)
        if not 0.0 <= self.feedback <= 1.0:
            raise ValueError(f"{self._owner()}: foot_position_stride_feedback must be in [0, 1], "
                             f"got {foot_position_stride_feedback!r}")
        if self.feedback > 0.0:
            if foot_position_stride_speed is None:
                raise ValueError(f"{self._owner()}: foot_position_stride_feedback="
                                 f"{foot_position_stride_feedback!r} scales the stride, which needs "
                                 "foot_position_stride_speed (null: the planner's stride, unscaled)")
            reads += [keys.BASE_LIN_VEL, keys.BASE_ANG_VEL]
        self.grace = _grace(self, push_grace_s, reads)
        super().__init__(reads=reads)
        self.sigma = check_number(
            self._owner(), "foot_position_sigma", foot_position_sigma, positive=True
        )
        self.stride_speed = (
            None
            if foot_position_stride_speed is None
            else check_number(
                self._owner(), "foot_position_stride_speed", foot_position_stride_speed, positive=True
            )
        )
        self.width = (
            None
            if foot_position_width is None
            else check_number(self._owner(), "foot_position_width", foot_position_width, positive=True)
        )
        self.lateral_scale = check_number(
            self._owner(), "foot_position_lateral_scale", foot_position_lateral_scale
        )
        if not 0.0 <= self.lateral_scale <= 1.0:
            raise ValueError(
                f"{self._owner()}: foot_position_lateral_scale must be in [0, 1], got {foot_position_lateral_scale!r}"
            )
        self.floor = (
            None
            if foot_position_floor is None
            else check_number(self._owner(), "foot_position_floor", foot_position_floor)
        )
        if self.floor is not None and self.floor >= 0.0:
            raise ValueError(f"{self._owner()}: foot_position_floor is a height below the trunk [m], "
                             f"negative; got {foot_position_floor!r}")
        strides = {"forward": F.scale_stride, "twist": F.twist_stride}
        if foot_position_stride not in strides:
            raise ValueError(f"{self._owner()}: foot_position_stride={foot_position_stride!r}; valid choices: "
                             f"{sorted(strides)}")
        self._scale_stride = strides[foot_position_stride]
        self._hip_x = hip_positions()[:, 0]  # stride centres (4,) [m], built once, not per step
        self._side = torch.tensor(LEG_SIGN_Y)  # (4,) right -1, left +1

    def compute(
        self, foot_pos_b: Tensor, foot_pos_des_b: Tensor, commands: Tensor | None = None,
        push_age: Tensor | None = None, base_lin_vel: Tensor | None = None, base_ang_vel: Tensor | None = None,
    ) -> Tensor:
        if self.width is not None:  # first: a twist stride moves the feet sideways of their stance
            foot_pos_des_b = F.set_stance_width(foot_pos_des_b, self._side.to(foot_pos_des_b), self.width)
        if self.stride_speed is not None:
            if commands is None:
                raise ValueError("foot_position: commands are required when foot_position_stride_speed is set")
            centre = self._hip_x.to(foot_pos_des_b)  # no copy when dtype and device already match
            if self.feedback > 0.0:
                commands = F.feedback_twist(commands, base_lin_vel, base_ang_vel, self.feedback)
            foot_pos_des_b = self._scale_stride(foot_pos_des_b, commands, centre, self.stride_speed)
        if self.floor is not None:
            foot_pos_des_b = F.floor_feet(foot_pos_des_b, self.floor)
        term = F.foot_position(foot_pos_b, foot_pos_des_b, self.sigma, self.lateral_scale)
        return term if push_age is None else F.push_grace(term, push_age, self.grace)
