"""The SYNLOCO reward terms as plain tensor functions.

SYNLOCO Table I (reward functions). Each function takes the tensors the env
writes (see :mod:`synloco.keys`) with any leading batch shape ``*B`` and
returns the *unweighted* term with shape ``(*B, 1)``. No TensorDict, no state:
the transforms in :mod:`synloco.rewards.terms` only read keys and call these.

The ``sigma`` arguments are the denominators of the exponentials as written
in the paper (``exp(-err^2 / sigma)``), in the squared unit of the error.

Examples:
    >>> import torch
    >>> from synloco.rewards import functional as F
    >>> commands = torch.tensor([[1.0, 0.0, 0.0]])  # v*_x [m/s], v*_y [m/s], w*_z [rad/s]
    >>> base_lin_vel = torch.tensor([[0.5, 0.0, 0.0]])  # [m/s]
    >>> F.tracking_lin_vel(commands, base_lin_vel, sigma=0.25)  # exp(-0.25 / 0.25)
    tensor([[0.3679]])
"""

from __future__ import annotations

import torch
from torch import Tensor


def _sum_sq(x: Tensor) -> Tensor:
    """Sum of squares over the last dimension, kept as a trailing singleton."""
    return torch.sum(torch.square(x), dim=-1, keepdim=True)


def tracking_lin_vel(commands: Tensor, base_lin_vel: Tensor, sigma: float = 0.25) -> Tensor:
    """exp(-||v*_xy - v_xy||^2 / sigma); velocities in the body frame [m/s], sigma [m^2/s^2]."""
    return torch.exp(-_sum_sq(commands[..., :2] - base_lin_vel[..., :2]) / sigma)


def tracking_ang_vel(commands: Tensor, base_ang_vel: Tensor, sigma: float = 0.25) -> Tensor:
    """exp(-(w*_z - w_z)^2 / sigma); yaw rates [rad/s], sigma [rad^2/s^2]."""
    return torch.exp(-torch.square(commands[..., 2:3] - base_ang_vel[..., 2:3]) / sigma)


def lin_vel_z(base_lin_vel: Tensor) -> Tensor:
    """v_z^2 [m^2/s^2], vertical trunk velocity in the body frame."""
    return torch.square(base_lin_vel[..., 2:3])


def ang_vel_xy(base_ang_vel: Tensor) -> Tensor:
    """||w_xy||^2 [rad^2/s^2], roll and pitch rates of the trunk."""
    return _sum_sq(base_ang_vel[..., :2])


def orientation(projected_gravity: Tensor) -> Tensor:
    """g_x^2 + g_y^2 of the unit gravity vector in the body frame (0 when level)."""
    return _sum_sq(projected_gravity[..., :2])


def base_height(height: Tensor, target: float, sigma: float = 8.1e-4) -> Tensor:
    """1 - exp(-(h - h*)^2 / sigma); h, h* [m], sigma [m^2]. 0 at the target height."""
    return 1.0 - torch.exp(-torch.square(height - target) / sigma)


def joint_acc(joint_acc: Tensor) -> Tensor:
    """||qddot||^2 [rad^2/s^4], with qddot the finite difference the env writes."""
    return _sum_sq(joint_acc)


def action_rate(last_action: Tensor, prev_action: Tensor) -> Tensor:
    """||a_{t-1} - a_t||^2 of the policy actions (dimensionless policy outputs)."""
    return _sum_sq(prev_action - last_action)


def self_collision(foot_collisions: Tensor) -> Tensor:
    """Number of foot-foot contacts, as float32 (the env writes shape (*B, 1))."""
    return foot_collisions.to(torch.float32)


def termination(terminated: Tensor) -> Tensor:
    """1 where the episode ended by a fall (or a blow-up), 0 otherwise, as float32."""
    return terminated.to(torch.float32)


def swing_contact(
    contact: Tensor,
    foot_pos_des: Tensor,
    swing_z: Tensor,
    commands: Tensor | None = None,
    min_command: float | None = 0.1,
) -> Tensor:
    """Number of feet on the ground while their planned path is high: sum over f of
    contact_f * [z_des,f > swing_z,f], optionally gated on the command.

    Args:
        contact: (*B, F) bool, the foot touches the ground.
        foot_pos_des: (*B, F, 3) the planned foot positions, body frame [m].
        swing_z: (F,) body-frame height above which a foot's plan is in swing [m].
        commands: (*B, 3); with ``min_command``, 0 where ||v*_xy|| <= min_command.
    """
    in_swing = foot_pos_des[..., 2] > swing_z.to(foot_pos_des.dtype)
    value = torch.sum((contact & in_swing).to(torch.float32), dim=-1, keepdim=True)
    return command_gate(value, commands, min_command, "swing_contact")


