"""Render a rollout of a trained policy off-screen: ``python -m synloco.play checkpoint=PATH``.

One robot, one command (default 0.5 m/s forward), ``duration_s`` of simulation,
a camera tracking the trunk, written as an MP4 when ``imageio`` with its ffmpeg
plugin is installed, else as an animated GIF (Pillow). Nothing else in the
package needs this module.

MuJoCo fixes its OpenGL backend when it is first imported (``MUJOCO_GL``), so
:func:`select_gl_backend` runs before anything imports ``mujoco``: it tries
``MUJOCO_GL=egl`` and then ``osmesa``, each in a short subprocess, and keeps
the first that renders. On a headless Debian/Ubuntu machine EGL needs
``libegl1`` (and Mesa's ``libgl1-mesa-dri`` for software rendering, llvmpipe);
OSMesa needs ``libosmesa6``. ``gl=glfw`` (a desktop with a display) is tried
first when asked for.
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional

GL_BACKENDS = ("egl", "osmesa")  # headless backends, in the order tried
KNOWN_GL = ("egl", "osmesa", "glfw", "glx")
DISABLED_GL = ("", "disable", "disabled", "off", "false", "0")
INSTALL_HINT = ("install an off-screen OpenGL: EGL (apt-get install libegl1 libgl1-mesa-dri) or OSMesa "
                "(apt-get install libosmesa6), or run on a desktop with gl=glfw")
_PROBE = ("import mujoco; m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=\".1\"/>"
          "</worldbody></mujoco>'); r = mujoco.Renderer(m, 16, 16); r.update_scene(mujoco.MjData(m)); "
          "r.render(); r.close()")


class RenderError(RuntimeError):
    """No OpenGL backend renders here, or mujoco was imported without one."""


# ---------------------------------------------------------------------------
# OpenGL backend
# ---------------------------------------------------------------------------
def _gl_env(backend: str) -> dict[str, str]:
    env = dict(os.environ, MUJOCO_GL=backend)
    if backend in ("egl", "osmesa"):
        env["PYOPENGL_PLATFORM"] = backend  # PyOpenGL must load the same platform library
    else:
        env.pop("PYOPENGL_PLATFORM", None)
    return env


def probe_gl(backend: str, timeout_s: float = 60.0) -> str | None:
    """None if ``MUJOCO_GL=backend`` renders a frame (in a subprocess), else the error's last line."""
    if backend not in KNOWN_GL:
        return f"unknown backend; valid choices: {list(KNOWN_GL)}"
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=_gl_env(backend), capture_output=True,
                              text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return f"no frame within {timeout_s:g} s"
    if proc.returncode == 0:
        return None
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    return lines[-1] if lines else f"exit status {proc.returncode}"


def find_gl_backend(preferred: str | None = None) -> tuple[str | None, dict[str, str]]:
    """(the first backend that renders or None, {backend tried: its error}), ``preferred`` first."""
    candidates = ([preferred] if preferred else []) + [b for b in GL_BACKENDS if b != preferred]
    errors = {}
    for backend in candidates:
        error = probe_gl(backend)
        if error is None:
            return backend, errors
        errors[backend] = error
    return None, errors


def select_gl_backend(preferred: str | None = None) -> str:
    """Set ``MUJOCO_GL`` to a backend that renders, before mujoco is imported; RenderError if none.

    ``preferred`` (or a rendering ``MUJOCO_GL`` already set) is tried first. If
    mujoco is already imported its backend is fixed: that one is checked in-process.
    """
    current = os.environ.get("MUJOCO_GL", "").strip().lower()
    if "mujoco" in sys.modules:
        return _check_imported_backend(current)
    backend, errors = find_gl_backend(preferred or (current if current not in DISABLED_GL else None))
    if backend is None:
        tried = "; ".join(f"MUJOCO_GL={b}: {e}" for b, e in errors.items())
        raise RenderError(f"no OpenGL backend renders here ({tried}). To render, {INSTALL_HINT}.")
    for failed, error in errors.items():
        logging.getLogger(__name__).warning("MUJOCO_GL=%s cannot render (%s); using %s", failed, error, backend)
    os.environ["MUJOCO_GL"] = backend
    if backend in ("egl", "osmesa"):
        os.environ["PYOPENGL_PLATFORM"] = backend
    else:
        os.environ.pop("PYOPENGL_PLATFORM", None)
    return backend


