"""Periodic least-squares Fourier fit, used to close the clip's loop seam (SYNLOCO Sec. III-B).

The trot clip loops only approximately (its last frame, the first of the
next cycle, differs from its first by 2-6 cm at the toes). Fitting a few
harmonics of the phase to every coordinate, with both seam frames at
phase 0 / 1, averages the jump away and yields a smooth periodic target.
"""

from __future__ import annotations

import math

import torch


def _basis(phases: torch.Tensor, harmonics: int) -> torch.Tensor:
    """[1, cos(2 pi n p), sin(2 pi n p)] for n = 1..harmonics, shape (P, 1 + 2 harmonics)."""
    n = torch.arange(1, harmonics + 1, dtype=phases.dtype, device=phases.device)
    angle = 2 * math.pi * phases[:, None] * n
    return torch.cat((torch.ones_like(phases)[:, None], torch.cos(angle), torch.sin(angle)), dim=1)


class FourierSeries:
    """A truncated Fourier series of phase (period 1) with tensor-valued coefficients."""

    def __init__(self, coefficients: torch.Tensor, harmonics: int):
        self.coefficients = coefficients  # (1 + 2 harmonics, *value_shape)
        self.harmonics = harmonics

    @classmethod
    def fit(cls, phases: torch.Tensor, values: torch.Tensor, harmonics: int) -> FourierSeries:
        """Least-squares fit of values (P, ...) sampled at phases (P,)."""
        if not (isinstance(harmonics, int) and harmonics >= 0):
            raise ValueError(f"harmonics must be a non-negative integer, got {harmonics!r}")
        if 1 + 2 * harmonics > phases.shape[0]:
            raise ValueError(f"{harmonics} harmonics need at least {1 + 2 * harmonics} samples, got {phases.shape[0]}")
        a = _basis(phases, harmonics)
        flat = values.reshape(values.shape[0], -1)
        coef = torch.linalg.lstsq(a, flat).solution
        return cls(coef.reshape(coef.shape[0], *values.shape[1:]), harmonics)

    def __call__(self, phases: torch.Tensor) -> torch.Tensor:
        """Values at phases (P,), shape (P, ...)."""
        a = _basis(phases.to(self.coefficients.dtype), self.harmonics)
        flat = a @ self.coefficients.reshape(self.coefficients.shape[0], -1)
        return flat.reshape(phases.shape[0], *self.coefficients.shape[1:])
