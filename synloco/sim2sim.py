"""A plain MuJoCo loop that runs an exported controller as the robot would (sim-to-sim).

The controller is the TorchScript module of :mod:`synloco.export`, loaded with
``torch.jit.load``: no synloco network code runs in the loop. Every 50 Hz step
(SYNLOCO Sec. IV):

1. the readings a Go1's drivers give, from the MuJoCo state of that instant:
   the IMU's gyro and orientation (trunk angular velocity and projected gravity
   in the trunk frame), the joint encoders by name (the export's ``joints``),
   the foot contacts with the floor;
2. the controller maps the command and the readings to filtered PD targets;
3. a joint PD, ``tau = Kp (s - q) - Kd qdot`` with ``s`` clipped to the joint's
   range and ``tau`` to the motor's limit (paper Sec. IV: Kp 75, Kd 1.5), runs
   at every physics step. The model's own actuators are switched off, so any
   MJCF with Menagerie's names runs the same PD.

Scenes (:func:`build_scene`): the project's Go1 with either contact preset, or
a user's MJCF with Menagerie's names (meshes dropped, its own options, joints
and contacts kept, the project's flat floor added). The truth the metrics read
(body velocities, height, orientation, feet) is recorded as a
:class:`synloco.evaluate.Rollout`, so :func:`summarise` is the evaluation's own
metric code (:mod:`synloco.eval.metrics`) applied to one robot.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Callable, Sequence

import mujoco
import numpy as np
import torch
from omegaconf import OmegaConf

from synloco.envs.go1_model import CONTACT_PRESETS, JOINT_KINDS, ModelConfig, add_ground, build_spec, load_user_spec
from synloco.eval import metrics as M
from synloco.evaluate import Rollout, gait_summary, trunk_stats
from synloco.export import INPUTS, load_exported
from synloco.keys import LEG_NAMES

READINGS = [name for name, _, _ in INPUTS]  # the controller's arguments, in order
FALL_BODIES = ("trunk", *(f"{leg}_{part}" for leg in LEG_NAMES for part in ("hip", "thigh")))  # as the evaluation
TORQUE_LIMITS = {kind: k["torque"] for kind, k in JOINT_KINDS.items()}  # N m, the Go1's motors
TRACKING_CHANNELS = {"vx": ("lin_vel", 0), "vy": ("lin_vel", 1), "wz": ("ang_vel", 2)}  # command column = index


# ---------------------------------------------------------------------------
# the controller
# ---------------------------------------------------------------------------
def load_controller(path: str | Path) -> tuple[torch.jit.ScriptModule, dict]:
    """(module, metadata) of an exported controller, checked for the inputs and rate this loop feeds."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"policy {str(path)!r} does not exist; export a controller with "
                                "python -m synloco.export out=policy.pt")
    try:
        module, meta = load_exported(path)
    except RuntimeError as err:
        raise ValueError(f"{path} is not an exported controller (TorchScript); turn a training checkpoint into "
                         f"one with python -m synloco.export checkpoint={path} out=policy.pt") from err
    if not str(meta.get("format", "")).startswith("synloco.export/"):
        raise ValueError(f"{path} has no synloco.export metadata (format {meta.get('format')!r})")
    names = [i["name"] for i in meta["inputs"]]
    if names != READINGS:
        raise ValueError(f"{path} takes inputs {names}; this loop feeds {READINGS}")
    if int(meta["batch_size"]) != 1:
        raise ValueError(f"{path} is exported for batch_size={meta['batch_size']}; the loop drives one robot: "
                         "export with batch_size=1")
    return module.eval(), meta


