"""RBF layer of the gait planner (SYNLOCO Sec. III-A, Eq. 2).

``R_h = exp(-((o0 - mu_h0)^2 + (o1 - mu_h1)^2) / sigma^2)`` with centres
``mu_h = o(h T / H)`` spaced uniformly in time along one period of the
oscillator's limit cycle, starting at its phase-0 state.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from synloco.modules.oscillator import LimitCycle


def cycle_centres(cycle: LimitCycle, num_rbf: int) -> torch.Tensor:
    """Centres ``o(h T / H)``, h = 0..H-1, shape (H, 2), float32."""
    phases = np.arange(num_rbf) / num_rbf
    return torch.as_tensor(cycle.points(phases), dtype=torch.float32)


class RBFLayer(nn.Module):
    """Gaussian kernels on the oscillator state: (..., 2) -> (..., H).

    Args:
        centres: (H, 2) kernel centres (a persistent buffer, saved with the weights).
        sigma: kernel width, in oscillator units.
    """

    def __init__(self, centres: torch.Tensor, sigma: float):
        super().__init__()
        if centres.ndim != 2 or centres.shape[-1] != 2:
            raise ValueError(f"centres must have shape (H, 2), got {tuple(centres.shape)}")
        if not sigma > 0:
            raise ValueError(f"sigma must be positive, got {sigma}")
        self.register_buffer("centres", centres.clone())
        self.sigma = float(sigma)

    def forward(self, o: torch.Tensor) -> torch.Tensor:
        sq_dist = (o.unsqueeze(-2) - self.centres).pow(2).sum(-1)
        return torch.exp(-sq_dist / self.sigma**2)

    def extra_repr(self) -> str:
        return f"num_rbf={self.centres.shape[0]}, sigma={self.sigma}"