def _check_imported_backend(current: str) -> str:
    """The backend mujoco was imported with, if it renders here; else a RenderError saying what to do."""
    import mujoco

    if current in DISABLED_GL and current:
        raise RenderError(f"mujoco was imported with MUJOCO_GL={current!r} (rendering off); set MUJOCO_GL=egl "
                          "or osmesa before importing mujoco, or run python -m synloco.play")
    try:
        mujoco.Renderer(mujoco.MjModel.from_xml_string("<mujoco/>"), 16, 16).close()
    except Exception as err:  # noqa: BLE001 - any GL failure is reported the same way
        raise RenderError(f"mujoco was imported with MUJOCO_GL={current or 'glfw'!r}, which cannot render "
                          f"here ({err}); set MUJOCO_GL=egl or osmesa before importing mujoco, or "
                          f"{INSTALL_HINT}") from err
    return current or "glfw"


# ---------------------------------------------------------------------------
# rendering
# ---------------------------------------------------------------------------
@dataclass
class CameraConfig:
    distance: float = 1.6  # m from the trunk
    azimuth: float = 135.0  # deg about the vertical axis (MuJoCo's convention)
    elevation: float = -20.0  # deg, negative looks down


@dataclass
class PlayConfig:
    checkpoint: Optional[str] = None  # None: the shipped policy
    out: Optional[str] = None  # .mp4 or .gif; None: outputs/play/<checkpoint name>.<mp4|gif>
    duration_s: float = 10.0  # simulated time
    command: List[float] = field(default_factory=lambda: [0.5, 0.0, 0.0])  # v*_x, v*_y [m/s], w*_z [rad/s]
    fps: int = 25  # video frames per simulated second (<= the 50 Hz policy rate)
    width: int = 480
    height: int = 360
    seed: int = 0
    gl: Optional[str] = None  # OpenGL backend to try first (egl, osmesa, glfw); None: egl, then osmesa
    model: Dict[str, Any] = field(default_factory=dict)  # ModelConfig overrides (payloads, ground, contact ...)
    task: Dict[str, Any] = field(default_factory=dict)  # TaskConfig overrides
    camera: CameraConfig = field(default_factory=CameraConfig)


def render_model(model_cfg, width: int, height: int):
    """The stepped scene plus a checker floor, a sky and an off-screen buffer of ``width x height``.

    Same bodies and joints as the simulated model, so its ``qpos`` maps one to one;
    only visual elements are added.
    """
    import mujoco

    from synloco.envs.go1_model import build_spec

    spec = build_spec(model_cfg)
    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     rgb1=[0.25, 0.3, 0.35], rgb2=[0.4, 0.45, 0.5], width=512, height=512)
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.6, 0.75, 0.9], rgb2=[0.1, 0.15, 0.2], width=256, height=256)
    material = spec.add_material(name="grid", texrepeat=[8, 8], reflectance=0.1)
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    spec.geom("floor").material = "grid"
    spec.visual.global_.offwidth = max(int(width), spec.visual.global_.offwidth)
    spec.visual.global_.offheight = max(int(height), spec.visual.global_.offheight)
    return spec.compile()


