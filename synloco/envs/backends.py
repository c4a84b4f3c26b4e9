"""Physics backends: N Go1 simulations behind one small array interface.

The task logic (:mod:`synloco.envs.task`) only sees this interface, so the
dm-control task (one ``dm_control.mujoco.Physics``) and the batched TorchRL env
(``mujoco.batch.Batch``, N simulations on a thread pool) share every line of it.

Every array attribute is a live ``(N, ...)`` float64 view: writes to ``qpos``,
``qvel``, ``ctrl`` and ``mocap_quat`` (a ``tilted`` floor's orientation) are the simulations' state; ``sensordata`` and
``site_xpos`` are current after :meth:`step` and :meth:`forward`.
"""

from __future__ import annotations

import mujoco
import mujoco.batch
import numpy as np

VEL = int(mujoco.mjtStage.mjSTAGE_VEL)
NONE = int(mujoco.mjtStage.mjSTAGE_NONE)
#: simulation time of an episode start [s]: MuJoCo's own reset of a blown-up robot sets the time to 0,
#: so the task sees time go back (and flags the robot) even on an episode's first step
EPISODE_START_TIME = 1.0


class BatchBackend:
    """``mujoco.batch.Batch`` over ``n`` copies of ``model`` on ``nthread`` threads."""

    def __init__(self, model: mujoco.MjModel, n: int, nthread: int = 1):
        if n < 1:
            raise ValueError(f"number of robots must be >= 1, got {n!r}")
        self.model, self.n = model, n
        self.batch = b = mujoco.batch.Batch(model, nsim=n, nthread=nthread)
        self.qpos, self.qvel, self.ctrl = b.bind("qpos"), b.bind("qvel"), b.bind("ctrl")
        self.sensordata, self.site_xpos = b.bind("sensordata"), b.bind("site_xpos")
        self.mocap_quat = b.bind("mocap_quat")  # (N, nmocap, 4)
        self.actuator_force, self.actuator_velocity = b.bind("actuator_force"), b.bind("actuator_velocity")
        self._time = b.bind("time")
        b.reset(keyframe=0)
        self._mass = self._friction = self._contact = None

    def step(self, nsub: int) -> None:
        """``nsub`` calls of ``mj_step``; positions, velocities and sensors then current."""
        self.batch.step(nstep=nsub, stage=VEL)

    def forward(self, ids: np.ndarray) -> None:
        """Recompute derived quantities of robots ``ids`` after their state was written."""
        if len(ids):
            self.batch.forward(ids=ids, stage=VEL)

    def reset(self, ids: np.ndarray) -> None:
        """Robots ``ids`` back to the model's "home" keyframe (state only), at :data:`EPISODE_START_TIME`."""
        if len(ids):
            self.batch.reset(ids=ids, keyframe=0, stage=NONE)
            self._time[ids] = EPISODE_START_TIME

    def set_mass_friction(self, ids: np.ndarray, body: int, mass: np.ndarray,
                          geoms: np.ndarray, friction: np.ndarray) -> None:
        """Per-robot mass of ``body`` [kg] and sliding friction of ``geoms``; no recompile."""
        self._expand()
        self._mass[ids, body] = mass
        self._friction[np.ix_(ids, geoms, [0])] = friction[:, None, None]
        self.batch.set_const(ids=ids)

    def set_contact(self, ids: np.ndarray, cone: np.ndarray, impratio: np.ndarray, geoms: np.ndarray,
                    condim: np.ndarray) -> None:
        """Per-robot friction cone, impratio and contact dimension of ``geoms`` (a contact preset); no recompile.

        A robot set to a preset steps bit for bit as in a model built with it (the presets differ in these
        fields only): ``tests/test_contact_mix.py``.
        """
        c, imp, dim = self._expand_contact()
        c[ids], imp[ids] = cone, impratio
        dim[np.ix_(ids, geoms)] = condim[:, None]
        self.batch.set_const(ids=ids)

    def _expand_contact(self) -> tuple[np.ndarray, ...]:
        """Give the contact preset's fields per-robot values (once); the live arrays."""
        if self._contact is None:
            self._contact = tuple(self.batch.expand(f) for f in self.CONTACT_FIELDS)
        return self._contact

    def _expand(self) -> None:
        """Give body masses and geom frictions per-robot values (once)."""
        if self._mass is None:
            self._mass = self.batch.expand("body_mass")
            self._friction = self.batch.expand("geom_friction")

    def time(self) -> np.ndarray:
        """(N,) simulation time [s]; MuJoCo sets it to 0 when it resets a blown-up robot."""
        return self._time.reshape(self.n)

    def total_mass(self) -> np.ndarray:
        """(N,) each robot's mass [kg], its randomised trunk mass included."""
        masses = self._mass if self._mass is not None else self.model.body_mass[None]
        return np.broadcast_to(masses.sum(-1), (self.n,)).copy()

    _STATE = ("qpos", "qvel", "ctrl", "act", "qacc_warmstart", "time", "mocap_quat")
    CONTACT_FIELDS = ("opt.cone", "opt.impratio", "geom_condim")  # what a contact preset sets

    def state_dict(self) -> dict:
        """The simulations' integration state and randomised model fields (exact resume)."""
        state = {k: self.batch.bind(k).copy() for k in self._STATE}
        if self._mass is not None:
            state["body_mass"], state["geom_friction"] = self._mass.copy(), self._friction.copy()
        if self._contact is not None:
            state.update({f: v.copy() for f, v in zip(self.CONTACT_FIELDS, self._contact)})
        return state

    def load_state_dict(self, state: dict) -> None:
        if "body_mass" in state:
            self._expand()
            self._mass[...] = state["body_mass"]
            self._friction[...] = state["geom_friction"]
        if "geom_condim" in state:  # a run that set a robot's contact preset
            for field, values in zip(self.CONTACT_FIELDS, self._expand_contact()):
                values[...] = state[field]
        if "body_mass" in state or "geom_condim" in state:
            self.batch.set_const()
        for k in self._STATE:
            if k in state:  # a checkpoint of a scene without a mocap floor has no mocap_quat
                self.batch.bind(k)[...] = state[k]
        self.forward(np.arange(self.n))


