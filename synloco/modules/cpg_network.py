"""The gait planner's three layers as one plain module (SYNLOCO Sec. III-A, Fig. 2).

CPG layer (SO(2) oscillator) -> RBF layer (H kernels on the limit cycle) ->
motor layer (``Linear(H, 12)``, no activation, no bias): baseline joint
positions, legs FR, FL, RR, RL x (hip, thigh, calf) [rad]. The motor layer
has no bias because the kernels tile the whole cycle, so a constant pose is
already a weighted sum of them; its weights are fitted by behaviour cloning
(``synloco.bc``) and start at zero.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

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
        return self.motor(self.rbf(o))

    def cycle_states(self, phases: np.ndarray | torch.Tensor) -> torch.Tensor:
        """States on the limit cycle at phases in [0, 1] (0 = ``init_state``), (..., 2)."""
        phases = torch.as_tensor(phases, dtype=torch.float64).numpy()
        return torch.as_tensor(self.cycle.points(phases), dtype=torch.float32, device=self.init_state.device)
