"""The project's own Unitree Go1 scene, built with ``mujoco.MjSpec``.

Dimensions and inertials are Unitree's published values (as in the
``unitree_ros`` URDF and MuJoCo Menagerie's ``go1.xml``); collision geometry is
primitives only. Actuation follows SYNLOCO Sec. IV ("Joint PD controllers ...
K_p = 75, K_d = 1.5"): MuJoCo ``position`` actuators with ``kp`` and ``kv`` run
``tau = Kp (s - q) - Kd qdot`` inside every ``mj_step`` (docs/paper_readings.md Sec. 1), clipped
to the Go1 motor limits (23.7 N m hip/thigh, 35.55 N m calf).

The public entry point is :func:`build_scene`, which returns the exact compiled
``mujoco.MjModel`` that the envs step::

    >>> from synloco.envs.go1_model import ModelConfig, build_scene
    >>> model = build_scene(ModelConfig(contact="fast", ground="flat"))
    >>> model.nu, model.opt.timestep
    (12, 0.005)
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from pathlib import Path
from typing import Sequence

import mujoco
import numpy as np

from synloco.keys import JOINT_NAMES, LEG_NAMES
from synloco.modules.kinematics import FOOT_RADIUS

# ---- published Go1 geometry (m) and inertials (kg, kg m^2) ---------------
HIP_OFFSET = (0.1881, 0.04675, 0.0)  # trunk -> hip joint, signs per leg
THIGH_OFFSET = 0.08  # hip -> thigh joint, lateral (+ left, - right)
THIGH_LENGTH = 0.213  # thigh -> calf joint
CALF_LENGTH = 0.213  # calf joint -> foot centre

TRUNK_INERTIAL = dict(
    pos=(0.0223, 0.002, -0.0005), quat=(-0.00342088, 0.705204, 0.000106698, 0.708996),
    mass=5.204, diaginertia=(0.0716565, 0.0630105, 0.0168101))
HIP_INERTIAL = dict(  # right-front; mirrored per leg below
    pos=(-0.0049166, 0.00762615, -8.865e-05), mass=0.68,
    diaginertia=(0.000734064, 0.000468438, 0.000398719))
HIP_QUATS = {"FR": (0.507341, 0.514169, 0.495027, 0.482891),
             "FL": (0.482891, 0.495027, 0.514169, 0.507341),
             "RR": (0.495027, 0.482891, 0.507341, 0.514169),
             "RL": (0.514169, 0.507341, 0.482891, 0.495027)}
THIGH_INERTIAL = dict(pos=(-0.00304722, 0.019315, -0.0305004), mass=1.009,
                      diaginertia=(0.00478717, 0.00460903, 0.000709268))
THIGH_QUAT_RIGHT = (0.65243, -0.0272313, 0.0775126, 0.753383)
THIGH_QUAT_LEFT = (0.753383, 0.0775126, -0.0272313, 0.65243)
CALF_INERTIAL = dict(pos=(0.00429862, 0.000976676, -0.146197),
                     quat=(0.691246, 0.00357467, 0.00511118, 0.722592),
                     mass=0.195862, diaginertia=(0.00149767, 0.00148468, 3.58427e-05))

# ---- joints: (axis, range rad, damping N m s/rad, torque limit N m) -------
JOINT_KINDS = {
    "hip": dict(axis=(1, 0, 0), range=(-0.863, 0.863), damping=1.0, torque=23.7),
    "thigh": dict(axis=(0, 1, 0), range=(-0.686, 4.501), damping=2.0, torque=23.7),
    "calf": dict(axis=(0, 1, 0), range=(-2.818, -0.888), damping=2.0, torque=35.55),
}
ARMATURE = 0.01  # kg m^2
FRICTIONLOSS = 0.2  # N m
DEFAULT_JOINT_POS = np.array([0.0, 0.9, -1.8] * 4)  # Menagerie "home" [rad]
HOME_HEIGHT = 0.27  # Menagerie "home" trunk height [m]

# ---- contact presets (DEVELOPERS.md: "train fast, evaluate under both") ---
CONTACT_PRESETS = {
    "menagerie": dict(cone=mujoco.mjtCone.mjCONE_ELLIPTIC, impratio=100.0, foot_condim=6),
    "fast": dict(cone=mujoco.mjtCone.mjCONE_PYRAMIDAL, impratio=1.0, foot_condim=3),
}
# "tilted": the floor on a mocap body, so each simulation of a batch has its own tilt, drawn per episode
# by the task (TaskConfig.slope_prob, slope_deg_range); level until it draws one
GROUND_TYPES = ("flat", "slope", "soft", "tilted")
MAX_SLOPE_DEG = 45.0  # |slope_deg| beyond this is not a ground a quadruped can stand on


@dataclasses.dataclass
class PayloadConfig:
    """A point-like box of ``mass`` kg welded to the trunk, its centre of mass at ``pos`` (trunk frame, m).

    The paper's 11 kg test (Sec. V-B): 4.5 kg under, 6.5 kg on top of the trunk,
    e.g. ``PayloadConfig(4.5, (0, 0, -0.07))`` and ``PayloadConfig(6.5, (0, 0, 0.07))``.
    """

    mass: float
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size: tuple[float, float, float] = (0.08, 0.05, 0.015)  # half sizes, visual/collision [m]


@dataclasses.dataclass
class ModelConfig:
    """Options of the compiled scene. All fields are plain values (Hydra friendly)."""

    contact: str = "fast"  # one of CONTACT_PRESETS
    # friction-to-normal impedance ratio over the preset's (None: the preset's). Under "fast" (1) a standing
    # Go1 creeps down 10 deg at 0.14 m/s; 100 cuts it to 0.013 m/s (benchmarks/slope_contacts.py)
    impratio: float | None = None
    # MuJoCo's no-slip post-solver sweeps (0: off). 2 hold a standing Go1 on 10 deg under "fast" without
    # stiffening the feet's normal contact as impratio does, at about 0.8 of the stepping speed
    noslip_iterations: int = 0
    ground: str = "flat"  # one of GROUND_TYPES
    slope_deg: float = 10.0  # ground="slope": tilt about y; > 0 rises along +x [deg]
    soft_solref: tuple[float, float] = (0.05, 0.6)  # ground="soft": (time const s, damp ratio)
    soft_solimp: tuple[float, float, float] = (0.5, 0.9, 0.03)
    foot_friction: float = 0.8  # sliding friction coefficient of the feet
    added_trunk_mass: float = 0.0  # [kg], added to 5.204 kg
    payloads: tuple[PayloadConfig, ...] = ()
    kp: float = 75.0  # N m / rad (paper Sec. IV)
    kd: float = 1.5  # N m s / rad (paper Sec. IV)
    timestep: float = 0.005  # s (200 Hz, paper Sec. IV)
    mjcf_path: str | None = None  # a user's Go1 MJCF with Menagerie's names

    def validate(self) -> None:
        _check_choice("contact preset", self.contact, CONTACT_PRESETS)
        _check_choice("ground type", self.ground, GROUND_TYPES)
        if not (self.timestep > 0 and math.isfinite(self.timestep)):
            raise ValueError(f"timestep must be a positive number of seconds, got {self.timestep!r}")
        from synloco.guards import POSITIVE, Range

        Range(-MAX_SLOPE_DEG, MAX_SLOPE_DEG).check("slope_deg", self.slope_deg)
        POSITIVE.check("foot_friction", self.foot_friction)
        if self.impratio is not None:
            POSITIVE.check("impratio", self.impratio)
        Range(0, 100, integer=True).check("noslip_iterations", self.noslip_iterations)
        POSITIVE.check("kp", self.kp)
        Range(0, None).check("kd", self.kd)
        Range(-TRUNK_INERTIAL["mass"], None, low_open=True).check("added_trunk_mass (trunk mass must stay > 0 kg)",
                                                                 self.added_trunk_mass)


def _check_choice(what: str, value: str, valid) -> None:
    if value not in valid:
        hint = difflib.get_close_matches(str(value), list(valid), n=1)
        extra = f" Did you mean {hint[0]!r}?" if hint else ""
        raise ValueError(f"Unknown {what} {value!r}; valid choices: {sorted(valid)}.{extra}")


# ---------------------------------------------------------------------------
# robot
# ---------------------------------------------------------------------------
def _leg_signs(leg: str) -> tuple[float, float]:
    """(x sign, y sign) of a leg's hip: front +x, left +y."""
    return (1.0 if leg[0] == "F" else -1.0), (1.0 if leg[1] == "L" else -1.0)


