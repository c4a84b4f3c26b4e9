"""Unitree Go1 leg kinematics in torch, batched and differentiable (SYNLOCO Sec. III-B).

Behaviour cloning compares forward kinematics of the planner's joints with
the demonstration's foot trajectories; the foot-end reward compares FK of
``q_cpg`` with the actual feet (docs/paper_readings.md Sec. 5). Geometry of MuJoCo Menagerie's
``go1.xml``: trunk -> hip joint at (+-0.1881, +-0.04675, 0), hip axis x;
hip -> thigh joint at (0, +-0.08, 0) (left +), thigh axis y; thigh -> calf
joint at (0, 0, -0.213), calf axis y; foot centre at (0, 0, -0.213) in the calf
frame. Positions are of the foot-sphere centre relative to the trunk frame
origin, in the trunk frame (x forward, y left, z up) [m]. Joints are ordered
FR, FL, RR, RL x (hip, thigh, calf) [rad].
"""

from __future__ import annotations

import numpy as np
import torch

LEGS = ("FR", "FL", "RR", "RL")
HIP_X = 0.1881  # trunk -> hip joint, forward [m]
HIP_Y = 0.04675  # trunk -> hip joint, lateral [m]
THIGH_Y = 0.08  # hip -> thigh joint, lateral [m]
THIGH_LENGTH = 0.213  # thigh joint -> calf joint [m]
CALF_LENGTH = 0.213  # calf joint -> foot centre [m]
FOOT_RADIUS = 0.023  # the foot sphere [m]: its centre stands this high on flat ground
LEG_SIGN_X = (1.0, 1.0, -1.0, -1.0)  # front +, rear -
LEG_SIGN_Y = (-1.0, 1.0, -1.0, 1.0)  # right -, left +

JOINT_LOWER = (-0.863, -0.686, -2.818) * 4  # Menagerie ranges, (hip, thigh, calf) per leg [rad]
JOINT_UPPER = (0.863, 4.501, -0.888) * 4  # [rad]
HOME_POSE = (0.0, 0.9, -1.8) * 4  # Menagerie keyframe "home" [rad]
MIRROR_LEGS = (1, 0, 3, 2)  # each leg's mirror image in the trunk's sagittal plane: FR <-> FL, RR <-> RL


# hip joint positions (4, 3) and hip -> thigh lateral offsets (4,) [m], as lists and float64 arrays
_HIPS = [[sx * HIP_X, sy * HIP_Y, 0.0] for sx, sy in zip(LEG_SIGN_X, LEG_SIGN_Y)]
_LATERAL = [sy * THIGH_Y for sy in LEG_SIGN_Y]
_HIPS_NP, _LATERAL_NP = np.array(_HIPS), np.array(_LATERAL)


def mirror_matrix(dtype=torch.float32) -> torch.Tensor:
    """(12, 12) joints of the pose mirrored in the trunk's sagittal plane: ``q_mirror = M @ q``.

    Each leg takes its mirror leg's angles (FR <-> FL, RR <-> RL), the hip (abduction, axis x)
    with its sign flipped, since the mirror image of a rotation about x turns the other way;
    the thigh and calf (axis y) are unchanged. ``M @ M`` is the identity.
    """
    m = torch.zeros(12, 12, dtype=dtype)
    for leg, other in enumerate(MIRROR_LEGS):
        for j, sign in enumerate((-1.0, 1.0, 1.0)):
            m[3 * leg + j, 3 * other + j] = sign
    return m


def hip_positions(dtype=torch.float32, device=None) -> torch.Tensor:
    """Hip (abduction) joint positions in the trunk frame, (4, 3) [m]."""
    return torch.tensor(_HIPS, dtype=dtype, device=device)


def _lateral(like: torch.Tensor) -> torch.Tensor:
    """Hip -> thigh lateral offset per leg, shape (4,) [m]."""
    return torch.tensor(_LATERAL, dtype=like.dtype, device=like.device)


def foot_positions(q):
    """Forward kinematics: joints (..., 12) -> foot centres (..., 4, 3) in the trunk frame [m].

    ``q`` is a torch tensor (differentiable, for behaviour cloning) or a numpy
    array (float64, what the env's task computes each step for the foot-end
    reward's target); the same lines serve both.
    """
    if q.shape[-1] != 12:
        raise ValueError(f"expected 12 joint angles in the last dim, got shape {tuple(q.shape)}")
    if isinstance(q, torch.Tensor):
        xp, hips, d = torch, hip_positions(q.dtype, q.device), _lateral(q)
    else:
        xp, hips, d = np, _HIPS_NP, _LATERAL_NP
    q = q.reshape(*q.shape[:-1], 4, 3)
    hip, thigh, calf = q[..., 0], q[..., 1], q[..., 2]
    # sagittal plane of the leg (thigh frame): Ry(thigh) [(0,0,-l1) + Ry(calf) (0,0,-l2)]
    x = -THIGH_LENGTH * xp.sin(thigh) - CALF_LENGTH * xp.sin(thigh + calf)
    z = -THIGH_LENGTH * xp.cos(thigh) - CALF_LENGTH * xp.cos(thigh + calf)
    c, s = xp.cos(hip), xp.sin(hip)
    foot = xp.stack((x, c * d - s * z, s * d + c * z), axis=-1)  # Rx(hip) (x, d, z)
    return foot + hips


