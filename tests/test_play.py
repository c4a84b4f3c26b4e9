"""Off-screen rendering of a rollout; skipped where no OpenGL backend renders."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

import synloco.play as play

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def checkpoint(tiny_policy):
    """A one-iteration policy of the real trainer."""
    return tiny_policy("synloco")


@pytest.fixture(scope="session")
def gl_backend():
    backend, errors = play.find_gl_backend()
    if backend is None:
        pytest.skip(f"no OpenGL backend renders here: {errors}; {play.INSTALL_HINT}")
    return backend


def test_config_composes():
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base=None):
        cfg = compose("play", overrides=["duration_s=1.0", "command=[1.0,0.0,0.5]"])
    assert cfg.fps <= 50 and list(cfg.command) == [1.0, 0.0, 0.5] and cfg.camera.distance > 0


def test_renders_a_few_frames_to_gif(checkpoint, gl_backend, tmp_path):
    from PIL import Image

    out = tmp_path / "play.gif"
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    proc = subprocess.run([sys.executable, "-m", "synloco.play", f"checkpoint={checkpoint}", "duration_s=0.1",
                           "width=64", "height=48", "fps=25", f"out={out}", f"hydra.run.dir={tmp_path / 'hydra'}"],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert f"MUJOCO_GL={gl_backend}" in proc.stdout
    assert "play: rendering" in proc.stdout and "play: 5/5 steps, 3 frames" in proc.stdout  # progress shown
    with Image.open(out) as gif:
        assert gif.n_frames == 3 and gif.size == (64, 48)  # 5 policy steps, a frame every second one
        frames = []
        for i in range(gif.n_frames):
            gif.seek(i)
            frames.append(np.asarray(gif.convert("RGB"), dtype=np.float64))
    assert max(f.std() for f in frames) > 5.0  # an image, not a blank buffer


def test_default_video_goes_to_the_ignored_outputs_folder():
    out = play.default_out(Path("runs/r1/checkpoint_last.pt"))
    assert out.parent == Path("outputs/play") and out.stem == "r1__checkpoint_last"


def test_unknown_backend_is_reported_not_tried():
    assert "valid choices" in play.probe_gl("vulkan")


def test_mujoco_imported_without_gl_is_a_clear_error(monkeypatch):
    import mujoco  # noqa: F401 - the tests import mujoco with MUJOCO_GL=disable (conftest)

    monkeypatch.setenv("MUJOCO_GL", "disable")
    with pytest.raises(play.RenderError, match="MUJOCO_GL=egl or osmesa"):
        play.select_gl_backend()


def test_video_format_errors(tmp_path):
    frame = np.zeros((8, 8, 3), np.uint8)
    with pytest.raises(ValueError, match="unknown video format"):
        play.write_video([frame], tmp_path / "x.avi", fps=25)
    with pytest.raises(ValueError, match="no frames"):
        play.write_video([], tmp_path / "x.gif", fps=25)
    if not play.has_mp4_writer():
        with pytest.raises(play.RenderError, match="imageio"):
            play.write_video([frame], tmp_path / "x.mp4", fps=25)
    assert play.write_video([frame, frame], tmp_path / "x.gif", fps=25).is_file()