def _add_capsule(body, fromto, radius, name=""):
    g = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[radius, 0, 0])
    g.fromto = list(fromto)
    return g


def build_robot_spec() -> mujoco.MjSpec:
    """The Go1 robot alone (no floor, no options), as an editable ``MjSpec``."""
    spec = mujoco.MjSpec()
    spec.modelname = "synloco_go1"
    spec.compiler.autolimits = True
    spec.compiler.degree = False  # all angles below are radians
    trunk = spec.worldbody.add_body(name="trunk", pos=[0, 0, 0.445])
    trunk.add_freejoint(name="root")
    trunk.explicitinertial = True
    trunk.ipos = list(TRUNK_INERTIAL["pos"])
    trunk.iquat = list(TRUNK_INERTIAL["quat"])
    trunk.mass = TRUNK_INERTIAL["mass"]
    trunk.inertia = list(TRUNK_INERTIAL["diaginertia"])
    box = mujoco.mjtGeom.mjGEOM_BOX
    cyl = mujoco.mjtGeom.mjGEOM_CYLINDER
    y_cyl = [0.7071067811865476, 0, 0.7071067811865476, 0]  # cylinder along x
    trunk.add_geom(name="trunk_box", type=box, size=[0.125, 0.04, 0.057])
    trunk.add_geom(name="trunk_cyl_r", type=cyl, size=[0.058, 0.125, 0], pos=[0, -0.04, 0], quat=y_cyl)
    trunk.add_geom(name="trunk_cyl_l", type=cyl, size=[0.058, 0.125, 0], pos=[0, 0.04, 0], quat=y_cyl)
    trunk.add_geom(name="head_box", type=box, size=[0.005, 0.06, 0.05], pos=[0.25, 0, 0])
    cap = mujoco.mjtGeom.mjGEOM_CAPSULE
    x_cap = [0.7071067811865476, 0.7071067811865476, 0, 0]  # capsule along y
    for side in (1, -1):
        trunk.add_geom(type=cap, size=[0.009, 0.035, 0], pos=[0.25, side * 0.06, -0.01])
    trunk.add_geom(type=cap, size=[0.01, 0.06, 0], pos=[0.25, 0, -0.05], quat=x_cap)
    trunk.add_geom(type=cap, size=[0.021, 0.052, 0], pos=[0.255, 0, 0.0355], quat=x_cap)
    trunk.add_site(name="imu", pos=[0, 0, 0])
    trunk.add_camera(name="tracking", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                     pos=[0, -1.0, 0.8], xyaxes=[1, 0, 0, 0, 1, 1])

    for leg in LEG_NAMES:
        sx, sy = _leg_signs(leg)
        hip = trunk.add_body(name=f"{leg}_hip", pos=[sx * HIP_OFFSET[0], sy * HIP_OFFSET[1], 0])
        hip.explicitinertial = True
        hip.ipos = [sx * HIP_INERTIAL["pos"][0], -sy * HIP_INERTIAL["pos"][1], HIP_INERTIAL["pos"][2]]
        hip.iquat = list(HIP_QUATS[leg])
        hip.mass = HIP_INERTIAL["mass"]
        hip.inertia = list(HIP_INERTIAL["diaginertia"])
        _add_joint(hip, f"{leg}_hip_joint", "hip")
        x_cyl = [0.7071067811865476, 0.7071067811865476, 0, 0]  # cylinder along y
        hip.add_geom(name=f"{leg}_hip_outer", type=cyl, size=[0.046, 0.02, 0],
                     pos=[0, sy * 0.045, 0], quat=x_cyl)
        hip.add_geom(name=f"{leg}_hip_rim", type=cyl, size=[0.031, 0.02, 0],
                     pos=[0, sy * 0.065, 0], quat=x_cyl)
        if sx < 0:
            hip.add_geom(name=f"{leg}_hip_inner", type=cyl, size=[0.046, 0.02, 0], quat=x_cyl)

        thigh = hip.add_body(name=f"{leg}_thigh", pos=[0, sy * THIGH_OFFSET, 0])
        thigh.explicitinertial = True
        ti = THIGH_INERTIAL
        thigh.ipos = [ti["pos"][0], -sy * ti["pos"][1], ti["pos"][2]]
        thigh.iquat = list(THIGH_QUAT_LEFT if sy > 0 else THIGH_QUAT_RIGHT)
        thigh.mass = ti["mass"]
        thigh.inertia = list(ti["diaginertia"])
        _add_joint(thigh, f"{leg}_thigh_joint", "thigh")
        _add_capsule(thigh, (-0.02, 0, 0, -0.02, 0, -0.16), 0.015, f"{leg}_thigh_back")
        _add_capsule(thigh, (0, 0, 0, -0.02, 0, -0.1), 0.015, f"{leg}_thigh_front")
        _add_capsule(thigh, (-0.02, 0, -0.16, 0, 0, -0.2), 0.015, f"{leg}_thigh_knee")

        calf = thigh.add_body(name=f"{leg}_calf", pos=[0, 0, -THIGH_LENGTH])
        calf.explicitinertial = True
        ci = CALF_INERTIAL
        calf.ipos, calf.iquat = list(ci["pos"]), list(ci["quat"])
        calf.mass, calf.inertia = ci["mass"], list(ci["diaginertia"])
        _add_joint(calf, f"{leg}_calf_joint", "calf")
        _add_capsule(calf, (0, 0, 0, 0.02, 0, -0.13), 0.01, f"{leg}_calf_upper")
        _add_capsule(calf, (0.02, 0, -0.13, 0, 0, -0.2), 0.01, f"{leg}_calf_lower")
        foot = calf.add_geom(name=leg, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[FOOT_RADIUS, 0, 0],
                             pos=[0, 0, -CALF_LENGTH], priority=1)
        foot.solimp = [0.015, 1, 0.031, 0.5, 2]
        calf.add_site(name=leg, pos=[0, 0, -CALF_LENGTH], size=[FOOT_RADIUS, 0, 0])

    for leg in LEG_NAMES:
        for kind in ("hip", "thigh", "calf"):
            act = spec.add_actuator(name=f"{leg}_{kind}", target=f"{leg}_{kind}_joint",
                                    trntype=mujoco.mjtTrn.mjTRN_JOINT)
            act.set_to_position(kp=100.0)  # gains set by _apply_options
            lim = JOINT_KINDS[kind]
            act.ctrlrange = list(lim["range"])
            act.forcerange = [-lim["torque"], lim["torque"]]
    for g in spec.geoms:
        g.margin = 0.001
        g.friction = [0.6, 0.005, 0.0001]
        g.condim = 1
    return spec