class PhysicsBackend:
    """One ``dm_control.mujoco.Physics`` as a batch of size 1 (views with a leading axis)."""

    def __init__(self, physics):
        self.physics = physics
        self.model, self.n = physics.model.ptr, 1
        d = physics.data
        self.qpos, self.qvel, self.ctrl = d.qpos[None], d.qvel[None], d.ctrl[None]
        self.sensordata, self.site_xpos = d.sensordata[None], d.site_xpos[None]
        self.mocap_quat = d.mocap_quat[None]
        self.actuator_force, self.actuator_velocity = d.actuator_force[None], d.actuator_velocity[None]

    def step(self, nsub: int) -> None:
        self.physics.step(nsub)

    def forward(self, ids: np.ndarray) -> None:
        if len(ids):
            self.physics.forward()

    def reset(self, ids: np.ndarray) -> None:
        if len(ids):
            mujoco.mj_resetDataKeyframe(self.physics.model.ptr, self.physics.data.ptr, 0)

    def set_mass_friction(self, ids, body, mass, geoms, friction) -> None:
        m = self.physics.model
        m.body_mass[body] = mass[0]
        m.geom_friction[geoms, 0] = friction[0]
        mujoco.mj_setConst(m.ptr, self.physics.data.ptr)

    def set_contact(self, ids, cone, impratio, geoms, condim) -> None:
        m = self.physics.model
        m.opt.cone, m.opt.impratio = int(cone[0]), float(impratio[0])
        m.geom_condim[geoms] = condim[0]
        mujoco.mj_setConst(m.ptr, self.physics.data.ptr)

    def time(self) -> np.ndarray:
        return np.array([self.physics.data.time])

    def total_mass(self) -> np.ndarray:
        return np.array([self.physics.model.body_mass.sum()])
