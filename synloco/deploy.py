"""Sim-to-sim deployment: ``python -m synloco.deploy policy=policy.pt model=<preset or MJCF path>``.

Runs an exported controller (``python -m synloco.export out=policy.pt``) in a
plain MuJoCo loop (:mod:`synloco.sim2sim`): driver-style readings, the paper's
joint PD (Kp 75, Kd 1.5, the motors' torque limits; SYNLOCO Sec. IV) and a
command script of timed commands and pushes, on the project's Go1 (``fast`` or
``menagerie`` contacts) or a user's MJCF with Menagerie's names::

    python -m synloco.export out=outputs/policy.pt
    python -m synloco.deploy policy=outputs/policy.pt model=menagerie
    python -m synloco.deploy policy=outputs/policy.pt model=../shared/data/unitree_go1/go1.xml

Writes ``metrics.json`` (falls; per command segment: tracking of v_x, v_y and
w_z, trunk states, gait and feet, by the evaluation's metric code),
``report.md``, the resolved ``deploy_config.yaml`` and, where an OpenGL backend
renders, a video, to ``out_dir`` (default ``outputs/deploy/<policy>__<model>``).
``deploy(cfg)`` is importable; the Hydra entry point at the bottom wraps it.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

from omegaconf import DictConfig, OmegaConf

from synloco.play import CameraConfig

DEFAULT_SCRIPT = Path(__file__).resolve().parents[1] / "conf" / "deploy" / "commands.yaml"
log = logging.getLogger(__name__)


@dataclass
class DeployConfig:
    """The options of ``python -m synloco.deploy`` (``conf/deploy.yaml``)."""

    policy: Optional[str] = None  # an exported controller (python -m synloco.export out=PATH); required
    model: str = "fast"  # fast | menagerie (the project's Go1), or the path of an MJCF with Menagerie's names
    script: Optional[str] = None  # YAML of timed commands and pushes; None: conf/deploy/commands.yaml
    timestep: Optional[float] = None  # physics step [s]; None: the scene's own (project 0.005, go1.xml 0.002)
    kp: float = 75.0  # N m / rad (paper Sec. IV)
    kd: float = 1.5  # N m s / rad (paper Sec. IV)
    torque_limits: Dict[str, float] = field(
        default_factory=lambda: {"hip": 23.7, "thigh": 23.7, "calf": 35.55})  # N m, the Go1's motors
    spawn_height: float = 0.35  # m: the trunk, level, above the floor at t = 0 (the env's spawn)
    spawn_pose: List[float] = field(default_factory=lambda: [0.0, 0.9, -1.8])  # rad: hip, thigh, calf, every leg
    transient_s: float = 1.0  # dropped from the start of every command segment in the metrics
    out_dir: Optional[str] = None  # None: outputs/deploy/<policy stem>__<model name>
    video: bool = True  # written where an OpenGL backend renders (MP4 with imageio-ffmpeg, else GIF)
    gl: Optional[str] = None  # OpenGL backend tried first (egl, osmesa, glfw); None: egl, then osmesa
    fps: int = 25  # video frames per simulated second (<= 50)
    width: int = 480
    height: int = 360
    camera: CameraConfig = field(default_factory=CameraConfig)
    torch_threads: int = 1


def register_configs() -> None:
    """Register the schema (``deploy_schema``) in Hydra's ConfigStore."""
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(name="deploy_schema", node=DeployConfig)


def model_name(model: str) -> str:
    """A preset's name, or an MJCF's file stem."""
    return Path(model).stem


def default_out_dir(policy: str, model: str) -> Path:
    """``outputs/deploy/<policy stem>__<model name>``."""
    return Path("outputs") / "deploy" / f"{Path(policy).stem}__{model_name(model)}"