def _add_joint(body, name: str, kind: str) -> None:
    k = JOINT_KINDS[kind]
    body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(k["axis"]),
                   range=list(k["range"]), damping=k["damping"], armature=ARMATURE,
                   frictionloss=FRICTIONLOSS)


def load_user_spec(path: str | Path) -> mujoco.MjSpec:
    """A user's Go1 MJCF (Menagerie's joint, actuator and foot names), meshes discarded.

    Visual mesh geoms (``contype = conaffinity = 0``) are dropped so the model
    compiles without its mesh files; a floor or light it defines is removed so
    the project adds its own ground.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"Go1 MJCF {str(path)!r} does not exist")
    spec = mujoco.MjSpec.from_file(str(path))
    for g in list(spec.geoms):
        if g.type == mujoco.mjtGeom.mjGEOM_MESH or g.parent.name == "world":
            spec.delete(g)
    for mesh in list(spec.meshes):
        spec.delete(mesh)
    for key in list(spec.keys):
        spec.delete(key)
    joints = [j.name for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_HINGE]
    _check_names("joint", joints, JOINT_NAMES, path)
    acts = [a.name for a in spec.actuators]
    _check_names("actuator", acts, [n[: -len("_joint")] for n in JOINT_NAMES], path)
    geoms = [g.name for g in spec.geoms]
    _check_names("foot geom", geoms, LEG_NAMES, path, exact=False)
    for leg in LEG_NAMES:
        if spec.site(leg) is None:
            calf = spec.body(f"{leg}_calf")
            foot = spec.geom(leg)
            calf.add_site(name=leg, pos=list(foot.pos), size=[FOOT_RADIUS, 0, 0])
    return spec


def _check_names(what, found: Sequence[str], expected: Sequence[str], path, exact=True) -> None:
    extra = [n for n in found if n not in expected] if exact else []
    missing = [n for n in expected if n not in found]
    if missing or extra:
        raise ValueError(
            f"{path}: {what} names must be Menagerie's {list(expected)}; "
            f"missing {missing}, unexpected {extra}")


# ---------------------------------------------------------------------------
# scene
# ---------------------------------------------------------------------------
def ground_gradient(cfg: ModelConfig) -> np.ndarray:
    """(2,) the floor's height gradient: the ground's height at world ``xy`` is ``ground_gradient . xy`` [m]
    (a ``tilted`` floor is level in the model; the task tilts each robot's, :func:`tilt_quat`)."""
    if cfg.ground == "slope":
        return np.array([math.tan(math.radians(cfg.slope_deg)), 0.0])
    return np.zeros(2)


def tilt_quat(slope_deg: np.ndarray, uphill: np.ndarray) -> np.ndarray:
    """(..., 4) orientations (w, x, y, z) of a plane through the origin that rises by ``slope_deg`` [deg]
    along the horizontal direction at angle ``uphill`` [rad] from +x: a rotation by the slope about
    ``u x z``, u = (cos uphill, sin uphill, 0). Its height at ``xy`` is ``tan(slope) * (u . xy)``."""
    half = np.radians(slope_deg) / 2.0
    s = np.sin(half)
    return np.stack([np.cos(half), s * np.sin(uphill), -s * np.cos(uphill), np.zeros_like(half)], -1)


def add_ground(spec: mujoco.MjSpec, cfg: ModelConfig) -> None:
    """The floor of ``cfg.ground`` (a plane through the origin, friction 1 as Menagerie's scene) and a light.

    A ``tilted`` floor is the plane on a mocap body named ``floor``: its orientation is state
    (``mocap_quat``), so every simulation of a batch can stand on its own slope."""
    parent = spec.worldbody.add_body(name="floor", mocap=True) if cfg.ground == "tilted" else spec.worldbody
    floor = parent.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE,
                            size=[0, 0, 0.05], rgba=[0.35, 0.45, 0.55, 1])
    floor.friction = [1.0, 0.005, 0.0001]
    floor.condim = 3
    if cfg.ground == "slope":
        floor.quat = tilt_quat(np.float64(cfg.slope_deg), np.float64(0.0)).tolist()  # rises along +x
    elif cfg.ground == "soft":
        floor.solref = list(cfg.soft_solref)
        floor.solimp = [*cfg.soft_solimp, 0.5, 2]
    spec.worldbody.add_light(name="sun", pos=[0, 0, 3], dir=[0, 0, -1],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)


