"""Motion clips: loader errors, Laikago kinematics vs data/README.md facts, Go1 retargeting (SYNLOCO Sec. III-B)."""

import json
import math

import pytest
import torch

from synloco.modules import kinematics
from synloco.motion import laikago
from synloco.motion.clip import MotionClipError, load_clip
from synloco.motion.data import default_clip_path
from synloco.motion.demonstration import make_demonstration
from synloco.motion.gait_stats import contact_mask, diagonal_contact_agreement, height_correlations
from synloco.motion.periodic import FourierSeries
from synloco.motion.retarget import RetargetConfig, go1_feet

CLIP = default_clip_path()
needs_clip = pytest.mark.skipif(not CLIP.is_file(), reason=f"reference clip {CLIP} absent (set SYNLOCO_DATA)")
FRAME = [0.0, 0.0, 0.43, 0.5, 0.5, 0.5, 0.5] + [0.0, 0.7, -1.4] * 4


def _write(tmp_path, text, name="clip.txt"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _clip_json(**overrides):
    data = {"LoopMode": "Wrap", "FrameDuration": 0.01667, "Frames": [FRAME, FRAME, FRAME]}
    data.update(overrides)
    return json.dumps(data)


def test_loads_a_valid_clip(tmp_path):
    clip = load_clip(_write(tmp_path, _clip_json()))
    assert clip.frames.shape == (3, 19) and clip.frames.dtype == torch.float64
    assert clip.cycle_duration == pytest.approx(2 * 0.01667)
    torch.testing.assert_close(clip.phases(), torch.tensor([0.0, 0.5, 1.0], dtype=torch.float64))


@pytest.mark.parametrize(
    "text, message",
    [
        ("{not json", "not valid JSON"),
        (json.dumps([FRAME]), "top level is a list"),
        (json.dumps({"FrameDuration": 0.01667}), "missing key 'Frames'"),
        (json.dumps({"Frames": [FRAME, FRAME]}), "missing key 'FrameDuration'"),
        (_clip_json(Frames=[FRAME, FRAME[:18]]), "frame 1 has 18 values, expected 19"),
        (_clip_json(Frames=[FRAME, FRAME + [0.0]]), "frame 1 has 20 values, expected 19"),
        (_clip_json(Frames=[FRAME]), "at least 2 frames"),
        (_clip_json(Frames=[FRAME, FRAME[:10] + [float("nan")] + FRAME[11:]]), "frame 1 value 10 is nan"),
        (_clip_json(Frames=[FRAME, FRAME[:3] + ["x"] + FRAME[4:]]), "frame 1 value 3 is 'x'"),
        (_clip_json(Frames=[FRAME, FRAME[:3] + [2.0, 0.0, 0.0, 0.0] + FRAME[7:]]), "frame 1 root quaternion has norm 2"),
        (_clip_json(FrameDuration=0), "FrameDuration is 0.0, expected > 0"),
        (_clip_json(FrameDuration=-0.1), "FrameDuration is -0.1"),
        (_clip_json(FrameDuration="fast"), "FrameDuration is 'fast', expected a number"),
        (_clip_json(FrameDuration=float("inf")), "FrameDuration is inf, expected a finite"),
        (_clip_json(LoopMode="Bounce"), "LoopMode is 'Bounce'"),
    ],
)
def test_rejects_malformed_clips_naming_file_and_problem(tmp_path, text, message):
    path = _write(tmp_path, text, name="bad_clip.txt")
    with pytest.raises(MotionClipError, match=message) as err:
        load_clip(path)
    assert "bad_clip.txt" in str(err.value)


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere.txt"):
        load_clip(tmp_path / "nowhere.txt")


@needs_clip
def test_trot_clip_matches_the_data_readme():
    clip = load_clip(CLIP)
    assert clip.num_frames == 33 and clip.cycle_duration == pytest.approx(0.533, abs=1e-3)
    assert clip.root_pos[:, 2].mean() == pytest.approx(0.434, abs=1e-3)
    body = laikago.toe_positions_body(clip.joints)
    assert body[..., 2].min() == pytest.approx(-0.43, abs=0.005)  # stance
    assert -0.34 < body[..., 2].max(0).values.min() and body[..., 2].max() == pytest.approx(-0.30, abs=0.005)  # swing
    world = laikago.toe_positions_world(clip.root_pos, clip.root_quat_xyzw, clip.joints)
    lowest = world[..., 2].min(0).values
    assert ((lowest > 0.01) & (lowest < 0.02)).all()  # lowest toe 1-2 cm above ground
    rot = laikago.body_rotation(clip.root_quat_xyzw)  # body frame = R_body^T (world - root)
    torch.testing.assert_close(((world - clip.root_pos[:, None]).unsqueeze(-2) @ rot.unsqueeze(1)).squeeze(-2), body)
    unique = slice(0, 32)
    assert diagonal_contact_agreement(contact_mask(world[unique, :, 2])) == pytest.approx(0.84, abs=0.02)
    corr = height_correlations(world[unique, :, 2])
    assert corr["FR-RL"] == pytest.approx(0.73, abs=0.01) and corr["FL-RR"] == pytest.approx(0.56, abs=0.01)


@needs_clip
def test_go1_retargeting_matches_the_data_readme():
    clip = load_clip(CLIP)
    straight = kinematics.inverse_kinematics(go1_feet(clip.joints, RetargetConfig(foot_raise=0.0))).reshape(-1, 4, 3)
    lo, hi = straight.amin((0, 1)), straight.amax((0, 1))
    torch.testing.assert_close(lo, torch.tensor([-0.35, -0.02, -1.84], dtype=torch.float64), rtol=0, atol=0.01)
    torch.testing.assert_close(hi, torch.tensor([0.38, 1.31, -1.06], dtype=torch.float64), rtol=0, atol=0.01)
    torch.testing.assert_close(straight.mean((0, 1)), torch.tensor([0.0, 0.72, -1.41], dtype=torch.float64), rtol=0, atol=0.01)
    lowered = kinematics.inverse_kinematics(go1_feet(clip.joints)).reshape(-1, 4, 3)
    torch.testing.assert_close(lowered.mean((0, 1)), torch.tensor([0.0, 0.92, -1.81], dtype=torch.float64), rtol=0, atol=0.01)
    lower, upper = kinematics.joint_limits(torch.float64)
    assert ((lowered.flatten(1) > lower) & (lowered.flatten(1) < upper)).all()


@needs_clip
def test_demonstration_closes_the_loop_seam_and_keeps_the_frames():
    demo = make_demonstration(load_clip(CLIP))
    ends = demo.feet(torch.tensor([0.0, 1.0], dtype=torch.float64))
    torch.testing.assert_close(ends[0], ends[1])  # periodic target, no seam jump
    assert (demo.frame_feet[0] - demo.frame_feet[-1]).norm(dim=-1).max() > 0.03  # the raw clip jumps 2-6 cm
    inner = (demo.feet(demo.frame_phases) - demo.frame_feet)[3:-3].norm(dim=-1)
    assert inner.max() < 0.01  # away from the seam the fit follows the frames within 1 cm


def test_fourier_series_reproduces_a_periodic_signal():
    phases = torch.arange(40, dtype=torch.float64) / 40
    values = torch.stack((torch.sin(2 * math.pi * phases), 1 + 0.5 * torch.cos(4 * math.pi * phases)), -1)
    series = FourierSeries.fit(phases, values, harmonics=3)
    torch.testing.assert_close(series(phases), values)
    with pytest.raises(ValueError, match="need at least 41 samples"):
        FourierSeries.fit(phases, values, harmonics=20)