def rollout_frames(pol, cfg) -> list:
    """RGB frames (H, W, 3) uint8 of one robot acting on ``cfg.command`` for ``cfg.duration_s``.

    Software rendering takes a while (minutes for 10 s at 480 x 360 on a CPU), so the progress is
    printed, flushed, at every tenth of the run.
    """
    import mujoco
    import numpy as np
    from omegaconf import OmegaConf
    from torchrl.envs.utils import step_mdp

    from synloco.config import model_config
    from synloco.evaluate import act
    from synloco.policy_io import make_eval_env

    task = {"command_resample_s": 1.0e9, "episode_length_s": 1.0e6, "spawn_yaw_range": 0.0, "push_interval_s": 0.0}
    task.update(_plain(cfg.task))
    env = make_eval_env(pol, 1, model=_plain(cfg.model), task=task, seed=int(cfg.seed))
    base = env.base_env
    model_node = OmegaConf.merge(pol.cfg.env.model, _plain(cfg.model))
    vis = render_model(model_config(model_node), cfg.width, cfg.height)
    data = mujoco.MjData(vis)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = vis.body("trunk").id
    cam.distance, cam.azimuth, cam.elevation = cfg.camera.distance, cfg.camera.azimuth, cfg.camera.elevation
    every = frame_every(base.control_dt, cfg.fps)
    steps = int(round(cfg.duration_s / base.control_dt))
    command = np.asarray(cfg.command, dtype=np.float64).reshape(1, 3)
    frames = []
    report_every = max(1, steps // 10)
    print(f"play: rendering {cfg.duration_s:g} s ({steps} policy steps) at {cfg.fps:g} frames/s, "
          f"{cfg.width} x {cfg.height}", flush=True)
    with mujoco.Renderer(vis, int(cfg.height), int(cfg.width)) as renderer:
        td = env.reset()
        for k in range(steps):
            base.set_commands(command, td)
            td = env.step(act(pol, td))
            if k % every == 0:
                data.qpos[:] = base.backend.qpos[0]
                mujoco.mj_forward(vis, data)  # positions, subtree CoM (camera), lights
                renderer.update_scene(data, cam)
                frames.append(renderer.render().copy())
            td = step_mdp(td)
            if (k + 1) % report_every == 0:
                print(f"play: {k + 1}/{steps} steps, {len(frames)} frames", flush=True)
    return frames


def frame_every(control_dt: float, fps: float) -> int:
    """Policy steps per video frame (at least one)."""
    return max(1, int(round(1.0 / (control_dt * fps))))


def _plain(node) -> dict:
    from omegaconf import OmegaConf

    return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else dict(node or {})


def has_mp4_writer() -> bool:
    """Whether imageio with an ffmpeg plugin is installed."""
    import importlib.util

    return all(importlib.util.find_spec(m) is not None for m in ("imageio", "imageio_ffmpeg"))


def write_video(frames: list, path: Path, fps: float) -> Path:
    """MP4 (imageio + ffmpeg) or animated GIF (Pillow), chosen by ``path``'s suffix."""
    if not frames:
        raise ValueError("no frames to write: duration_s shorter than one frame")
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".mp4":
        if not has_mp4_writer():
            raise RenderError(f"{path}: MP4 needs imageio and imageio-ffmpeg (pip install imageio imageio-ffmpeg); "
                              "or write a .gif")
        import imageio.v2 as imageio

        imageio.mimwrite(path, frames, fps=fps, macro_block_size=1)
    elif path.suffix == ".gif":
        from PIL import Image

        images = [Image.fromarray(f) for f in frames]
        images[0].save(path, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0)
    else:
        raise ValueError(f"{path}: unknown video format {path.suffix!r}; use .mp4 or .gif")
    return path


def default_out(checkpoint: Path) -> Path:
    """``outputs/play/<name>.mp4`` (or ``.gif`` without an MP4 writer, ignored by git), named as the eval folder."""
    name = f"{checkpoint.parent.name}__{checkpoint.stem}" if checkpoint.stem.startswith("checkpoint") \
        else checkpoint.stem
    return Path("outputs") / "play" / f"{name}.{'mp4' if has_mp4_writer() else 'gif'}"


def play(cfg) -> Path:
    """Render ``cfg`` (a :class:`PlayConfig` node) to a video; returns its path."""
    if not 0 < cfg.fps <= 50:
        raise ValueError(f"fps must be in (0, 50] (the policy runs at 50 Hz), got {cfg.fps!r}")
    select_gl_backend(cfg.gl)  # before anything imports mujoco
    import torch

    from synloco.policy_io import load_policy

    torch.set_num_threads(1)
    pol = load_policy(cfg.checkpoint)
    frames = rollout_frames(pol, cfg)
    out = Path(cfg.out) if cfg.out else default_out(pol.path)
    dt = float(pol.cfg.env.model.timestep) * int(pol.cfg.env.task.n_substeps)
    return write_video(frames, out, fps=1.0 / (dt * frame_every(dt, cfg.fps)))


def register_configs() -> None:
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(name="play_schema", node=PlayConfig)


register_configs()


def main() -> None:
    import hydra

    @hydra.main(config_path="../conf", config_name="play", version_base=None)
    def _main(cfg) -> None:
        path = play(cfg)
        print(f"video: {path} (MUJOCO_GL={os.environ.get('MUJOCO_GL')})")

    _main()


if __name__ == "__main__":
    main()