def _add_sensors(spec: mujoco.MjSpec) -> None:
    """Contact sensors read by the task (SENSOR_LAYOUT order), against the ``floor`` geom."""
    found = [1, 1, 1]  # data = "found" (bit 0), reduce = mindist, num = 1: value = #contacts

    def contact(name, objtype, objname, reftype, refname):
        s = spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_CONTACT,
                            objtype=objtype, objname=objname, reftype=reftype, refname=refname)
        s.intprm = found
        s.dim = 1

    geom, body = mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_BODY
    for leg in LEG_NAMES:
        contact(f"{leg}_ground", geom, leg, geom, "floor")
    pairs = [(a, b) for i, a in enumerate(LEG_NAMES) for b in LEG_NAMES[i + 1:]]
    for a, b in pairs:
        contact(f"{a}_{b}_touch", geom, a, geom, b)
    contact("trunk_ground", body, "trunk", geom, "floor")
    for leg in LEG_NAMES:
        for part in ("hip", "thigh"):
            contact(f"{leg}_{part}_ground", body, f"{leg}_{part}", geom, "floor")


def sensor_layout() -> dict[str, slice]:
    """Columns of ``sensordata`` written by :func:`_add_sensors`."""
    return {"foot_ground": slice(0, 4), "foot_foot": slice(4, 10),
            "trunk_ground": slice(10, 11), "leg_ground": slice(11, 19)}


