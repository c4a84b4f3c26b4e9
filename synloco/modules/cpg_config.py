"""Typed configuration of the CPG gait planner (SYNLOCO Sec. III-A; docs/paper_readings.md Sec. 2).

The Hydra presets in ``conf/cpg/`` fill exactly these fields:

- ``synloco`` (default): alpha 1.01, a 1.5 Hz trot updated at 50 Hz (the
  policy rate), phi corrected so the measured period is 1/1.5 s. 1.5 Hz is the
  gait frequency the paper reports (Sec. III-B, Sec. V); the dog clip's own
  cycle is 0.533 s (1.875 Hz), and behaviour cloning aligns one clip cycle to
  one CPG period, so the planner plays the clip 0.8 times as fast.
- ``clip_rate``: the same at the clip's own 1.875 Hz.
- ``paper_phi``: alpha 1.01, phi = pi/60 as printed (120.4 updates per cycle:
  2.41 s at 50 Hz).
- ``paper``: alpha 0.01, phi = pi/60 exactly as printed; it decays to zero and
  has no limit cycle, so a planner cannot be built from it (kept to reproduce
  the typo, docs/paper_readings.md Sec. 2).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from synloco.modules.oscillator import calibrate_phi


@dataclass(frozen=True)
class CPGConfig:
    """Oscillator, RBF and motor-layer settings.

    Exactly one of ``frequency_hz`` and ``phi`` is set: the gait frequency is
    the user-facing parameter, ``phi`` a way to reproduce the paper's value.
    """

    alpha: float = 1.01  # oscillator gain, dimensionless (> 1 for a limit cycle)
    frequency_hz: float | None = 1.5  # gait frequency [Hz]
    phi: float | None = None  # rotation per update [rad]; overrides frequency_hz
    update_rate_hz: float = 50.0  # oscillator updates per second [Hz]
    calibrate: bool = True  # correct phi so the measured period matches frequency_hz
    num_rbf: int = 20  # H, RBF neurons
    rbf_sigma: float = 0.1  # RBF width sigma, in oscillator units
    num_joints: int = 12  # motor-layer outputs, FR, FL, RR, RL x (hip, thigh, calf)

    def __post_init__(self):
        if (self.frequency_hz is None) == (self.phi is None):
            raise ValueError(
                f"set exactly one of frequency_hz and phi, got frequency_hz={self.frequency_hz}, phi={self.phi}"
            )
        positive = {"alpha": self.alpha, "update_rate_hz": self.update_rate_hz, "rbf_sigma": self.rbf_sigma}
        if self.frequency_hz is not None:
            positive["frequency_hz"] = self.frequency_hz
        if self.phi is not None:
            positive["phi"] = self.phi
        for name, value in positive.items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        if self.frequency_hz is not None and self.update_rate_hz / self.frequency_hz <= 2.0:
            raise ValueError(
                f"frequency_hz={self.frequency_hz} needs more than 2 updates per cycle at "
                f"update_rate_hz={self.update_rate_hz}"
            )
        for name in ("num_rbf", "num_joints"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"{name} must be a positive integer, got {value!r}")

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> CPGConfig:
        """Build from a dict or Hydra node, naming unknown keys."""
        valid = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - valid)
        if unknown:
            raise ValueError(f"unknown CPG config keys {unknown}; valid keys: {sorted(valid)}")
        return cls(**{k: values[k] for k in values})

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @property
    def target_steps_per_cycle(self) -> float | None:
        """Configured period in updates, or None when phi is given directly."""
        if self.frequency_hz is None:
            return None
        return self.update_rate_hz / self.frequency_hz

    def resolve_phi(self) -> float:
        """The phi [rad/update] the oscillator uses."""
        if self.phi is not None:
            return float(self.phi)
        if self.calibrate:
            return calibrate_phi(float(self.alpha), float(self.target_steps_per_cycle))
        return 2.0 * math.pi / self.target_steps_per_cycle
