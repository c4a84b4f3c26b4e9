"""The Go1 task as a plain ``dm_control.rl.control.Environment``.

A thin adapter: :class:`Go1DMTask` forwards dm-control's hooks to the shared
:class:`~synloco.envs.task.Go1Task` on a one-robot backend, so dm-control tooling
(viewer, ``control.Environment``, torchrl's ``DMControlWrapper``) sees exactly the
task the batched env trains on::

    >>> from synloco.envs.dm_task import make_dm_env
    >>> env = make_dm_env(seed=0)
    >>> ts = env.reset()
    >>> ts.observation["observation"].shape
    (49,)
"""

from __future__ import annotations

import collections

import numpy as np
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control
from dm_control.suite import base
from dm_env import specs

from synloco.envs.backends import PhysicsBackend
from synloco.envs.go1_model import ModelConfig, build_spec
from synloco.envs.batched import FEATURE_SPECS
from synloco.envs.task import OBS_DIM, Go1Task, TaskConfig


class Go1DMTask(base.Task):
    """dm-control hooks over :class:`Go1Task` (N = 1).

    The reward is 0: reward terms are TorchRL transforms (:mod:`synloco.rewards`)
    applied over the wrapped env. Observations: ``"observation"`` plus every key of
    :mod:`synloco.keys` the batched env writes (so the same transforms apply).
    """

    def __init__(self, task_cfg: TaskConfig, model_cfg: ModelConfig, seed: int = 0,
                 action_clip: float = 10.0):
        super().__init__(random=seed)
        self.task_cfg, self.model_cfg, self.action_clip = task_cfg, model_cfg, action_clip
        self._seed, self._seen_random = seed, self._random
        self.task: Go1Task | None = None
        self.q_base: np.ndarray | None = None  # set by a caller to drive the residual hook
        self._time_before = None

    def _go1(self, physics) -> Go1Task:
        if self.task is None:
            self.task = Go1Task(PhysicsBackend(physics), self.task_cfg, self.model_cfg, seed=self._seed)
        if self._random is not self._seen_random:  # reseeded, e.g. by DMControlWrapper.set_seed
            self._seen_random = self._random
            self.task.seed(int(self._random.randint(2**31 - 1)))
        return self.task

    def initialize_episode(self, physics) -> None:
        self._go1(physics).reset(np.array([0]))
        self._obs = self.task.observation()

    def before_step(self, action, physics) -> None:
        task = self._go1(physics)
        self._time_before = task.backend.time().copy()
        task.apply_action(np.asarray(action)[None], None if self.q_base is None else self.q_base[None])

    def after_step(self, physics) -> None:
        self.task.after_physics(self._time_before)
        self._obs = self.task.observation()

    def action_spec(self, physics):
        return specs.BoundedArray((12,), np.float64, -self.action_clip, self.action_clip, name="action")

    def observation_spec(self, physics) -> collections.OrderedDict:
        spec = collections.OrderedDict(observation=specs.Array((OBS_DIM,), np.float64, "observation"))
        for key, (shape, _) in FEATURE_SPECS.items():
            spec[key] = specs.Array(shape, np.float64, key)
        return spec

    def get_observation(self, physics) -> collections.OrderedDict:
        obs = collections.OrderedDict(observation=self._obs[0].copy())
        for key in FEATURE_SPECS:
            obs[key] = np.asarray(self.task.features[key][0], dtype=np.float64)
        return obs

    def get_reward(self, physics) -> float:
        return 0.0

    def get_termination(self, physics):
        return 0.0 if self.task.terminated[0] else None


def make_dm_env(task: TaskConfig | None = None, model: ModelConfig | None = None,
                seed: int = 0, action_clip: float = 10.0) -> control.Environment:
    """A ``dm_control`` Environment of the Go1 task; the time limit is the task's."""
    task = task or TaskConfig()
    model = model or ModelConfig()
    physics = dm_mujoco.Physics.from_xml_string(build_spec(model).to_xml())
    dm_task = Go1DMTask(task, model, seed=seed, action_clip=action_clip)
    dt = model.timestep * task.n_substeps
    steps = int(round(task.episode_length_s / dt))
    return control.Environment(physics, dm_task, time_limit=(steps - 0.5) * dt,
                               n_sub_steps=task.n_substeps)


def make_torchrl_dm_env(task: TaskConfig | None = None, model: ModelConfig | None = None,
                        seed: int = 0, action_clip: float = 10.0):
    """The dm-control task through ``torchrl.envs.DMControlWrapper`` (float32 outputs)."""
    from torchrl.envs import DMControlWrapper

    return DMControlWrapper(make_dm_env(task, model, seed, action_clip), from_pixels=False)
