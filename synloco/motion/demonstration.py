"""Foot-end demonstration for behaviour cloning: clip -> Go1 feet -> smooth periodic target (SYNLOCO Sec. III-B).

Phase alignment (docs/paper_readings.md Sec. 3): frame k of an F-frame looping clip is at phase
k / (F - 1), so one clip cycle is one CPG period whatever the planner's
frequency; phase 0 of the clip is phase 0 (the initial state) of the planner.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import torch

from synloco.modules.kinematics import unreachable
from synloco.motion.clip import MotionClip, MotionClipError, load_clip
from synloco.motion.periodic import FourierSeries
from synloco.motion.retarget import RetargetConfig, go1_feet

DEFAULT_HARMONICS = 6  # the fit residual away from the seam is < 0.5 cm RMS with 6


@dataclass(frozen=True)
class FootDemonstration:
    """Go1 foot trajectories over one cycle, trunk frame [m].

    Attributes:
        clip: the source clip.
        frame_phases: (F,) phase of each frame in [0, 1].
        frame_feet: (F, 4, 3) retargeted feet per frame, before smoothing.
        series: periodic fit of ``frame_feet`` over phase.
    """

    clip: MotionClip
    frame_phases: torch.Tensor
    frame_feet: torch.Tensor
    series: FourierSeries

    def feet(self, phases: torch.Tensor) -> torch.Tensor:
        """Smoothed feet (P, 4, 3) at phases (P,)."""
        return self.series(torch.as_tensor(phases, dtype=torch.float64))


def make_demonstration(
    clip: MotionClip, retarget: RetargetConfig = RetargetConfig(), harmonics: int = DEFAULT_HARMONICS
) -> FootDemonstration:
    if clip.loop_mode != "Wrap":
        raise ValueError(f"motion clip {clip.path}: LoopMode is {clip.loop_mode!r}; a gait cycle needs 'Wrap'")
    feet = go1_feet(clip.joints, retarget)
    problem = unreachable(feet, item="frame")
    if problem is not None:
        raise MotionClipError(clip.path, f"retargeted to the Go1 ({retarget}), {problem}; check the clip's "
                                         "joint angles, or the retarget's leg_scale and foot_raise")
    phases = clip.phases()
    return FootDemonstration(clip, phases, feet, FourierSeries.fit(phases, feet, harmonics))


def load_demonstration(
    path: str | Path, retarget: RetargetConfig = RetargetConfig(), harmonics: int = DEFAULT_HARMONICS
) -> FootDemonstration:
    return make_demonstration(load_clip(path), retarget, harmonics)