# ---------------------------------------------------------------------------
# the command script
# ---------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class CommandScript:
    """Timed commands and pushes over ``duration_s`` [s].

    A command (v*_x, v*_y [m/s], w*_z [rad/s]) holds from its time until the
    next command's (zero before the first); a push adds (dv_x, dv_y) [m/s],
    world frame, to the trunk velocity at its time, as the training pushes do.
    """

    duration_s: float
    commands: tuple[tuple[float, tuple[float, float, float]], ...]  # (t_s, command), t_s increasing
    pushes: tuple[tuple[float, tuple[float, float]], ...] = ()  # (t_s, dv_xy)

    def command_at(self, t: float) -> np.ndarray:
        """(3,) the command in force at time ``t`` [s]."""
        current = (0.0, 0.0, 0.0)
        for t_s, command in self.commands:
            if t_s <= t + 1e-9:
                current = command
        return np.asarray(current, dtype=np.float64)

    def pushes_between(self, t0: float, t1: float) -> list[np.ndarray]:
        """The pushes with ``t0 <= t_s < t1`` [s]."""
        return [np.asarray(dv, dtype=np.float64) for t_s, dv in self.pushes if t0 - 1e-9 <= t_s < t1 - 1e-9]

    def segments(self) -> list[tuple[float, float, np.ndarray]]:
        """(start, end, command) of each command's span [s]."""
        starts = [t for t, _ in self.commands]
        ends = starts[1:] + [self.duration_s]
        return [(a, b, np.asarray(c, dtype=np.float64)) for (a, c), b in zip(self.commands, ends) if b > a]


EVENT_KINDS = ("command", "push")


def parse_script(data: dict, source: str = "script") -> CommandScript:
    """A :class:`CommandScript` from ``{"duration_s": T, "events": [{"t_s": t, "command": [3]} | {"t_s": t,
    "push": [2]}, ...]}``; a ValueError naming the bad entry otherwise."""
    unknown = sorted(set(data) - {"duration_s", "events"})
    if unknown:
        raise ValueError(f"{source}: unknown keys {unknown}; valid: ['duration_s', 'events']")
    duration = float(data.get("duration_s", 0.0))
    if not (duration > 0 and math.isfinite(duration)):
        raise ValueError(f"{source}: duration_s must be a positive number of seconds, got {data.get('duration_s')!r}")
    commands, pushes = [], []
    for i, event in enumerate(data.get("events") or []):
        kinds = [k for k in EVENT_KINDS if k in event]
        extra = sorted(set(event) - {"t_s", *EVENT_KINDS})
        if len(kinds) != 1 or extra or "t_s" not in event:
            raise ValueError(f"{source}: event {i} {dict(event)} must have t_s and one of {list(EVENT_KINDS)}")
        t = float(event["t_s"])
        if not 0.0 <= t < duration:
            raise ValueError(f"{source}: event {i} at t_s={t} is outside [0, duration_s={duration})")
        value = tuple(float(v) for v in event[kinds[0]])
        size = 3 if kinds[0] == "command" else 2
        if len(value) != size:
            raise ValueError(f"{source}: event {i} {kinds[0]} must have {size} numbers, got {list(value)}")
        (commands if kinds[0] == "command" else pushes).append((t, value))
    times = [t for t, _ in commands]
    if times != sorted(times) or len(set(times)) != len(times):
        raise ValueError(f"{source}: command times {times} must increase")
    return CommandScript(duration, tuple(commands), tuple(sorted(pushes)))