def _video_ready(cfg) -> bool:
    """Whether a video can be written: ``cfg.video`` and an OpenGL backend that renders (else a warning)."""
    from synloco.play import RenderError, select_gl_backend

    if not cfg.video:
        return False
    try:
        select_gl_backend(cfg.gl)
    except RenderError as err:
        log.warning("no video: %s", err)
        return False
    return True


class VideoRecorder:
    """Frames of the loop's state every ``frame_every`` steps, from a render copy of the scene (same qpos)."""

    def __init__(self, cfg, control_dt: float):
        import mujoco

        from synloco.envs.go1_model import CONTACT_PRESETS, ModelConfig
        from synloco.play import frame_every, render_model

        scene = ModelConfig(contact=cfg.model) if cfg.model in CONTACT_PRESETS else ModelConfig(mjcf_path=cfg.model)
        self.model = render_model(scene, cfg.width, cfg.height)
        self.data = mujoco.MjData(self.model)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.camera.trackbodyid = self.model.body("trunk").id
        c = cfg.camera
        self.camera.distance, self.camera.azimuth, self.camera.elevation = c.distance, c.azimuth, c.elevation
        self.option = mujoco.MjvOption()
        self.option.geomgroup[:] = 1  # every group: a user's MJCF may keep its collision geoms in group 3
        self.every = frame_every(control_dt, cfg.fps)
        self.fps = 1.0 / (control_dt * self.every)
        self.renderer = mujoco.Renderer(self.model, int(cfg.height), int(cfg.width))
        self.frames: list = []

    def __call__(self, k: int, data) -> None:
        import mujoco

        if k % self.every == 0:
            self.data.qpos[:] = data.qpos
            mujoco.mj_forward(self.model, self.data)
            self.renderer.update_scene(self.data, self.camera, scene_option=self.option)
            self.frames.append(self.renderer.render().copy())

    def write(self, path: Path) -> Path:
        from synloco.play import write_video

        self.renderer.close()
        return write_video(self.frames, path, fps=self.fps)