def command_gate(value: Tensor, commands: Tensor | None, min_command: float | None, owner: str) -> Tensor:
    """``value`` (*B, 1), 0 where ||v*_xy|| <= ``min_command`` (legged_gym's gate); unchanged when it is None."""
    if min_command is None:
        return value
    if commands is None:
        raise ValueError(f"{owner}: commands are required when min_command is not None")
    moving = torch.linalg.vector_norm(commands[..., :2], dim=-1, keepdim=True) > min_command
    return value * moving.to(value.dtype)


def feet_air_time(
    air_time: Tensor,
    first_contact: Tensor,
    commands: Tensor | None = None,
    target: float = 0.5,
    min_command: float | None = 0.1,
) -> Tensor:
    """Sum over feet of (t_air - target) at touchdown, optionally gated on the command.

    Args:
        air_time: (*B, F) [s] per foot; at a touchdown step, the duration of
            the swing that just ended.
        first_contact: (*B, F) bool, the foot touches down at this step. Feet
            that do not touch down contribute 0.
        commands: (*B, 3) v*_x, v*_y [m/s], w*_z [rad/s]; needed only when
            ``min_command`` is not None.
        target: air time [s] above which a swing is rewarded, below which it
            is penalised.
        min_command: gate [m/s]: the term is 0 where ||v*_xy|| <= min_command
            (legged_gym's rule, which uses 0.1). None disables the gate (the
            paper's formula taken literally).
    """
    swing = (air_time - target) * first_contact.to(air_time.dtype)
    return command_gate(torch.sum(swing, dim=-1, keepdim=True), commands, min_command, "feet_air_time")


def scale_stride(foot_pos_des: Tensor, commands: Tensor, centre_x: Tensor, stride_speed: float) -> Tensor:
    """The desired feet with their forward offset from ``centre_x`` scaled by v*_x / ``stride_speed``.

    ``foot_pos_des`` (*B, F, 3) [m], ``commands`` (*B, 3), ``centre_x`` (F,) [m],
    ``stride_speed`` [m/s]: the trunk speed at which a planted foot follows the
    unscaled stride. Height and lateral position are kept; a negative command
    mirrors the stride (the planned stance then sweeps forward: walking backward).
    """
    scale = commands[..., 0:1] / stride_speed  # (*B, 1), broadcast over the feet
    x = centre_x + scale * (foot_pos_des[..., 0] - centre_x)
    return torch.cat([x.unsqueeze(-1), foot_pos_des[..., 1:]], dim=-1)


def twist_stride(foot_pos_des: Tensor, commands: Tensor, centre_x: Tensor, stride_speed: float) -> Tensor:
    """The desired feet with the stride each foot takes under the commanded twist (v*_x, v*_y, w*_z).

    A planted foot at body-frame (x, y) sweeps back against the trunk's velocity there,
    ``u = (v*_x - w*_z y, v*_y + w*_z x)``: turning, the outer feet stride longer than the inner
    ones, and every foot sweeps sideways. The planner's forward stride (the forward offset
    ``s`` from ``centre_x``, planned for ``stride_speed`` [m/s] straight ahead) becomes
    ``s u_x / stride_speed`` forward and ``s u_y / stride_speed`` sideways of the target's own
    lateral position; x and y are the foot's centre ``centre_x`` and target lateral position.
    With w*_z = v*_y = 0 it is :func:`scale_stride`. Shapes as in :func:`scale_stride`.
    """
    s = foot_pos_des[..., 0] - centre_x  # (*B, F) the planned stride
    y = foot_pos_des[..., 1]
    vx, vy, wz = commands[..., 0:1], commands[..., 1:2], commands[..., 2:3]
    u_x = vx - wz * y
    u_y = vy + wz * centre_x
    return torch.stack([centre_x + s * u_x / stride_speed, y + s * u_y / stride_speed, foot_pos_des[..., 2]], dim=-1)


def feedback_twist(commands: Tensor, base_lin_vel: Tensor, base_ang_vel: Tensor, feedback: float) -> Tensor:
    """The twist (v_x, v_y, w_z) a foot target's stride is planned for: ``commands`` (*B, 3) plus
    ``feedback`` times the trunk's deviation from them (``base_lin_vel``, ``base_ang_vel`` (*B, 3), body
    frame). 0 is the command, 1 the trunk's own motion: a pushed trunk then gets the longer (braking)
    stride its speed needs, as in Raibert's foot placement."""
    measured = torch.cat([base_lin_vel[..., 0:2], base_ang_vel[..., 2:3]], dim=-1)
    return commands + feedback * (measured - commands)


