"""Adjust the clip's foot trajectories to the Go1's geometry (SYNLOCO Sec. III-B; data/README.md).

Per frame and leg: keep the Laikago abduction angle; take the toe relative to
the thigh pivot in the abducted leg plane (forward, up), scale it by the ratio
of sagittal leg lengths (Go1 0.426 m / Laikago 0.5032 m = 0.8466) and rebuild
the foot from the Go1 hip position, abduction and lateral offset (+-0.08 m).
Raising every foot by ``foot_raise`` (default 6.4 cm) lowers the body so the
mean pose, about (0, 0.92, -1.81), is near the Go1 home pose (0, 0.9, -1.8);
without it the mean is about (0, 0.72, -1.41) (straighter legs). Output: foot
centres relative to the Go1 trunk origin, trunk frame, (F, 4, 3) [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from synloco.modules import kinematics as go1
from synloco.motion import laikago

GO1_SAGITTAL_LEG_LENGTH = go1.THIGH_LENGTH + go1.CALF_LENGTH  # [m]
DEFAULT_LEG_SCALE = GO1_SAGITTAL_LEG_LENGTH / laikago.SAGITTAL_LEG_LENGTH  # 0.8466


@dataclass(frozen=True)
class RetargetConfig:
    leg_scale: float = DEFAULT_LEG_SCALE  # toe-to-thigh-pivot scale in the leg plane
    foot_raise: float = 0.064  # added to every foot height, i.e. the body is lowered [m]

    def __post_init__(self):
        if not self.leg_scale > 0:
            raise ValueError(f"leg_scale must be positive, got {self.leg_scale}")


def go1_abduction(joints: torch.Tensor) -> torch.Tensor:
    """Go1 hip angles (..., 4) equal to the clip's abduction (Go1 hip axis is +x for every leg) [rad]."""
    hip = joints.reshape(*joints.shape[:-1], 4, 3)[..., 0]
    return hip * torch.tensor(laikago.HIP_AXIS_SIGN, dtype=joints.dtype, device=joints.device)


def go1_feet(joints: torch.Tensor, cfg: RetargetConfig = RetargetConfig()) -> torch.Tensor:
    """Go1 foot centres (..., 4, 3) for Laikago URDF joints (..., 12), trunk frame [m]."""
    sagittal = laikago.urdf_to_body(laikago.thigh_to_toe(joints))  # (fwd, lateral, up) in the hip frame
    fwd, up = cfg.leg_scale * sagittal[..., 0], cfg.leg_scale * sagittal[..., 2]
    lateral = torch.tensor([s * go1.THIGH_Y for s in go1.LEG_SIGN_Y], dtype=joints.dtype, device=joints.device)
    hip = go1_abduction(joints)
    c, s = torch.cos(hip), torch.sin(hip)
    leg = torch.stack((fwd, c * lateral - s * up, s * lateral + c * up), dim=-1)  # Rx(hip) (fwd, lateral, up)
    feet = go1.hip_positions(joints.dtype, joints.device) + leg
    return feet + torch.tensor([0.0, 0.0, cfg.foot_raise], dtype=joints.dtype, device=joints.device)