def load_script(path: str | Path) -> CommandScript:
    """The :class:`CommandScript` of a YAML file (see ``conf/deploy/commands.yaml``)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"command script {str(path)!r} does not exist")
    return parse_script(OmegaConf.to_container(OmegaConf.load(path), resolve=True), source=str(path))


# ---------------------------------------------------------------------------
# the scene
# ---------------------------------------------------------------------------
def scene_spec(model: str) -> mujoco.MjSpec:
    """The scene of ``model``: a contact preset of the project's Go1 (``fast``, ``menagerie``), or the path
    of an MJCF with Menagerie's names (its options and contacts kept, the project's flat floor added)."""
    if model in CONTACT_PRESETS:
        spec = build_spec(ModelConfig(contact=model))
    elif Path(model).suffix == ".xml" or Path(model).is_file():
        spec = load_user_spec(model)
        add_ground(spec, ModelConfig())
    else:
        raise ValueError(f"model={model!r} is neither a contact preset {sorted(CONTACT_PRESETS)} nor an MJCF file")
    _add_imu(spec)
    return spec


def build_scene(model: str, timestep: float | None = None) -> mujoco.MjModel:
    """:func:`scene_spec` compiled, with the physics step ``timestep`` [s] (None: the scene's own)."""
    spec = scene_spec(model)
    if timestep is not None:
        if not (timestep > 0 and math.isfinite(timestep)):
            raise ValueError(f"timestep must be a positive number of seconds, got {timestep!r}")
        spec.option.timestep = float(timestep)
    return spec.compile()


def _add_imu(spec: mujoco.MjSpec) -> None:
    """Gyro and orientation sensors of the trunk's ``imu`` site (added at the trunk origin when missing)."""
    if spec.body("trunk") is None:
        raise ValueError("the model has no body 'trunk' (Menagerie's name of the Go1's base)")
    if spec.site("imu") is None:
        spec.body("trunk").add_site(name="imu")
    site = mujoco.mjtObj.mjOBJ_SITE
    spec.add_sensor(name="imu_gyro", type=mujoco.mjtSensor.mjSENS_GYRO, objtype=site, objname="imu")
    spec.add_sensor(name="imu_quat", type=mujoco.mjtSensor.mjSENS_FRAMEQUAT, objtype=site, objname="imu")


def substeps(model: mujoco.MjModel, control_dt: float) -> int:
    """Physics steps per controller step; a ValueError unless the timestep divides ``control_dt``."""
    n = int(round(control_dt / model.opt.timestep))
    if n < 1 or abs(n * model.opt.timestep - control_dt) > 1e-9:
        raise ValueError(f"timestep {model.opt.timestep:g} s does not divide the controller's {control_dt:g} s step")
    return n


# ---------------------------------------------------------------------------
# the robot: driver readings, the joint PD, the truth
# ---------------------------------------------------------------------------
def _ids(model: mujoco.MjModel, kind: mujoco.mjtObj, names: Sequence[str], what: str) -> np.ndarray:
    ids = [mujoco.mj_name2id(model, kind, n) for n in names]
    missing = [n for n, i in zip(names, ids) if i < 0]
    if missing:
        raise ValueError(f"the model has no {what} {missing} (Menagerie's names; expected {list(names)})")
    return np.array(ids)


class Robot:
    """One Go1 in ``model``: the drivers' readings, the joint PD, and the simulator's truth for the metrics.

    ``joints`` are the controller's joint names in its order; ``kp`` [N m / rad], ``kd`` [N m s / rad];
    ``torque_limits`` [N m] per joint kind (hip, thigh, calf). Switches ``model``'s actuators off.
    """

    def __init__(self, model: mujoco.MjModel, joints: Sequence[str], kp: float = 75.0, kd: float = 1.5,
                 torque_limits: dict[str, float] | None = None):
        limits = dict(TORQUE_LIMITS if torque_limits is None else torque_limits)
        kinds = [name.split("_")[1] for name in joints]
        missing = sorted(set(kinds) - set(limits))
        if missing:
            raise ValueError(f"torque_limits has no entry for {missing}; give {sorted(set(kinds))} [N m]")
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION  # the PD below is the motor driver
        self.model, self.data = model, mujoco.MjData(model)
        self.kp, self.kd = float(kp), float(kd)
        jid = _ids(model, mujoco.mjtObj.mjOBJ_JOINT, joints, "joints")
        self.qadr, self.dadr = model.jnt_qposadr[jid], model.jnt_dofadr[jid]
        self.q_low, self.q_high = model.jnt_range[jid, 0], model.jnt_range[jid, 1]
        self.tau_max = np.array([limits[k] for k in kinds], dtype=np.float64)
        self.trunk = model.body("trunk").id
        root = model.body_jntadr[self.trunk]
        if root < 0 or model.jnt_type[root] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError("the body 'trunk' must have a free joint (the floating base)")
        self.root_q, self.root_v = model.jnt_qposadr[root], model.jnt_dofadr[root]
        self.feet = _ids(model, mujoco.mjtObj.mjOBJ_GEOM, LEG_NAMES, "foot geoms")
        fall_bodies = _ids(model, mujoco.mjtObj.mjOBJ_BODY, FALL_BODIES, "bodies")
        self.floor = model.geom_bodyid == 0  # every geom of the world body
        self.falls_on = np.isin(model.geom_bodyid, fall_bodies)
        gyro, quat = model.sensor("imu_gyro"), model.sensor("imu_quat")
        self.gyro_adr, self.quat_adr = int(gyro.adr[0]), int(quat.adr[0])

    def spawn(self, height: float, pose: Sequence[float]) -> None:
        """At rest, trunk level at ``height`` [m] above the origin, joints at ``pose`` (12 [rad])."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self.root_q:self.root_q + 7] = [0.0, 0.0, float(height), 1.0, 0.0, 0.0, 0.0]
        d.qpos[self.qadr] = np.asarray(pose, dtype=np.float64)
        mujoco.mj_forward(m, d)

    def readings(self) -> dict[str, np.ndarray]:
        """What the drivers report now (the controller's inputs but the command)."""
        d = self.data
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, d.sensordata[self.quat_adr:self.quat_adr + 4])
        return {"ang_vel": d.sensordata[self.gyro_adr:self.gyro_adr + 3].copy(),
                "gravity": -rot.reshape(3, 3)[2],  # R^T (0, 0, -1): the world's down in the IMU frame
                "joint_pos": d.qpos[self.qadr].copy(), "joint_vel": d.qvel[self.dadr].copy(),
                "foot_contact": self.foot_contact().astype(np.float64)}

    def _floor_partners(self) -> np.ndarray:
        """The non-floor geom of every contact with the floor."""
        g = self.data.contact.geom[: self.data.ncon]
        a, b = g[:, 0], g[:, 1]
        other = np.where(self.floor[a], b, np.where(self.floor[b], a, -1))
        return other[other >= 0]

    def foot_contact(self) -> np.ndarray:
        """(4,) bool, legs FR, FL, RR, RL: the foot touches the floor."""
        return np.isin(self.feet, self._floor_partners())

    def fallen(self) -> bool:
        """The trunk, a hip or a thigh touches the floor (the evaluation's fall)."""
        return bool(self.falls_on[self._floor_partners()].any())

    def step(self, targets: np.ndarray, n_substeps: int) -> None:
        """Hold the PD targets (12 [rad]) for ``n_substeps`` physics steps, then refresh the readings."""
        m, d = self.model, self.data
        target = np.clip(np.asarray(targets, dtype=np.float64), self.q_low, self.q_high)
        for _ in range(n_substeps):
            tau = self.kp * (target - d.qpos[self.qadr]) - self.kd * d.qvel[self.dadr]
            d.qfrc_applied[self.dadr] = np.clip(tau, -self.tau_max, self.tau_max)
            mujoco.mj_step(m, d)
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            raise FloatingPointError(f"the simulation blew up at t = {d.time:.3f} s")
        mujoco.mj_forward(m, d)  # contacts and sensors of the new state

    def push(self, dv_xy: np.ndarray) -> None:
        """Add ``dv_xy`` [m/s] (world frame) to the trunk velocity."""
        self.data.qvel[self.root_v:self.root_v + 2] += dv_xy
        mujoco.mj_forward(self.model, self.data)

    def truth(self) -> dict[str, np.ndarray]:
        """Simulator truth for the metrics: body-frame velocities, height above z = 0, quaternion, feet, and the
        actuators' mechanical power over the robot's weight (``specific_power``, m/s)."""
        d, m = self.data, self.model
        power = float(np.abs(d.actuator_force * d.actuator_velocity).sum())
        rot = d.xmat[self.trunk].reshape(3, 3)  # trunk -> world
        feet_w = d.geom_xpos[self.feet].copy()
        return {"lin_vel": rot.T @ d.qvel[self.root_v:self.root_v + 3],
                "ang_vel": d.qvel[self.root_v + 3:self.root_v + 6].copy(),
                "height": float(d.qpos[self.root_q + 2]), "quat": d.qpos[self.root_q + 3:self.root_q + 7].copy(),
                "contact": self.foot_contact(), "foot_w": feet_w, "foot_b": (feet_w - d.xpos[self.trunk]) @ rot,
                "specific_power": power / (float(m.body_mass.sum()) * M.GRAVITY)}


# ---------------------------------------------------------------------------
# the loop and its metrics
# ---------------------------------------------------------------------------
@dataclasses.dataclass
class Trajectory:
    """One run: the evaluation's :class:`Rollout` (one robot), the state and the targets of every step."""

    rollout: Rollout
    qpos: np.ndarray  # (T + 1, nq) at t = 0, dt, 2 dt, ...
    targets: np.ndarray  # (T, 12) the controller's outputs [rad]
    fall_time_s: float | None  # the first fall, None if none


def run(controller, robot: Robot, script: CommandScript, control_dt: float,
        on_step: Callable[[int, mujoco.MjData], None] | None = None) -> Trajectory:
    """Drive ``robot`` with ``controller`` through ``script`` from its current state (an episode start).

    ``on_step(k, data)`` is called after each step ``k`` (e.g. to render a frame).
    """
    n_sub = substeps(robot.model, control_dt)
    steps = int(round(script.duration_s / control_dt))
    controller.reset()
    rows: dict[str, list] = {k: [] for k in ("commands", "lin_vel", "ang_vel", "height", "quat", "contact",
                                             "foot_w", "foot_b", "specific_power", "alive")}
    qpos, targets = [robot.data.qpos.copy()], []
    alive, fall_time = True, None
    for k in range(steps):
        t = k * control_dt
        command = script.command_at(t)
        inputs = {"commands": command, **robot.readings()}
        with torch.no_grad():
            out = controller(*[torch.as_tensor(inputs[n], dtype=torch.float32) for n in READINGS])
        targets.append(out.numpy().astype(np.float64))
        robot.step(targets[-1], n_sub)
        if alive and robot.fallen():
            alive, fall_time = False, (k + 1) * control_dt
        for key, value in {"commands": command, **robot.truth(), "alive": alive}.items():
            rows[key].append(value)
        qpos.append(robot.data.qpos.copy())
        for dv in script.pushes_between(t, t + control_dt):
            robot.push(dv)
        if on_step is not None:
            on_step(k, robot.data)
    return Trajectory(_rollout(rows, control_dt, alive), np.stack(qpos), np.stack(targets), fall_time)


def _rollout(rows: dict[str, list], dt: float, survived: bool) -> Rollout:
    """The recorded rows as a one-robot :class:`Rollout` (no planner baseline or phase: ``foot_des_b`` and
    ``phase`` are nan)."""
    arr = {k: np.stack([np.asarray(v) for v in values])[:, None] for k, values in rows.items()}
    pitch, roll = M.pitch_roll_from_quat(arr.pop("quat"))
    return Rollout(dt=dt, pitch=pitch, roll=roll, foot_des_b=np.full_like(arr["foot_b"], np.nan),
                   phase=np.full(arr["alive"].shape, np.nan), survived=np.array([survived]), **arr)


def channel_tracking(r: Rollout) -> dict[str, dict[str, float]]:
    """:func:`~synloco.eval.metrics.tracking_stats` of v_x, v_y [m/s] and w_z [rad/s] over the alive samples."""
    v = r.alive
    if not v.any():
        return {c: dict.fromkeys(("mean", "std", "mae", "rmse"), float("nan")) for c in TRACKING_CHANNELS}
    return {c: M.tracking_stats(getattr(r, field)[..., i][v], r.commands[..., i][v])
            for c, (field, i) in TRACKING_CHANNELS.items()}


def summarise(traj: Trajectory, script: CommandScript, transient_s: float = 1.0) -> dict:
    """Falls, and per command segment (its first ``transient_s`` [s] dropped) tracking on every channel,
    trunk states and gait (the evaluation's :func:`~synloco.evaluate.trunk_stats` and
    :func:`~synloco.evaluate.gait_summary`)."""
    r = traj.rollout
    segments = []
    for start, end, command in script.segments():
        seconds = end - start - transient_s
        entry = {"t_s": [start, end], "command": command.tolist(), "pushes": len(script.pushes_between(start, end))}
        if seconds >= r.dt:
            w = r.after(start + transient_s).head(seconds)
            entry.update(samples_s=float(w.alive_steps()[0] * r.dt), tracking=channel_tracking(w),
                         trunk=trunk_stats(w), gait=gait_summary(w))
        segments.append(entry)
    return {"duration_s": script.duration_s, "survival_rate": M.survival_rate(~r.alive),
            "fall_time_s": traj.fall_time_s, "transient_s": transient_s, "segments": segments}
