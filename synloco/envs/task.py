"""The Go1 locomotion task of SYNLOCO, written once over arrays of N robots.

Both the dm-control task (:mod:`synloco.envs.dm_task`, N = 1) and the batched
TorchRL env (:mod:`synloco.envs.batched`) drive this class through a physics
backend (:mod:`synloco.envs.backends`); neither re-implements any of it.

One policy step (SYNLOCO Sec. IV, docs/paper_readings.md Sec. 1, 4, 6):

1. :meth:`Go1Task.apply_action`: ``q = q_base + action_scale * a`` (residual
   hook: ``q_base`` is the planner's ``q_CPG`` or the default pose), then the
   first-order filter ``s_t = 0.7 q_t + 0.3 s_{t-1}`` -> actuator targets.
2. the backend runs ``n_substeps`` physics steps (the PD runs in ``mj_step``).
3. :meth:`Go1Task.after_physics`: blow-up check, every reward input
   (:data:`synloco.keys`), termination, time limit, then velocity pushes and
   command resampling for the next step.
4. :meth:`Go1Task.observation`: the noisy, scaled policy observation.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from synloco import keys as K
from synloco.envs.go1_model import (CONTACT_PRESETS, DEFAULT_JOINT_POS, MAX_SLOPE_DEG, ModelConfig, ground_gradient,
                                     sensor_layout, tilt_quat)
from synloco.guards import NON_NEGATIVE, POSITIVE, Range, require_finite
from synloco.modules.kinematics import foot_positions, leg_odometry

TERMINATION_CONTACTS = ("trunk", "non_foot")


@dataclasses.dataclass
class TaskConfig:
    """Task parameters; the paper's values unless noted (docs/paper_readings.md Sec. 1, 4, 6)."""

    n_substeps: int = 4  # physics steps per policy step (200 Hz / 50 Hz)
    episode_length_s: float = 20.0  # time limit, reported as truncation
    action_scale: float = 0.25  # rad per unit action [resolved: legged_gym value]
    filter_alpha: float = 0.7  # s_t = alpha q_t + (1 - alpha) s_{t-1}
    # commands, uniform, resampled every command_resample_s
    vx_range: tuple[float, float] = (-1.0, 1.0)  # m/s
    vy_range: tuple[float, float] = (-1.0, 1.0)  # m/s
    wz_range: tuple[float, float] = (-1.0, 1.0)  # rad/s
    command_resample_s: float = 10.0
    # heading commands (legged_gym's heading_command; not in the paper): this share of the command draws
    # gets a target heading uniform in [-pi, pi) instead of a w*_z, and w*_z = clip(heading_gain * the
    # heading error) every step within wz_range, so the robot turns to the heading and then holds it
    heading_prob: float = 0.0
    heading_gain: float = 0.5  # [1/s]
    # spawn: in the air, default pose, small randomisation
    spawn_height: float = 0.35  # m above the terrain
    spawn_joint_noise: float = 0.05  # rad, uniform +-
    spawn_yaw_range: float = math.pi  # rad, uniform +-
    termination: str = "trunk"  # "trunk" or "non_foot" touching the ground
    # domain randomisation (docs/paper_readings.md Sec. 6)
    randomize: bool = True
    trunk_mass_range: tuple[float, float] = (-1.0, 1.0)  # kg added at each reset
    friction_range: tuple[float, float] = (0.5, 1.25)  # foot friction coefficient
    push_interval_s: float = 15.0  # 0 disables pushes
    push_max_vel: float = 1.8  # m/s, instant change of trunk v_xy in [-max, max]
    # each episode's push times shift by one uniform draw in [-jitter, +jitter] s. The planner restarts at
    # phase 0 with every episode, so with 0 every push lands at the same gait phase (at 1.5 Hz, every 5 s
    # or 15 s: two phases half a cycle apart); 2 * jitter a whole number of gait periods spreads them evenly
    push_jitter_s: float = 1.0
    # slopes (an extension: the paper trains on flat ground and tests 10 deg slopes, Sec. V-B). With the
    # model's ground "tilted", each episode's floor is tilted with probability slope_prob, by an angle
    # uniform in slope_deg_range, rising towards a direction uniform in [-pi, pi)
    slope_prob: float = 0.0
    slope_deg_range: tuple[float, float] = (0.0, 10.0)  # deg
    # contact mix (an extension): this share of the episodes runs under the contact preset mix_contact
    # (synloco.envs.go1_model.CONTACT_PRESETS: its friction cone, impratio and foot condim) instead of the
    # model's own, drawn per robot at each reset, so one batch trains under both
    mix_contact: str = "menagerie"
    mix_contact_prob: float = 0.0
    # sensor noise (uniform +- bound, before scaling)
    noise: bool = True
    noise_ang_vel: float = 0.05  # rad/s
    noise_gravity: float = 0.05
    noise_joint_pos: float = 0.01  # rad
    noise_joint_vel: float = 0.075  # rad/s
    # observation scales (docs/paper_readings.md Sec. 4)
    scale_lin_cmd: float = 2.0
    scale_ang: float = 0.25
    scale_joint_vel: float = 0.05
    # blow-up guard: |qvel| above this [rad/s, m/s] counts as unstable
    max_abs_qvel: float = 1000.0

    def validate(self) -> None:
        if self.termination not in TERMINATION_CONTACTS:
            raise ValueError(f"Unknown termination {self.termination!r}; valid choices: "
                             f"{list(TERMINATION_CONTACTS)}")
        if self.n_substeps < 1:
            raise ValueError(f"n_substeps must be >= 1, got {self.n_substeps!r}")
        if self.push_jitter_s < 0:
            raise ValueError(f"push_jitter_s must be >= 0 s, got {self.push_jitter_s!r}")
        for name in ("vx_range", "vy_range", "wz_range", "trunk_mass_range", "friction_range", "slope_deg_range"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise ValueError(f"{name} must be (low, high) with finite low <= high, got {(lo, hi)}")
        if not self.friction_range[0] > 0:
            raise ValueError(f"friction_range={tuple(self.friction_range)} is outside its valid range: "
                             "0 < low <= high (foot friction coefficients)")
        for name in ("episode_length_s", "action_scale", "command_resample_s", "max_abs_qvel"):
            POSITIVE.check(name, getattr(self, name))
        Range(0, 1, low_open=True).check("filter_alpha", self.filter_alpha)
        Range(0, 1).check("slope_prob", self.slope_prob)
        Range(0, 1).check("mix_contact_prob", self.mix_contact_prob)
        if self.mix_contact not in CONTACT_PRESETS:
            raise ValueError(f"Unknown mix_contact {self.mix_contact!r}; valid choices: {list(CONTACT_PRESETS)}")
        Range(0, 1).check("heading_prob", self.heading_prob)
        POSITIVE.check("heading_gain", self.heading_gain)
        if not 0 <= self.slope_deg_range[0] <= self.slope_deg_range[1] <= MAX_SLOPE_DEG:
            raise ValueError(f"slope_deg_range={tuple(self.slope_deg_range)} is outside its valid range: "
                             f"0 <= low <= high <= {MAX_SLOPE_DEG:g} deg")
        for name in ("push_interval_s", "push_max_vel", "spawn_height", "spawn_joint_noise"):
            NON_NEGATIVE.check(name, getattr(self, name))


def check_ground(task_cfg: TaskConfig, model_cfg: ModelConfig) -> None:
    """Slopes drawn per episode need a floor each robot can tilt on its own (``ground: tilted``)."""
    if task_cfg.slope_prob > 0 and model_cfg.ground != "tilted":
        raise ValueError(f"slope_prob={task_cfg.slope_prob:g} draws a slope per episode, which needs the model's "
                         f"ground 'tilted' (each robot's floor on a mocap body), got ground={model_cfg.ground!r}: "
                         "set env.model.ground=tilted, or slope_prob=0")


OBS_DIM = 3 + 3 + 3 + 12 + 12 + 4 + 12  # = 49 (docs/paper_readings.md Sec. 4, planner signal excluded)


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (w, x, y, z) -> (N, 3, 3) rotation matrices (body -> world)."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
    ], axis=-1).reshape(-1, 3, 3)


