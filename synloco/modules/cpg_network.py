"""The gait planner's three layers as one plain module (SYNLOCO Sec. III-A, Fig. 2).

CPG layer (SO(2) oscillator) -> RBF layer (H kernels on the limit cycle) ->
motor layer (``Linear(H, 12)``, no activation, no bias): baseline joint
positions, legs FR, FL, RR, RL x (hip, thigh, calf) [rad]. The motor layer
has no bias because the kernels tile the whole cycle, so a constant pose is
already a weighted sum of them; its weights are fitted by behaviour cloning
(``synloco.bc``) and start at zero.

:meth:`CPGNetwork.symmetrise` (``planner.symmetric``) replaces the cloned motor weights by their
left-right symmetric part.

``joint_offset`` (12,) is added to the motor layer's output. It is zero unless
:meth:`CPGNetwork.set_stance_width` or :meth:`CPGNetwork.set_hip_mean` sets it,
and it is a non-persistent buffer: it comes from the config
(``planner.stance_width``, ``planner.hip_mean``), never from a checkpoint, so
the cloned motor weights that checkpoints carry stay the clone's.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from synloco.modules import kinematics
from synloco.modules.cpg_config import CPGConfig
from synloco.modules.oscillator import SO2Oscillator, limit_cycle
from synloco.modules.rbf import RBFLayer, cycle_centres


class CPGNetwork(nn.Module):
    """Oscillator + RBF + motor layer, batched over any leading dims.

    ``forward(o)`` maps states (..., 2) to joints (..., num_joints);
    ``step(o)`` advances states by one update. Building it runs the
    oscillator to its limit cycle (a few ms) and raises ``ValueError`` when
    there is none (``alpha <= 1``).
    """

    def __init__(self, cfg: CPGConfig):
        super().__init__()
        self.cfg = cfg
        self.cycle = limit_cycle(float(cfg.alpha), cfg.resolve_phi())
        self.oscillator = SO2Oscillator(self.cycle.alpha, self.cycle.phi)
        self.rbf = RBFLayer(cycle_centres(self.cycle, cfg.num_rbf), cfg.rbf_sigma)
        self.motor = nn.Linear(cfg.num_rbf, cfg.num_joints, bias=False)
        nn.init.zeros_(self.motor.weight)
        self.register_buffer("init_state", torch.tensor(self.cycle.init_state.tolist(), dtype=torch.float32))
        self.register_buffer("joint_offset", torch.zeros(cfg.num_joints), persistent=False)

    @property
    def steps_per_cycle(self) -> float:
        """Measured period in oscillator updates."""
        return self.cycle.steps_per_cycle

    @property
    def period_s(self) -> float:
        """Measured period [s]."""
        return self.cycle.steps_per_cycle / self.cfg.update_rate_hz

    def step(self, o: torch.Tensor) -> torch.Tensor:
        return self.oscillator(o)

    def features(self, o: torch.Tensor) -> torch.Tensor:
        """RBF activations (..., H)."""
        return self.rbf(o)

    def forward(self, o: torch.Tensor) -> torch.Tensor:
        return self.motor(self.rbf(o)) + self.joint_offset

    @torch.no_grad()
    def cycle_joints(self, num_phases: int = 200) -> torch.Tensor:
        """The joints at ``num_phases`` evenly spaced phases of one cycle, (num_phases, num_joints) [rad]."""
        return self(self.cycle_states(np.linspace(0.0, 1.0, num_phases, endpoint=False)))

    def cycle_mean(self, num_phases: int = 200) -> torch.Tensor:
        """Each joint's mean over one cycle of the limit cycle, (num_joints,) [rad]."""
        return self.cycle_joints(num_phases).mean(0)

    @torch.no_grad()
    def symmetrise(self, tol: float = 1.0e-3) -> None:
        """Make the planned gait left-right symmetric: ``q(-o) = M q(o)``, M = ``kinematics.mirror_matrix()``.

        An extension, not in the paper. ``tanh(alpha R o)`` is odd in o, so ``-o`` is the state
        half a period on along the same limit cycle, and a symmetric trot's left legs play its right
        legs' mirror image half a cycle later. The clone's are not: its dog swings the left thighs
        6-10 % wider and holds the hips 0.15 / 0.22 rad (front) and 0.30 / 0.22 rad (rear) in, so
        the residual policy has to learn a constant correction against a turn (a robot trained on
        it drifts at about -0.05 rad/s when asked to walk straight). The new weights are
        ``(W + M W P) / 2``, P the permutation that moves every RBF centre by half the cycle
        (``phi(-o) = P phi(o)``); symmetrising twice changes nothing. They replace the motor
        weights, so checkpoints, exports and the foot-position reward's target all carry them.
        Raises ``ValueError`` unless the RBF centres come in opposite pairs (an even H) within ``tol``.
        """
        self._check_go1()
        centres = self.rbf.centres
        h = centres.shape[0]
        half = h // 2
        err = (centres + centres.roll(-half, 0)).abs().max().item() if h % 2 == 0 else float("inf")
        if err > tol:
            raise ValueError(f"planner.symmetric needs RBF centres in opposite pairs half a cycle apart (an even "
                             f"cpg.num_rbf); num_rbf={h}, largest mismatch {err:.2g} > {tol:g}")
        w = self.motor.weight
        mirror = kinematics.mirror_matrix(w.dtype).to(w.device)
        shift = torch.eye(h, dtype=w.dtype, device=w.device).roll(-half, 1)  # (P phi)_h = phi_{h + H/2}
        w.copy_(0.5 * (w + mirror @ w @ shift))

    @torch.no_grad()
    def set_hip_mean(self, hip_mean: float | None) -> None:
        """Shift each hip (abduction) joint so that its mean over the cycle is ``hip_mean`` [rad].

        An extension, not in the paper: the dog's stance is narrow, and the clone's hips sit
        0.15-0.30 rad inward on average, so its feet stand 0.05-0.10 m from the midline where
        the Go1's stand 0.127 m out with the hips at zero (``docs/paper_readings.md`` Sec. 5). 0.0 gives
        the planner about the Go1's stance width; the thigh and calf joints are untouched, so
        the abducted legs hold the trunk about 1 cm lower (:meth:`set_stance_width` does not).
        None removes the shift.
        """
        self.joint_offset.zero_()
        if hip_mean is None:
            return
        self._check_go1()
        hips = torch.arange(0, 12, 3)
        self.joint_offset[hips] = float(hip_mean) - self.cycle_mean()[hips]

    @torch.no_grad()
    def set_stance_width(self, width: float | None) -> None:
        """Move the feet outward so that they stand ``width`` apart [m], keeping their path in x and z.

        An extension, not in the paper (see :meth:`set_hip_mean` for why). The offset is one
        constant per joint: inverse kinematics of the mean pose's feet with their lateral
        positions set to +-width/2, minus the mean pose. Over the cycle the feet then stand
        within 5 mm of +-width/2 on average and within 3 mm of the clone's mean height.
        0.2535 is the Go1's own stance (hips at zero: the hip and thigh offsets, 0.12675 m
        out). None removes the offset.
        """
        self.joint_offset.zero_()
        if width is None:
            return
        self._check_go1()
        mean = self.cycle_mean()
        feet = kinematics.foot_positions(mean.reshape(1, 12))[0]
        feet[:, 1] = torch.tensor(kinematics.LEG_SIGN_Y) * (float(width) / 2.0)
        self.joint_offset.copy_(kinematics.inverse_kinematics(feet[None])[0] - mean)

    def cycle_states(self, phases: np.ndarray | torch.Tensor) -> torch.Tensor:
        """States on the limit cycle at phases in [0, 1] (0 = ``init_state``), (..., 2)."""
        phases = torch.as_tensor(phases, dtype=torch.float64).numpy()
        return torch.as_tensor(self.cycle.points(phases), dtype=torch.float32, device=self.init_state.device)

    @torch.no_grad()
    def swing_heights(self, num_phases: int = 200) -> list[float]:
        """Each foot's mid height between its lowest and highest planned point, body frame [m] (FR, FL, RR, RL).

        Above it the foot's plan is in the upper half of its swing (the ``swing_contact`` reward term).
        """
        self._check_go1()
        z = kinematics.foot_positions(self.cycle_joints(num_phases))[..., 2]
        return ((z.min(0).values + z.max(0).values) / 2).tolist()

    def _check_go1(self) -> None:
        if self.cfg.num_joints != 12:
            raise ValueError(f"the planner's stance and feet are the Go1's 12 joints' (FR, FL, RR, RL x hip, thigh, "
                             f"calf); this planner has {self.cfg.num_joints}")
