"""Loader for DeepMimic-style motion clips (SYNLOCO Sec. III-B; data/README.md).

A clip is JSON with ``"FrameDuration"`` [s], an optional ``"LoopMode"`` and
``"Frames"``: one list of 19 numbers per frame, root position (x, y, z) [m,
world], root orientation quaternion (x, y, z, w) (including the Laikago URDF's
base rotation) and 12 Laikago URDF joint angles, legs FR, FL, RR, RL x (hip
abduction, upper leg, lower leg) [rad]. Malformed files raise
``MotionClipError`` naming the file and the problem.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import torch

FRAME_SIZE = 19  # 3 root position + 4 root quaternion + 12 joints
LOOP_MODES = ("Wrap", "Clamp")
QUAT_NORM_TOL = 1e-2  # allowed |‖q‖ - 1| of stored quaternions (they are rounded to 5 digits)


class MotionClipError(ValueError):
    """A motion clip file that cannot be used, with the file and the reason."""

    def __init__(self, path: Path | str, problem: str):
        super().__init__(f"motion clip {path}: {problem}")
        self.path = Path(path)
        self.problem = problem


@dataclass(frozen=True)
class MotionClip:
    """A loaded clip; ``frames`` is (F, 19) float64 with unit quaternions."""

    path: Path
    frame_duration: float  # [s]
    loop_mode: str
    frames: torch.Tensor

    @property
    def num_frames(self) -> int:
        return self.frames.shape[0]

    @property
    def root_pos(self) -> torch.Tensor:
        """(F, 3) root (chassis centre of mass) position, world frame [m]."""
        return self.frames[:, 0:3]

    @property
    def root_quat_xyzw(self) -> torch.Tensor:
        """(F, 4) root orientation (x, y, z, w), including the URDF base rotation."""
        return self.frames[:, 3:7]

    @property
    def joints(self) -> torch.Tensor:
        """(F, 12) Laikago URDF joint angles [rad]."""
        return self.frames[:, 7:19]

    @property
    def cycle_duration(self) -> float:
        """Duration of one loop [s]: the last frame repeats the first, so (F - 1) frame durations."""
        return (self.num_frames - 1) * self.frame_duration

    def phases(self) -> torch.Tensor:
        """Phase of each frame in [0, 1]: frame k at k / (F - 1)."""
        return torch.arange(self.num_frames, dtype=torch.float64) / (self.num_frames - 1)


def _number(path: Path, value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MotionClipError(path, f"{where} is {value!r}, expected a number")
    if not math.isfinite(value):
        raise MotionClipError(path, f"{where} is {value}, expected a finite number")
    return float(value)


def load_clip(path: str | Path) -> MotionClip:
    """Read and validate a clip file; raises ``MotionClipError`` or ``FileNotFoundError``."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"motion clip {path} does not exist (set SYNLOCO_DATA or the config's data_dir)")
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise MotionClipError(path, f"not valid JSON ({err})") from None
    if not isinstance(data, dict):
        raise MotionClipError(path, f"top level is a {type(data).__name__}, expected a JSON object")
    if "Frames" not in data:
        raise MotionClipError(path, f"missing key 'Frames' (found keys {sorted(data)})")
    if "FrameDuration" not in data:
        raise MotionClipError(path, f"missing key 'FrameDuration' (found keys {sorted(data)})")
    frame_duration = _number(path, data["FrameDuration"], "FrameDuration")
    if frame_duration <= 0:
        raise MotionClipError(path, f"FrameDuration is {frame_duration}, expected > 0 seconds")
    loop_mode = data.get("LoopMode", "Wrap")
    if loop_mode not in LOOP_MODES:
        raise MotionClipError(path, f"LoopMode is {loop_mode!r}, expected one of {LOOP_MODES}")
    frames = data["Frames"]
    if not isinstance(frames, list) or len(frames) < 2:
        raise MotionClipError(path, f"'Frames' must be a list of at least 2 frames, got {frames!r:.80}")
    rows = []
    for k, frame in enumerate(frames):
        if not isinstance(frame, list) or len(frame) != FRAME_SIZE:
            size = len(frame) if isinstance(frame, list) else type(frame).__name__
            raise MotionClipError(
                path,
                f"frame {k} has {size} values, expected {FRAME_SIZE} "
                "(root position 3, root quaternion xyzw 4, joint angles 12)",
            )
        rows.append([_number(path, v, f"frame {k} value {j}") for j, v in enumerate(frame)])
    table = torch.tensor(rows, dtype=torch.float64)
    norms = table[:, 3:7].norm(dim=1)
    worst = int(torch.argmax((norms - 1).abs()))
    if abs(float(norms[worst]) - 1) > QUAT_NORM_TOL:
        raise MotionClipError(path, f"frame {worst} root quaternion has norm {float(norms[worst]):.4f}, expected 1")
    table[:, 3:7] /= norms[:, None]
    return MotionClip(path=path, frame_duration=frame_duration, loop_mode=loop_mode, frames=table)