def _apply_options(spec: mujoco.MjSpec, cfg: ModelConfig) -> None:
    preset = CONTACT_PRESETS[cfg.contact]
    spec.option.timestep = cfg.timestep
    spec.option.cone = preset["cone"]
    spec.option.impratio = preset["impratio"] if cfg.impratio is None else cfg.impratio
    spec.option.noslip_iterations = int(cfg.noslip_iterations)
    for a in spec.actuators:
        a.set_to_position(kp=cfg.kp, kv=cfg.kd)
        name = a.name.split("_")[-1]
        lim = JOINT_KINDS[name]
        a.ctrlrange = list(lim["range"])
        a.forcerange = [-lim["torque"], lim["torque"]]
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    for leg in LEG_NAMES:
        foot = spec.geom(leg)
        foot.condim = preset["foot_condim"]
        foot.friction = [cfg.foot_friction, 0.02, 0.01]
    trunk = spec.body("trunk")
    trunk.mass = trunk.mass + cfg.added_trunk_mass
    for i, p in enumerate(cfg.payloads):
        if p.mass <= 0:
            raise ValueError(f"payload {i} mass must be > 0 kg, got {p.mass!r}")
        body = trunk.add_body(name=f"payload{i}", pos=list(p.pos))
        body.explicitinertial = True
        body.ipos, body.iquat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]  # unset, MjSpec puts the CoM at pos again
        body.mass = p.mass
        sx, sy, sz = p.size
        body.inertia = [p.mass / 3 * (sy**2 + sz**2), p.mass / 3 * (sx**2 + sz**2),
                        p.mass / 3 * (sx**2 + sy**2)]
        body.add_geom(name=f"payload{i}", type=mujoco.mjtGeom.mjGEOM_BOX, size=list(p.size),
                      contype=0, conaffinity=0, rgba=[0.8, 0.3, 0.2, 1], mass=0)


def build_spec(cfg: ModelConfig = ModelConfig()) -> mujoco.MjSpec:
    """The full scene as an ``MjSpec`` (robot, ground, sensors, options, home key)."""
    cfg.validate()
    spec = load_user_spec(cfg.mjcf_path) if cfg.mjcf_path else build_robot_spec()
    add_ground(spec, cfg)
    _add_sensors(spec)
    _apply_options(spec, cfg)
    qpos = np.concatenate([[0, 0, HOME_HEIGHT, 1, 0, 0, 0], DEFAULT_JOINT_POS])
    spec.add_key(name="home", qpos=qpos.tolist(), ctrl=DEFAULT_JOINT_POS.tolist())
    return spec


def build_scene(cfg: ModelConfig = ModelConfig()) -> mujoco.MjModel:
    """Compile the Go1 scene the envs step, for the options in ``cfg``.

    Raises ``ValueError`` naming the bad value and the valid ones for an unknown
    contact preset or ground type, or a user MJCF with non-Menagerie names.
    """
    return build_spec(cfg).compile()
