"""Laikago (``laikago_toes.urdf``) kinematics for reading the dog clips (SYNLOCO Sec. III-B).

The clips are retargeted onto the Laikago, whose URDF base frame is rotated:
URDF (x, y, z) = (left, up, forward), so body (x fwd, y left, z up) =
(z_u, x_u, y_u). The root quaternion includes that rotation (INIT_ROT, about
(0.5, 0.5, 0.5, 0.5)), and the root position is the chassis centre of mass,
``p_world = root + R(q) (p_urdf - CHASSIS_COM)`` (data/README.md). All
positions are in metres, angles in radians, legs FR, FL, RR, RL.
"""

from __future__ import annotations

import torch

# chassis -> hip joint origins (URDF coordinates) [m]
HIP_ORIGINS = (
    (-0.0817145, 0.0, 0.242889),
    (0.0817145, 0.0, 0.242889),
    (-0.0817145, 0.0, -0.194401),
    (0.0817145, 0.0, -0.194401),
)
HIP_AXIS_SIGN = (-1.0, 1.0, -1.0, 1.0)  # hip axes (0, 0, -+1): right legs -z_u, left +z_u
UPPER_RIGHT, UPPER_LEFT = (-0.053565, 0.0, 0.0), (0.055855, 0.0, 0.0)  # hip -> upper leg [m]
UPPER_ORIGINS = (UPPER_RIGHT, UPPER_LEFT, UPPER_RIGHT, UPPER_LEFT)
LOWER_RIGHT, LOWER_LEFT = (0.02069, -0.20833, -0.1422), (-0.02069, -0.20833, -0.1422)  # upper -> lower leg [m]
LOWER_ORIGINS = (LOWER_RIGHT, LOWER_LEFT, LOWER_RIGHT, LOWER_LEFT)
TOE_OFFSET = (0.0, -0.25, -0.022)  # lower leg -> toe (fixed) [m]
CHASSIS_COM = (0.0, 0.03, 0.043794)  # chassis inertial origin (URDF coordinates) [m]
INIT_ROT_XYZW = (0.5, 0.5, 0.5, 0.5)  # URDF base rotation included in the clip quaternions
SAGITTAL_LEG_LENGTH = 0.5032  # upper + lower leg, thigh pivot to toe when straight [m]


def _t(values, like: torch.Tensor) -> torch.Tensor:
    return torch.tensor(values, dtype=like.dtype, device=like.device)


def urdf_to_body(v: torch.Tensor) -> torch.Tensor:
    """URDF axes (left, up, forward) -> body axes (forward, left, up)."""
    return v[..., [2, 0, 1]]


def quat_xyzw_to_matrix(q: torch.Tensor) -> torch.Tensor:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) in (x, y, z, w) order."""
    x, y, z, w = q.unbind(-1)
    return torch.stack(
        (
            torch.stack((1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)), -1),
            torch.stack((2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)), -1),
            torch.stack((2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)), -1),
        ),
        -2,
    )


def _rot_x(angle: torch.Tensor) -> torch.Tensor:
    c, s = torch.cos(angle), torch.sin(angle)
    one, zero = torch.ones_like(angle), torch.zeros_like(angle)
    rows = (torch.stack((one, zero, zero), -1), torch.stack((zero, c, -s), -1), torch.stack((zero, s, c), -1))
    return torch.stack(rows, -2)


def _rot_z(angle: torch.Tensor) -> torch.Tensor:
    c, s = torch.cos(angle), torch.sin(angle)
    one, zero = torch.ones_like(angle), torch.zeros_like(angle)
    rows = (torch.stack((c, -s, zero), -1), torch.stack((s, c, zero), -1), torch.stack((zero, zero, one), -1))
    return torch.stack(rows, -2)


def abduction_rotation(joints: torch.Tensor) -> torch.Tensor:
    """Rotation of each hip joint, (..., 4, 3, 3), URDF coordinates."""
    hip = joints.reshape(*joints.shape[:-1], 4, 3)[..., 0]
    return _rot_z(hip * _t(HIP_AXIS_SIGN, joints))


def thigh_to_toe(joints: torch.Tensor) -> torch.Tensor:
    """Upper-leg joint -> toe vector in the hip's (abducted) frame, (..., 4, 3), URDF coordinates."""
    q = joints.reshape(*joints.shape[:-1], 4, 3)
    toe = _t(TOE_OFFSET, joints).expand(q.shape)
    lower = _t(LOWER_ORIGINS, joints) + (_rot_x(q[..., 2]) @ toe.unsqueeze(-1)).squeeze(-1)
    return (_rot_x(q[..., 1]) @ lower.unsqueeze(-1)).squeeze(-1)


def toe_positions_urdf(joints: torch.Tensor) -> torch.Tensor:
    """Toes relative to the chassis (URDF origin), URDF coordinates, (..., 4, 3) [m]."""
    leg = _t(UPPER_ORIGINS, joints) + thigh_to_toe(joints)
    return _t(HIP_ORIGINS, joints) + (abduction_rotation(joints) @ leg.unsqueeze(-1)).squeeze(-1)


def toe_positions_body(joints: torch.Tensor) -> torch.Tensor:
    """Toes relative to the root (chassis centre of mass), body axes, (..., 4, 3) [m].

    ``R_body^T (p_world - root) = INIT_ROT (p_urdf - COM)``, and INIT_ROT is the
    axis permutation ``urdf_to_body``, so no quaternion is needed.
    """
    return urdf_to_body(toe_positions_urdf(joints) - _t(CHASSIS_COM, joints))


def body_rotation(quat_xyzw: torch.Tensor) -> torch.Tensor:
    """Body orientation ``q * INIT_ROT^-1`` as matrices (..., 3, 3) (body axes -> world)."""
    init = quat_xyzw_to_matrix(_t(INIT_ROT_XYZW, quat_xyzw))
    return quat_xyzw_to_matrix(quat_xyzw) @ init.transpose(-1, -2)


def toe_positions_world(root_pos: torch.Tensor, quat_xyzw: torch.Tensor, joints: torch.Tensor) -> torch.Tensor:
    """Toes in the world frame, ``root + R(q) (p_urdf - COM)``, (..., 4, 3) [m]."""
    local = toe_positions_urdf(joints) - _t(CHASSIS_COM, joints)
    rot = quat_xyzw_to_matrix(quat_xyzw).unsqueeze(-3)
    return root_pos.unsqueeze(-2) + (rot @ local.unsqueeze(-1)).squeeze(-1)