class Go1Task:
    """Commands, pushes, noise, observation, termination and reward inputs for N robots."""

    def __init__(self, backend, task_cfg: TaskConfig, model_cfg: ModelConfig, seed: int = 0):
        task_cfg.validate()
        check_ground(task_cfg, model_cfg)
        self.cfg, self.model_cfg, self.backend = task_cfg, model_cfg, backend
        self.n = n = backend.n
        m = backend.model
        self.dt = m.opt.timestep * task_cfg.n_substeps  # policy step [s]
        self.max_steps = int(round(task_cfg.episode_length_s / self.dt))
        self.resample_steps = max(1, int(round(task_cfg.command_resample_s / self.dt)))
        self.push_steps = int(round(task_cfg.push_interval_s / self.dt)) if task_cfg.push_interval_s > 0 else 0
        self.push_max_vel = task_cfg.push_max_vel
        self.push_jitter_steps = int(round(task_cfg.push_jitter_s / self.dt))
        self.trunk_body = m.body("trunk").id
        self.trunk_mass0 = float(m.body_mass[self.trunk_body])
        self.foot_geoms = np.array([m.geom(leg).id for leg in K.LEG_NAMES])
        self.foot_sites = np.array([m.site(leg).id for leg in K.LEG_NAMES])
        self.layout = sensor_layout()
        self.default_q = DEFAULT_JOINT_POS.copy()
        self.rng = np.random.default_rng(seed)
        self.num_unstable = 0  # robots reset after a physics blow-up, since construction
        z = lambda *s: np.zeros((n, *s))
        self.commands, self.filtered = z(3), np.tile(self.default_q, (n, 1))
        self.last_action, self.prev_action = z(12), z(12)
        self.q_base, self.q_target = np.tile(self.default_q, (n, 1)), np.tile(self.default_q, (n, 1))
        self.last_joint_vel, self.joint_acc = z(12), z(12)
        self.air_time, self.last_contact = z(4), np.zeros((n, 4), bool)
        self.leg_velocity = z(3)  # written by observation(): it uses the noisy readings
        self.step_count = np.zeros(n, np.int64)
        self.heading_mode = np.zeros(n, bool)  # this command draw holds a heading (heading_prob)
        self.heading_target = z()  # its target heading [rad]
        self.push_offset = np.zeros(n, np.int64)  # this episode's push shift [steps]
        self.features: dict[str, np.ndarray] = {}
        self.terminated, self.truncated = np.zeros(n, bool), np.zeros(n, bool)
        self.unstable = np.zeros(n, bool)
        self.last_push = np.zeros((n, 2))  # the latest push's dv_xy [m/s], for diagnostics
        self.last_push_heading = z()  # the trunk's heading at that push [rad]
        self.push_step = np.full(n, -1, np.int64)  # the step of this episode's latest push (-1: none yet)
        # the floor's height gradient under each robot: the ground's height at xy is ground_grad . xy [m]
        self.ground_grad = np.tile(ground_gradient(model_cfg), (n, 1))
        self.floor_mocap = int(m.body("floor").mocapid[0]) if model_cfg.ground == "tilted" else None
        self.mixed_contact = np.zeros(n, bool)  # this episode runs under the preset cfg.mix_contact
        c = task_cfg  # per-column noise bound and scale of (ang_vel 3, gravity 3, q 12, qdot 12)
        self._noise_bound = np.repeat([c.noise_ang_vel, c.noise_gravity, c.noise_joint_pos, c.noise_joint_vel],
                                      [3, 3, 12, 12])
        self._noise_scale = np.repeat([c.scale_ang, 1.0, 1.0, c.scale_joint_vel], [3, 3, 12, 12])

    _STATE = ("commands", "filtered", "last_action", "prev_action", "q_base", "q_target",
              "last_joint_vel", "joint_acc", "air_time", "last_contact", "step_count",
              "terminated", "truncated", "unstable", "last_push", "push_offset", "ground_grad",
              "heading_mode", "heading_target", "last_push_heading", "push_step", "mixed_contact")
    # added later: a checkpoint without one resumes with this value (ground_grad: as constructed)
    _STATE_SINCE = {"push_offset": 0, "heading_mode": False, "heading_target": 0.0, "last_push_heading": 0.0,
                    "push_step": -1, "mixed_contact": False}

    def state_dict(self) -> dict:
        """Everything that evolves (arrays, features, RNG, push settings), for exact resume."""
        return {"arrays": {k: getattr(self, k).copy() for k in self._STATE},
                "features": {k: v.copy() for k, v in self.features.items()},
                "rng": self.rng.bit_generator.state, "push_steps": self.push_steps,
                "push_max_vel": self.push_max_vel, "num_unstable": self.num_unstable}

    def load_state_dict(self, state: dict) -> None:
        arrays = {**self._STATE_SINCE, **state["arrays"]}
        for k in self._STATE:
            if k in arrays:
                getattr(self, k)[...] = arrays[k]
        self.features = {k: np.array(v) for k, v in state["features"].items()}
        self.features.setdefault(K.PUSH_AGE, self._push_age())
        self.rng.bit_generator.state = state["rng"]
        self.push_steps, self.push_max_vel = int(state["push_steps"]), float(state["push_max_vel"])
        self.num_unstable = int(state["num_unstable"])

    # ---- seeding / curriculum -------------------------------------------------
    def seed(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def set_push(self, interval_s: float | None = None, max_vel: float | None = None) -> None:
        """Curriculum setter (docs/paper_readings.md Sec. 6): push interval [s] (0 = off) and max |dv_xy| [m/s]."""
        if interval_s is not None:
            self.push_steps = int(round(interval_s / self.dt)) if interval_s > 0 else 0
        if max_vel is not None:
            if max_vel < 0:
                raise ValueError(f"push max_vel must be >= 0 m/s, got {max_vel!r}")
            self.push_max_vel = float(max_vel)

    # ---- episode start -------------------------------------------------------
    def reset(self, ids: np.ndarray) -> None:
        """Start new episodes for robots ``ids``: spawn in the air in the default pose."""
        ids = np.asarray(ids, dtype=np.int64)
        if not len(ids):
            return
        c, b, k, r = self.cfg, self.backend, len(ids), self.rng
        self._draw_contact(ids)
        if c.randomize:  # first: mj_setConst overwrites the state with qpos0
            mass = self.trunk_mass0 + r.uniform(*c.trunk_mass_range, k)
            fric = r.uniform(*c.friction_range, k)
            b.set_mass_friction(ids, self.trunk_body, mass, self.foot_geoms, fric)
        b.reset(ids)
        q = self.default_q + r.uniform(-c.spawn_joint_noise, c.spawn_joint_noise, (k, 12))
        yaw = r.uniform(-c.spawn_yaw_range, c.spawn_yaw_range, k)
        if self.floor_mocap is not None:
            self._tilt_floor(ids)
        xy = b.qpos[ids, 0:2]
        b.qpos[ids, 2] = (self.ground_grad[ids] * xy).sum(-1) + c.spawn_height
        b.qpos[ids, 3:7] = np.stack([np.cos(yaw / 2), 0 * yaw, 0 * yaw, np.sin(yaw / 2)], -1)
        b.qpos[ids, 7:19] = q
        b.qvel[ids] = 0.0
        b.ctrl[ids] = q
        b.forward(ids)
        self._sample_commands(ids)
        self._heading_commands(ids)
        self.filtered[ids] = q
        self.q_base[ids] = self.default_q
        self.q_target[ids] = q
        self.last_action[ids] = self.prev_action[ids] = 0.0
        self.last_joint_vel[ids] = b.qvel[ids, 6:18]
        self.joint_acc[ids] = 0.0
        self.air_time[ids] = 0.0
        self.step_count[ids] = 0
        self.push_step[ids] = -1
        if self.push_jitter_steps:  # drawn only when on, so runs without it keep their random stream
            self.push_offset[ids] = r.integers(-self.push_jitter_steps, self.push_jitter_steps + 1, k)
        self.terminated[ids] = self.truncated[ids] = self.unstable[ids] = False
        self._compute_features(first_ids=ids)

    def _draw_contact(self, ids: np.ndarray) -> None:
        """Each robot's contact preset for its new episode: ``mix_contact`` with probability
        ``mix_contact_prob``, else the model's own (drawn only when on, so runs without it keep their
        random stream; a robot left on the mix goes back to the model's when it is turned off)."""
        c, k = self.cfg, len(ids)
        if c.mix_contact_prob <= 0 and not self.mixed_contact[ids].any():
            return
        on = self.rng.random(k) < c.mix_contact_prob if c.mix_contact_prob > 0 else np.zeros(k, bool)
        own = dict(CONTACT_PRESETS[self.model_cfg.contact])
        if self.model_cfg.impratio is not None:
            own["impratio"] = self.model_cfg.impratio
        mix = CONTACT_PRESETS[c.mix_contact]
        pick = lambda key, kind: np.where(on, kind(mix[key]), kind(own[key]))
        self.backend.set_contact(ids, pick("cone", int), pick("impratio", float), self.foot_geoms,
                                 pick("foot_condim", int))
        self.mixed_contact[ids] = on

    def _tilt_floor(self, ids: np.ndarray) -> None:
        """Each robot's floor for its new episode: tilted with probability ``slope_prob`` (drawn only then,
        so runs without slopes keep their random stream), else level."""
        c, k = self.cfg, len(ids)
        slope, uphill = np.zeros(k), np.zeros(k)
        if c.slope_prob > 0:
            on = self.rng.random(k) < c.slope_prob
            slope = np.where(on, self.rng.uniform(*c.slope_deg_range, k), 0.0)
            uphill = self.rng.uniform(-math.pi, math.pi, k)
        self.backend.mocap_quat[ids, self.floor_mocap] = tilt_quat(slope, uphill)
        self.ground_grad[ids] = np.tan(np.radians(slope))[:, None] * np.stack([np.cos(uphill), np.sin(uphill)], -1)

    def _sample_commands(self, ids: np.ndarray) -> None:
        c, k = self.cfg, len(ids)
        if not k:
            return
        self.commands[ids] = np.stack([self.rng.uniform(*c.vx_range, k), self.rng.uniform(*c.vy_range, k),
                                       self.rng.uniform(*c.wz_range, k)], -1)
        if c.heading_prob > 0:  # drawn only when on, so runs without it keep their random stream
            self.heading_mode[ids] = self.rng.random(k) < c.heading_prob
            self.heading_target[ids] = self.rng.uniform(-math.pi, math.pi, k)
        else:  # a recipe may turn it off: these draws keep their w*_z
            self.heading_mode[ids] = False

    def heading(self, ids: np.ndarray | slice = slice(None)) -> np.ndarray:
        """The trunk's heading, the yaw of its quaternion [rad]."""
        w, x, y, z = np.moveaxis(self.backend.qpos[ids, 3:7], -1, 0)
        return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))

    def _heading_commands(self, ids: np.ndarray) -> None:
        """w*_z of the robots ``ids`` that hold a heading: the gain times the wrapped heading error, in wz_range."""
        ids = ids[self.heading_mode[ids]]
        if len(ids):
            error = np.angle(np.exp(1j * (self.heading_target[ids] - self.heading(ids))))
            self.commands[ids, 2] = np.clip(self.cfg.heading_gain * error, *self.cfg.wz_range)

    # ---- one policy step -----------------------------------------------------
    def apply_action(self, action: np.ndarray, q_base: np.ndarray | None = None) -> None:
        """Residual hook and low-pass filter; writes the PD targets (docs/paper_readings.md Sec. 1)."""
        action = np.asarray(action, dtype=np.float64).reshape(self.n, 12)
        require_finite("action", action)
        if q_base is not None:
            q_base = np.asarray(q_base, dtype=np.float64).reshape(self.n, 12)
            require_finite("q_cpg (the planner's baseline joint positions)", q_base)
        self.prev_action[:] = self.last_action
        self.last_action[:] = action
        self.q_base[:] = self.default_q if q_base is None else q_base
        self.q_target[:] = self.q_base + self.cfg.action_scale * action
        a = self.cfg.filter_alpha
        self.filtered[:] = a * self.q_target + (1.0 - a) * self.filtered
        self.backend.ctrl[:] = self.filtered

    def after_physics(self, time_before: np.ndarray) -> None:
        """Everything after the substeps: features, termination, pushes, commands."""
        b, c = self.backend, self.cfg
        expected = time_before + self.dt - 0.5 * b.model.opt.timestep
        state_bad = ~np.isfinite(b.qpos).all(1) | ~np.isfinite(b.qvel).all(1) | \
            (np.abs(b.qvel) > c.max_abs_qvel).any(1)
        self.unstable[:] = state_bad | (b.time() < expected)
        bad = np.flatnonzero(self.unstable)
        if len(bad):  # keep NaN out of every output: rest those robots where they stand
            self.num_unstable += len(bad)
            b.reset(bad)
            b.qpos[bad, 2] = 1.0
            b.forward(bad)
        self.step_count += 1
        self._compute_features()
        contacts = self.backend.sensordata
        touch = contacts[:, self.layout["trunk_ground"]].sum(1)
        if c.termination == "non_foot":
            touch = touch + contacts[:, self.layout["leg_ground"]].sum(1)
        self.terminated[:] = (touch > 0) | self.unstable
        self.truncated[:] = (self.step_count >= self.max_steps) & ~self.terminated
        self._push()
        resample = np.flatnonzero(self.step_count % self.resample_steps == 0)
        self._sample_commands(resample)  # the next decision already sees the new command
        self._heading_commands(np.arange(self.n))
        self.features[K.COMMANDS] = self.commands.copy()

    def _push(self) -> None:
        """Instant change of trunk v_xy, uniform in [-max, max] (docs/paper_readings.md Sec. 6), every push interval
        from the episode start shifted by the episode's ``push_offset``."""
        if not self.push_steps or not self.cfg.randomize:
            return
        s = self.step_count - self.push_offset
        ids = np.flatnonzero((s > 0) & (s % self.push_steps == 0))
        if len(ids):
            dv = self.rng.uniform(-self.push_max_vel, self.push_max_vel, (len(ids), 2))
            self.backend.qvel[ids, 0:2] += dv  # world-frame trunk velocity
            self.last_push[ids] = dv
            self.last_push_heading[ids] = self.heading(ids)
            self.push_step[ids] = self.step_count[ids]
            self.backend.forward(ids)

    # ---- features (the key contract) ------------------------------------------
    def _compute_features(self, first_ids: np.ndarray | None = None) -> None:
        """Write every reward input (:mod:`synloco.keys`); at a reset only rows ``first_ids``."""
        b = self.backend
        qpos, qvel = b.qpos, b.qvel
        rot_t = quat_to_mat(qpos[:, 3:7]).transpose(0, 2, 1)
        joint_vel = qvel[:, 6:18].copy()
        contact = b.sensordata[:, self.layout["foot_ground"]] > 0
        if first_ids is None:
            self.joint_acc[:] = (joint_vel - self.last_joint_vel) / self.dt
            self.last_joint_vel[:] = joint_vel
            first = contact & ~self.last_contact
            air = np.where(contact, np.where(first, self.air_time, 0.0), self.air_time + self.dt)
            self.air_time[:] = np.where(contact, 0.0, self.air_time + self.dt)
        else:  # episode start: no touchdown and no air time yet
            first, air = np.zeros_like(contact), np.zeros((self.n, 4))
        self.last_contact[first_ids if first_ids is not None else slice(None)] = \
            contact[first_ids if first_ids is not None else slice(None)]
        feet = b.site_xpos[:, self.foot_sites] - qpos[:, None, 0:3]
        new = {
            K.COMMANDS: self.commands.copy(),
            K.BASE_LIN_VEL: np.matmul(rot_t, qvel[:, 0:3, None])[:, :, 0],
            K.BASE_ANG_VEL: qvel[:, 3:6].copy(),  # free joint: already in the body frame
            K.PROJECTED_GRAVITY: -rot_t[:, :, 2],
            K.BASE_HEIGHT: (qpos[:, 2] - (self.ground_grad * qpos[:, 0:2]).sum(-1))[:, None],
            K.JOINT_POS: qpos[:, 7:19].copy(),
            K.JOINT_VEL: joint_vel,
            K.JOINT_ACC: self.joint_acc.copy(),
            K.LAST_ACTION: self.last_action.copy(),
            K.PREV_ACTION: self.prev_action.copy(),
            K.JOINT_BASE: self.q_base.copy(),
            K.JOINT_TARGET: self.q_target.copy(),
            K.FOOT_CONTACT: contact,
            K.FOOT_FIRST_CONTACT: first,
            K.FOOT_AIR_TIME: air,
            K.FOOT_POS_B: np.matmul(feet, rot_t.transpose(0, 2, 1)),  # R^T p per foot
            K.FOOT_POS_DES_B: foot_positions(self.q_base),  # FK of the baseline (foot-end target)
            K.LEG_VELOCITY: self.leg_velocity,
            K.FOOT_COLLISIONS: b.sensordata[:, self.layout["foot_foot"]].sum(1, keepdims=True),
            K.PUSH_AGE: self._push_age(),
            K.PHYSICS_UNSTABLE: self.unstable[:, None].copy(),
        }
        if first_ids is None or not self.features:
            self.features = new
        else:
            for key, value in new.items():
                self.features[key][first_ids] = value[first_ids]

    def _push_age(self) -> np.ndarray:
        """(N, 1) seconds since each episode's latest push (features are written before that step's push,
        so the step after a push reads one policy period); K.PUSH_AGE_NONE before its first."""
        age = (self.step_count - self.push_step) * self.dt
        return np.where(self.push_step >= 0, age, K.PUSH_AGE_NONE)[:, None]

    def observation(self, ids: np.ndarray | None = None) -> np.ndarray:
        """(N, 49) policy input (rows ``ids`` only if given): docs/paper_readings.md Sec. 4 order, scales, noise."""
        c = self.cfg
        rows = slice(None) if ids is None else np.asarray(ids)
        f = {k: v[rows] for k, v in self.features.items()}
        n = len(f[K.COMMANDS])
        cmd = f[K.COMMANDS] * np.array([c.scale_lin_cmd, c.scale_lin_cmd, c.scale_ang])
        # angular velocity, gravity, joint positions, joint velocities: one uniform draw
        x = np.concatenate([f[K.BASE_ANG_VEL], f[K.PROJECTED_GRAVITY], f[K.JOINT_POS] - self.default_q,
                            f[K.JOINT_VEL]], 1)
        if c.noise:
            x += self.rng.uniform(-1.0, 1.0, x.shape) * self._noise_bound
        # the velocity a robot can estimate from these same noisy readings (an optional policy input)
        self.leg_velocity[rows] = leg_odometry(x[:, 6:18] + self.default_q, x[:, 18:30], x[:, 0:3],
                                               f[K.FOOT_CONTACT])
        x *= self._noise_scale
        return np.concatenate([cmd, x, f[K.FOOT_CONTACT], f[K.LAST_ACTION]], 1)
