"""Gait statistics of foot trajectories: contacts and foot-height correlations (SYNLOCO Sec. V, docs/paper_readings.md Sec. 7).

A trot moves diagonal feet (FR+RL, FL+RR) together and adjacent feet in
antiphase, so the heights of diagonal feet correlate more than those of
adjacent ones.
"""

from __future__ import annotations

import torch

LEGS = ("FR", "FL", "RR", "RL")
DIAGONAL_PAIRS = (("FR", "RL"), ("FL", "RR"))
ADJACENT_PAIRS = (("FR", "FL"), ("RR", "RL"), ("FR", "RR"), ("FL", "RL"))
CONTACT_HEIGHT = 0.03  # world toe height counted as contact [m]


def height_correlations(heights: torch.Tensor) -> dict[str, float]:
    """Pearson correlation of foot heights (T, 4) per leg pair, keys like ``"FR-RL"``."""
    if heights.ndim != 2 or heights.shape[1] != 4:
        raise ValueError(f"heights must have shape (T, 4), got {tuple(heights.shape)}")
    corr = torch.corrcoef(heights.T.to(torch.float64))
    return {
        f"{a}-{b}": float(corr[LEGS.index(a), LEGS.index(b)]) for a, b in DIAGONAL_PAIRS + ADJACENT_PAIRS
    }


def contact_mask(world_heights: torch.Tensor, threshold: float = CONTACT_HEIGHT) -> torch.Tensor:
    """Feet in contact, (T, 4) bool, from world toe heights (T, 4) [m]."""
    return world_heights < threshold


def diagonal_contact_agreement(contacts: torch.Tensor) -> float:
    """Fraction of (frame, diagonal pair) where both feet share the contact state."""
    fr, fl, rr, rl = contacts.unbind(-1)
    return float(torch.cat(((fr == rl), (fl == rr))).double().mean())