def deploy(cfg: DictConfig | DeployConfig) -> dict:
    """Run ``cfg.policy`` on ``cfg.model`` through ``cfg.script``; write metrics.json, report.md, a video.

    Returns ``{"out_dir", "metrics", "video"}`` (``video`` None when none was written).
    """
    if not OmegaConf.is_config(cfg):
        cfg = OmegaConf.structured(cfg)
    if not cfg.policy:
        raise ValueError("policy=PATH is required: an exported controller (python -m synloco.export out=policy.pt)")
    with_video = _video_ready(cfg)  # before mujoco is imported, which fixes the OpenGL backend
    import torch

    from synloco import sim2sim as S
    from synloco.evaluate import _json_safe
    from synloco.play import has_mp4_writer

    torch.set_num_threads(int(cfg.torch_threads))
    controller, meta = S.load_controller(cfg.policy)
    script = S.load_script(cfg.script or DEFAULT_SCRIPT)
    robot = S.Robot(S.build_scene(cfg.model, cfg.timestep), meta["joints"], cfg.kp, cfg.kd,
                    dict(cfg.torque_limits))
    robot.spawn(cfg.spawn_height, list(cfg.spawn_pose) * 4)
    dt = float(meta["control_dt_s"])
    recorder = VideoRecorder(cfg, dt) if with_video else None
    traj = S.run(controller, robot, script, dt, on_step=recorder)
    out = Path(cfg.out_dir) if cfg.out_dir else default_out_dir(cfg.policy, cfg.model)
    out.mkdir(parents=True, exist_ok=True)
    metrics = {"policy": str(cfg.policy), "model": str(cfg.model), "timestep_s": float(robot.model.opt.timestep),
               "substeps": S.substeps(robot.model, dt), "control_dt_s": dt, "kp": float(cfg.kp), "kd": float(cfg.kd),
               "script": str(cfg.script or DEFAULT_SCRIPT), **S.summarise(traj, script, float(cfg.transient_s))}
    metrics = _json_safe(metrics)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
    (out / "deploy_config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    write_report(out, metrics)
    video = recorder.write(out / f"deploy.{'mp4' if has_mp4_writer() else 'gif'}") if recorder else None
    return {"out_dir": str(out), "metrics": metrics, "video": None if video is None else str(video)}


SEGMENT_HEADER = ["t (s)", "command v*_x, v*_y, w*_z", "pushes", "v_x mean (m/s)", "v_x abs. error (m/s)",
                  "v_y abs. error (m/s)", "w_z abs. error (rad/s)", "gait", "freq (Hz)",
                  "clearance front/rear (cm)", "height mean (m)", "pitch / roll std (deg)"]


def segment_rows(metrics: dict) -> list[list]:
    """One row per command segment of ``metrics`` (as :func:`deploy` returns), cells of :data:`SEGMENT_HEADER`."""
    from synloco.eval.report import format_number as f

    rows = []
    for s in metrics["segments"]:
        head = [f"{s['t_s'][0]:g}-{s['t_s'][1]:g}", ", ".join(f"{c:g}" for c in s["command"]), s["pushes"]]
        if "tracking" not in s:
            rows.append(head + ["/"] * (len(SEGMENT_HEADER) - 3))
            continue
        t, g, tr = s["tracking"], s["gait"], s["trunk"]
        clearance = f"{f(_cm(g.get('clearance_front_m')), 1)} / {f(_cm(g.get('clearance_rear_m')), 1)}"
        rows.append(head + [f(t["vx"]["mean"]), f(t["vx"]["mae"]), f(t["vy"]["mae"]), f(t["wz"]["mae"]),
                            g.get("gait", "/"), f(g.get("frequency_hz"), 2), clearance, f(tr["height_mean"]),
                            f"{f(tr['pitch_std'], 1)} / {f(tr['roll_std'], 1)}"])
    return rows


def _cm(metres):
    return None if metres is None else 100.0 * metres


def write_report(out: Path, metrics: dict) -> Path:
    """``report.md``: the setup, falls and the segment table."""
    from synloco.eval.report import Section, markdown_table, write_report as write

    fall = metrics["fall_time_s"]
    text = (f"Controller `{metrics['policy']}` on `{metrics['model']}`: physics step {metrics['timestep_s']:g} s x "
            f"{metrics['substeps']}, joint PD Kp {metrics['kp']:g} N m/rad, Kd {metrics['kd']:g} N m s/rad; "
            f"script `{metrics['script']}`, {metrics['duration_s']:g} s. "
            + (f"**Fell at {fall:.2f} s** (trunk, hip or thigh on the floor)." if fall is not None else "No fall.")
            + f" Metrics per command segment, its first {metrics['transient_s']:g} s dropped.")
    return write(out, [Section("Run", text, tables=[markdown_table(SEGMENT_HEADER, segment_rows(metrics))])],
                 title="Sim-to-sim deployment")


def summary_lines(result: dict) -> list[str]:
    """A few lines for the terminal."""
    m = result["metrics"]
    fall = "no fall" if m["fall_time_s"] is None else f"fell at {m['fall_time_s']:.2f} s"
    lines = [f"{m['policy']} on {m['model']} ({m['timestep_s']:g} s x {m['substeps']}): {fall}"]
    for row in segment_rows(m):
        lines.append(f"  t {row[0]} s, command ({row[1]}): v_x {row[3]} m/s, |err| v_x {row[4]} v_y {row[5]} "
                     f"w_z {row[6]}, gait {row[7]} {row[8]} Hz")
    lines.append(f"report: {Path(result['out_dir']) / 'report.md'}" + (f", video: {result['video']}"
                                                                      if result["video"] else ""))
    return lines


register_configs()


def main() -> None:
    import hydra

    @hydra.main(config_path="../conf", config_name="deploy", version_base=None)
    def _main(cfg: DictConfig) -> None:
        print("\n".join(summary_lines(deploy(cfg))))

    _main()


if __name__ == "__main__":
    main()