def foot_world_velocity(
    foot_pos_b: Tensor, foot_vel_rel_b: Tensor, base_lin_vel: Tensor, base_ang_vel: Tensor
) -> Tensor:
    """Each foot's velocity in the world, expressed in the body frame, (*B, F, 3) [m/s].

    v + w x p + dp/dt: the trunk's velocity ``base_lin_vel`` (*B, 3) and yaw/roll/pitch rate
    ``base_ang_vel`` (*B, 3), both in the body frame, the foot's position ``foot_pos_b``
    (*B, F, 3) [m] and its velocity relative to the trunk ``foot_vel_rel_b`` (*B, F, 3)
    (J(q) qdot, :func:`synloco.modules.kinematics.foot_velocities`). A planted foot that does
    not slip has 0.
    """
    w = base_ang_vel[..., None, :].expand_as(foot_pos_b)
    return base_lin_vel[..., None, :] + torch.linalg.cross(w, foot_pos_b, dim=-1) + foot_vel_rel_b


def foot_heights(foot_pos_b: Tensor, projected_gravity: Tensor, base_height: Tensor, foot_radius: float) -> Tensor:
    """Each foot sole's height above the ground under the trunk, (*B, F) [m]: 0 on flat ground.

    The trunk's height ``base_height`` (*B, 1) plus the foot centre's world-vertical offset from
    the trunk, -g . p (``projected_gravity`` (*B, 3) is the unit gravity in the body frame),
    less ``foot_radius``. On a slope the ground under a foot lies higher or lower than under
    the trunk by the slope times their horizontal distance (3.4 cm at 10 deg and 0.19 m).
    """
    down = -torch.sum(projected_gravity[..., None, :] * foot_pos_b, dim=-1)
    return base_height + down - foot_radius


def horizontal_speed(vel_b: Tensor, projected_gravity: Tensor) -> Tensor:
    """The norm of the world-horizontal part of body-frame vectors ``vel_b`` (*B, F, 3), (*B, F)."""
    g = projected_gravity[..., None, :]
    horizontal = vel_b - torch.sum(vel_b * g, dim=-1, keepdim=True) * g
    return torch.linalg.vector_norm(horizontal, dim=-1)


def feet_clearance(heights: Tensor, speeds: Tensor, target: float) -> Tensor:
    """sum over f of |h_f - target| sqrt(|v_xy,f|): a foot that moves over the ground away from the
    swing height ``target`` [m]; ``heights`` and world-horizontal ``speeds`` (*B, F) [m], [m/s].

    A planted foot (speed 0) costs nothing wherever it is; a foot dragged or slid at the
    floor pays the full target height times the root of its speed.
    """
    return torch.sum(torch.abs(heights - target) * torch.sqrt(speeds), dim=-1, keepdim=True)


def floor_feet(foot_pos_des: Tensor, floor_z: float) -> Tensor:
    """The desired feet with every height below ``floor_z`` raised to it.

    ``foot_pos_des`` (*B, F, 3) [m] in the body frame, ``floor_z`` [m] (negative): the
    height of a foot centre standing on flat ground under a level trunk. Targets
    under it cannot be reached there; forward and lateral positions are kept.
    """
    z = torch.clamp_min(foot_pos_des[..., 2], floor_z)
    return torch.stack([foot_pos_des[..., 0], foot_pos_des[..., 1], z], dim=-1)


def set_stance_width(foot_pos_des: Tensor, side: Tensor, width: float) -> Tensor:
    """The desired feet with their lateral position set to ``side * width / 2``.

    ``foot_pos_des`` (*B, F, 3) [m], ``side`` (F,) -1 for a right foot and +1 for
    a left one, ``width`` [m]: the distance between the left and right feet.
    Forward and vertical positions are kept.
    """
    y = (0.5 * width * side).expand(foot_pos_des.shape[:-1])
    return torch.stack([foot_pos_des[..., 0], y, foot_pos_des[..., 2]], dim=-1)


def push_grace(term: Tensor, push_age: Tensor, grace_s: float) -> Tensor:
    """``term`` where the latest push lies at least ``grace_s`` back (``push_age`` (*B, 1) [s]), else 0."""
    return torch.where(push_age >= grace_s, term, torch.zeros_like(term))


def foot_position(
    foot_pos: Tensor, foot_pos_des: Tensor, sigma: float = 0.02, lateral_scale: float = 1.0
) -> Tensor:
    """Sum over feet of exp(-||p_f - p_d||^2 / sigma); positions (*B, F, 3) [m], sigma [m^2].

    ``lateral_scale`` weighs the lateral (y) part of the squared distance: 1 is
    the paper's isotropic distance, 0 leaves a foot free to step sideways.
    """
    sq_err = torch.square(foot_pos - foot_pos_des)
    if lateral_scale != 1.0:
        sq_err = torch.stack([sq_err[..., 0], lateral_scale * sq_err[..., 1], sq_err[..., 2]], dim=-1)
    sq_dist = torch.sum(sq_err, dim=-1)
    return torch.sum(torch.exp(-sq_dist / sigma), dim=-1, keepdim=True)
