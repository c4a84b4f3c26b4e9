"""The SO(2) oscillator, CPG layer of the gait planner (SYNLOCO Sec. III-A, Eq. 1).

``o(t+1) = tanh(alpha R(phi) o(t))`` with ``R(phi) = [[cos, sin], [-sin, cos]]``.
The linearisation has eigenvalues ``alpha e^{+-i phi}``: for ``alpha <= 1``
the state decays to zero (the paper's literal ``alpha = 0.01``), for
``alpha`` slightly above 1 it settles on a stable, nearly circular limit cycle
(radius about 0.2 for ``alpha = 1.01``) that turns clockwise by about ``phi``
rad per update (docs/paper_readings.md Sec. 2).

This file holds the batched torch step and a float64 analysis of the limit
cycle (phase-0 state, measured period, points at given phases, and the
correction of ``phi`` that makes the measured period match a target).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

TRANSIENT_STEPS = 3000  # updates run before the state is taken to be on the cycle
MEASURE_STEPS = 6000  # updates over which the mean rotation per update is measured
MIN_AMPLITUDE = 1e-6  # below this radius the oscillator is taken to have decayed
SEED_STATE = (0.2, 0.0)  # where the transient starts; any non-zero state works
PHASE_SEARCH_CYCLES = 30  # periods searched for the settled state nearest angle 0
PROFILE_SEEDS = 128  # states spread over all angles, settled together to sample r(theta)
PROFILE_STEPS = 1500  # updates to settle them (radial error ~0.98^steps for alpha = 1.01)
PROFILE_HARMONICS = 24  # Fourier harmonics of r(theta)


def rotate_clockwise(o: torch.Tensor, cos: torch.Tensor, sin: torch.Tensor) -> torch.Tensor:
    """States ``o`` (..., 2) turned clockwise, ``R(phi) o``, by the angle whose cosine and sine are given.

    ``cos`` and ``sin`` broadcast against ``o[..., 0]``: 0-d for one angle, or one angle per state.
    """
    o0, o1 = o[..., 0], o[..., 1]
    return torch.stack((cos * o0 + sin * o1, -sin * o0 + cos * o1), dim=-1)


def so2_step(o: torch.Tensor, alpha: float, phi: float) -> torch.Tensor:
    """One oscillator update for states ``o`` of shape (..., 2) (SYNLOCO Eq. 1)."""
    cs = torch.tensor([math.cos(phi), math.sin(phi)], dtype=o.dtype, device=o.device)
    return torch.tanh(alpha * rotate_clockwise(o, cs[0], cs[1]))


class SO2Oscillator(nn.Module):
    """Batched SO(2) oscillator; ``forward(o)`` returns the next state (SYNLOCO Eq. 1).

    Args:
        alpha: gain (dimensionless); > 1 for a limit cycle.
        phi: rotation per update [rad].
    """

    def __init__(self, alpha: float, phi: float):
        super().__init__()
        self.alpha = float(alpha)
        self.phi = float(phi)

    def forward(self, o: torch.Tensor) -> torch.Tensor:
        return so2_step(o, self.alpha, self.phi)

    def extra_repr(self) -> str:
        return f"alpha={self.alpha}, phi={self.phi}"


def simulate(alpha: float, phi: float, o0: tuple[float, float], steps: int) -> np.ndarray:
    """States ``o(0..steps)`` from ``o0`` in float64, shape (steps + 1, 2)."""
    c, s = math.cos(phi), math.sin(phi)
    out = np.empty((steps + 1, 2))
    a, b = float(o0[0]), float(o0[1])
    out[0] = a, b
    for t in range(1, steps + 1):
        a, b = math.tanh(alpha * (c * a + s * b)), math.tanh(alpha * (-s * a + c * b))
        out[t] = a, b
    return out


def _unwrapped_angle(states: np.ndarray) -> np.ndarray:
    return np.unwrap(np.arctan2(states[:, 1], states[:, 0]))


@dataclass(frozen=True)
class LimitCycle:
    """The attracting cycle of one (alpha, phi), sampled from its phase-0 state.

    Attributes:
        alpha, phi: the oscillator parameters (phi in rad per update).
        init_state: the phase-0 state, on the cycle, shape (2,).
        steps_per_cycle: measured period T in updates (not an integer in general).
        orbit: states ``o(0), o(1), ...`` from ``init_state`` covering one period
            and two more updates, shape (ceil(T) + 2, 2).
        radius_profile: Fourier coefficients of the cycle's radius as a function
            of angle, ``[a0, a1..aK, b1..bK]`` for ``a0 + sum a_n cos(n theta) + b_n sin(n theta)``.
    """

    alpha: float
    phi: float
    init_state: np.ndarray
    steps_per_cycle: float
    orbit: np.ndarray
    radius_profile: np.ndarray

    @property
    def amplitude(self) -> float:
        """Mean radius of the cycle."""
        return float(np.linalg.norm(self.orbit, axis=1).mean())

    def radius(self, theta: np.ndarray) -> np.ndarray:
        """Radius of the cycle at angles ``theta`` [rad]."""
        return _fourier_basis(np.asarray(theta, dtype=np.float64), PROFILE_HARMONICS) @ self.radius_profile

    def points(self, phases: np.ndarray) -> np.ndarray:
        """States ``o(phase * T)`` for phases in [0, 1], shape (..., 2).

        Between two updates the angle is interpolated linearly in time and the
        radius read off the cycle's fitted ``r(theta)``, so every point lies on
        the cycle (to the fit's ~1e-9) and whole updates reproduce the orbit.
        """
        phases = np.asarray(phases, dtype=np.float64)
        if np.any(phases < 0.0) or np.any(phases > 1.0):
            raise ValueError(f"phases must lie in [0, 1], got range [{phases.min()}, {phases.max()}]")
        t = phases * self.steps_per_cycle
        k = np.minimum(np.floor(t).astype(int), len(self.orbit) - 2)
        frac = t - k
        theta = _unwrapped_angle(self.orbit)
        th = theta[k] + frac * (theta[k + 1] - theta[k])
        r = self.radius(th)
        return np.stack((r * np.cos(th), r * np.sin(th)), axis=-1)


def _fourier_basis(theta: np.ndarray, harmonics: int) -> np.ndarray:
    n = np.arange(1, harmonics + 1)
    angle = theta[..., None] * n
    return np.concatenate((np.ones_like(theta)[..., None], np.cos(angle), np.sin(angle)), axis=-1)


def _settled_spread(alpha: float, phi: float) -> np.ndarray:
    """Points on the cycle at all angles, (PROFILE_SEEDS * 4, 2).

    One orbit alone samples the cycle poorly when the period is close to a
    whole number of updates (its points bunch near T angles), so many seeds
    spread over the circle settle together and keep their spread.
    """
    c, s = math.cos(phi), math.sin(phi)
    angle = np.linspace(0.0, 2.0 * math.pi, PROFILE_SEEDS, endpoint=False)
    a, b = SEED_STATE[0] * np.cos(angle), SEED_STATE[0] * np.sin(angle)
    collected = []
    for t in range(PROFILE_STEPS + 4):
        a, b = np.tanh(alpha * (c * a + s * b)), np.tanh(alpha * (-s * a + c * b))
        if t >= PROFILE_STEPS:
            collected.append(np.stack((a, b), axis=-1))
    return np.concatenate(collected)


def _settle(alpha: float, phi: float) -> np.ndarray:
    settled = simulate(alpha, phi, SEED_STATE, TRANSIENT_STEPS)[-1]
    if np.linalg.norm(settled) < MIN_AMPLITUDE:
        raise ValueError(
            f"alpha={alpha} gives no limit cycle: the linearisation's eigenvalues "
            f"alpha*exp(+-i phi) have modulus {alpha} <= 1, so the oscillator decays to 0 "
            "(the paper's alpha=0.01 is a typo, docs/paper_readings.md Sec. 2). Use alpha > 1, e.g. 1.01 "
            "(cpg=synloco or cpg=paper_phi)."
        )
    return settled


def measured_steps_per_cycle(alpha: float, phi: float) -> float:
    """Period of the settled oscillator in updates, from its mean rotation per update."""
    states = simulate(alpha, phi, tuple(_settle(alpha, phi)), MEASURE_STEPS)
    theta = _unwrapped_angle(states)
    rotation = abs(theta[-1] - theta[0]) / MEASURE_STEPS  # rad per update
    return float(2.0 * math.pi / rotation)


@functools.lru_cache(maxsize=32)
def limit_cycle(alpha: float, phi: float) -> LimitCycle:
    """The settled cycle; phase 0 is the settled state nearest angle 0 within a few periods."""
    steps = measured_steps_per_cycle(alpha, phi)
    candidates = simulate(alpha, phi, tuple(_settle(alpha, phi)), math.ceil(PHASE_SEARCH_CYCLES * steps))
    angles = np.abs(np.arctan2(candidates[:, 1], candidates[:, 0]))
    init = candidates[int(np.argmin(angles))]
    orbit = simulate(alpha, phi, tuple(init), math.ceil(steps) + 1)
    samples = _settled_spread(alpha, phi)
    basis = _fourier_basis(np.arctan2(samples[:, 1], samples[:, 0]), PROFILE_HARMONICS)
    profile = np.linalg.lstsq(basis, np.linalg.norm(samples, axis=1), rcond=None)[0]
    for array in (init, orbit, profile):
        array.setflags(write=False)
    return LimitCycle(alpha=alpha, phi=phi, init_state=init, steps_per_cycle=steps, orbit=orbit, radius_profile=profile)


@functools.lru_cache(maxsize=32)
def calibrate_phi(alpha: float, steps_per_cycle: float, rtol: float = 1e-6, max_iter: int = 30) -> float:
    """The phi [rad/update] whose measured period is ``steps_per_cycle`` updates.

    With ``alpha > 1`` the nonlinearity slows the rotation a little, so the
    period is longer than ``2 pi / phi``; the rotation per update is nearly
    proportional to phi, so a multiplicative fixed-point iteration converges
    in a few steps.
    """
    if steps_per_cycle <= 2.0:
        raise ValueError(f"steps_per_cycle must exceed 2 updates, got {steps_per_cycle}")
    phi = 2.0 * math.pi / steps_per_cycle
    for _ in range(max_iter):
        measured = measured_steps_per_cycle(alpha, phi)
        if abs(measured / steps_per_cycle - 1.0) < rtol:
            return phi
        phi = float(phi * measured / steps_per_cycle)
    measured = measured_steps_per_cycle(alpha, phi)
    if abs(measured / steps_per_cycle - 1.0) > 1e-3:
        raise RuntimeError(
            f"could not tune phi for alpha={alpha} to a period of {steps_per_cycle} updates "
            f"(best phi={phi} gives {measured}); the oscillator may be mode-locked there"
        )
    return phi