def foot_velocities(q, qd, eps: float = 1.0e-5):
    """Foot velocities relative to the trunk, in the trunk frame: J(q) qd, (..., 4, 3) [m/s].

    A central difference of :func:`foot_positions` along ``qd`` (error O(eps^2)), numpy or torch.
    """
    return (foot_positions(q + eps * qd) - foot_positions(q - eps * qd)) / (2.0 * eps)


def leg_odometry(q, qd, ang_vel, contact):
    """Trunk velocity in the trunk frame from the legs, assuming planted feet do not slip, (..., 3) [m/s].

    A foot at p (trunk frame) that is still in the world moves in the trunk frame at
    dp/dt = -v - w x p, so each stance foot gives v = -(J(q) qd + w x p); this averages them
    over the feet in ``contact`` (..., 4) and is 0 with no foot down. It needs only what the
    robot measures (encoders, gyro, foot contacts): the classic legged-odometry estimate, not
    the simulator's truth. ``ang_vel`` (..., 3) [rad/s].
    """
    xp = torch if isinstance(q, torch.Tensor) else np
    p = foot_positions(q)
    w = ang_vel[..., None, :]
    w_cross_p = xp.stack((w[..., 1] * p[..., 2] - w[..., 2] * p[..., 1],
                          w[..., 2] * p[..., 0] - w[..., 0] * p[..., 2],
                          w[..., 0] * p[..., 1] - w[..., 1] * p[..., 0]), -1)
    per_foot = -(foot_velocities(q, qd) + w_cross_p)
    m = contact[..., None] * 1.0
    return (per_foot * m).sum(-2) / xp.clip(m.sum(-2), 1.0, None)


def _cos_calf(x: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
    """cos(calf) that puts the foot at (x, z) of the abducted leg plane (|.| > 1: out of reach)."""
    return (x**2 + z**2 - THIGH_LENGTH**2 - CALF_LENGTH**2) / (2 * THIGH_LENGTH * CALF_LENGTH)


def unreachable(feet: torch.Tensor, item: str = "sample") -> str | None:
    """Why the first unreachable foot of ``feet`` (..., 4, 3) cannot be reached, or None if all can.

    The message names the ``item`` (the flattened index over the leading dims) and the leg.
    """
    if feet.shape[-2:] != (4, 3):
        raise ValueError(f"expected feet of shape (..., 4, 3), got {tuple(feet.shape)}")
    v = (feet - hip_positions(feet.dtype, feet.device)).reshape(-1, 4, 3)
    radial = (v[..., 1] ** 2 + v[..., 2] ** 2).sqrt()  # distance from the hip's x axis [m]
    inside = ~(radial > THIGH_Y)  # also NaN
    if inside.any():
        i, leg = (int(k) for k in torch.nonzero(inside)[0])
        return (f"{item} {i}, leg {LEGS[leg]}: foot out of the leg's reach, {float(radial[i, leg]):.3f} m from "
                f"the hip's axis, inside the {THIGH_Y} m lateral offset of the thigh joint")
    z = -(radial**2 - THIGH_Y**2).sqrt()
    reach = (v[..., 0] ** 2 + z**2).sqrt()  # thigh joint -> foot in the leg plane [m]
    beyond = _cos_calf(v[..., 0], z).abs() > 1
    if beyond.any():
        i, leg = (int(k) for k in torch.nonzero(beyond)[0])
        return (f"{item} {i}, leg {LEGS[leg]}: foot out of the leg's reach, {float(reach[i, leg]):.3f} m from the "
                f"thigh joint (the leg spans {abs(THIGH_LENGTH - CALF_LENGTH):g} to {THIGH_LENGTH + CALF_LENGTH:g} m)")
    return None


def inverse_kinematics(feet: torch.Tensor) -> torch.Tensor:
    """Analytic inverse of ``foot_positions``: feet (..., 4, 3) -> joints (..., 12) [rad].

    Picks the branch with the foot below the thigh joint in the abducted leg
    plane and the knee bent backwards (calf < 0), as the Go1 stands. Raises ``ValueError`` for
    unreachable positions.
    """
    problem = unreachable(feet)
    if problem is not None:
        raise ValueError(problem)
    v = feet - hip_positions(feet.dtype, feet.device)
    d = _lateral(feet)
    z = -torch.sqrt(v[..., 1] ** 2 + v[..., 2] ** 2 - d**2)  # foot height in the abducted leg plane
    hip = torch.atan2(v[..., 2], v[..., 1]) - torch.atan2(z, d)
    hip = torch.remainder(hip + torch.pi, 2 * torch.pi) - torch.pi
    x = v[..., 0]
    calf = -torch.acos(_cos_calf(x, z))
    thigh = torch.atan2(-x, -z) - torch.atan2(CALF_LENGTH * torch.sin(calf), THIGH_LENGTH + CALF_LENGTH * torch.cos(calf))
    return torch.stack((hip, thigh, calf), dim=-1).flatten(-2)


def joint_limits(dtype=torch.float32, device=None) -> tuple[torch.Tensor, torch.Tensor]:
    """Go1 joint ranges (lower, upper), each (12,) [rad]."""
    return (torch.tensor(JOINT_LOWER, dtype=dtype, device=device), torch.tensor(JOINT_UPPER, dtype=dtype, device=device))
