"""The batched TorchRL env: N Go1 robots stepped by ``mujoco.batch`` on threads.

All task semantics live in :class:`synloco.envs.task.Go1Task`; this file only
builds specs, converts arrays to float32 tensors and handles partial resets
(the "plumbing", STYLE.md point 2)::

    >>> from synloco.envs.batched import Go1Env
    >>> env = Go1Env(num_envs=8)
    >>> td = env.rollout(5)
    >>> td["next", "observation"].shape
    torch.Size([8, 5, 49])
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Composite, Unbounded
from torchrl.envs import EnvBase

from synloco import keys as K
from synloco.envs.backends import BatchBackend
from synloco.envs.go1_model import ModelConfig, build_scene
from synloco.envs.task import OBS_DIM, Go1Task, TaskConfig
from synloco.guards import require_finite

#: every key the env writes besides the observation: (shape per robot, dtype)
FEATURE_SPECS: dict[str, tuple[tuple[int, ...], torch.dtype]] = {
    K.COMMANDS: ((3,), torch.float32),
    K.BASE_LIN_VEL: ((3,), torch.float32),
    K.BASE_ANG_VEL: ((3,), torch.float32),
    K.PROJECTED_GRAVITY: ((3,), torch.float32),
    K.BASE_HEIGHT: ((1,), torch.float32),
    K.JOINT_POS: ((12,), torch.float32),
    K.JOINT_VEL: ((12,), torch.float32),
    K.JOINT_ACC: ((12,), torch.float32),
    K.LAST_ACTION: ((12,), torch.float32),
    K.PREV_ACTION: ((12,), torch.float32),
    K.JOINT_BASE: ((12,), torch.float32),
    K.JOINT_TARGET: ((12,), torch.float32),
    K.FOOT_CONTACT: ((4,), torch.bool),
    K.FOOT_FIRST_CONTACT: ((4,), torch.bool),
    K.FOOT_AIR_TIME: ((4,), torch.float32),
    K.FOOT_POS_B: ((4, 3), torch.float32),
    K.FOOT_POS_DES_B: ((4, 3), torch.float32),
    K.LEG_VELOCITY: ((3,), torch.float32),
    K.FOOT_COLLISIONS: ((1,), torch.float32),
    K.PUSH_AGE: ((1,), torch.float32),
    K.PHYSICS_UNSTABLE: ((1,), torch.bool),
}


def observation_composite(batch: tuple[int, ...]) -> Composite:
    """The observation spec shared by the batched env and the dm-control task."""
    specs = {K.OBSERVATION: Unbounded((*batch, OBS_DIM), dtype=torch.float32)}
    for key, (shape, dtype) in FEATURE_SPECS.items():
        specs[key] = Unbounded((*batch, *shape), dtype=dtype)
    return Composite(specs, shape=batch)


_FLOAT_KEYS = [k for k, (_, d) in FEATURE_SPECS.items() if d == torch.float32]
_BOOL_KEYS = [k for k, (_, d) in FEATURE_SPECS.items() if d == torch.bool]


def features_to_tensors(task: Go1Task, obs: np.ndarray) -> dict[str, torch.Tensor]:
    """Task arrays -> the env's output tensors (float32 / bool).

    All float outputs are packed into one array and cast once (one pass instead of
    one per key: this is most of the env's own cost per step).
    """
    n, f = obs.shape[0], task.features
    parts = [obs] + [f[k].reshape(n, -1) for k in _FLOAT_KEYS]
    packed = torch.from_numpy(np.concatenate(parts, axis=1, dtype=np.float32))
    sizes = [p.shape[1] for p in parts]
    out = {}
    for key, chunk in zip([K.OBSERVATION] + _FLOAT_KEYS, packed.split(sizes, dim=1)):
        shape = (OBS_DIM,) if key == K.OBSERVATION else FEATURE_SPECS[key][0]
        out[key] = chunk.reshape(n, *shape)
    for key in _BOOL_KEYS:
        # a copy: the task writes its feature arrays in place at the next (partial) reset
        out[key] = torch.from_numpy(np.array(f[key], dtype=bool).reshape(n, *FEATURE_SPECS[key][0]))
    return out


class Go1Env(EnvBase):
    """SYNLOCO's Go1 task for ``num_envs`` robots (docs/paper_readings.md Sec. 1, 4, 6), float32 on the CPU.

    Args:
        num_envs: robots N (the env's ``batch_size`` is ``[N]``).
        model: scene options (:class:`~synloco.envs.go1_model.ModelConfig`).
        task: task options (:class:`~synloco.envs.task.TaskConfig`).
        nthread: threads of MuJoCo's batched stepping.
        seed: seed of the task's random draws (commands, spawn, noise, pushes, DR).
        action_clip: actions are clipped to [-action_clip, action_clip].
        extra_actions: action entries after the 12 joint residuals that the env declares in its
            ``action_spec`` and does not apply: they are read by modules of the policy (the planner's
            rate, ``planner.phase_rate``).
        obs_history: H > 0 adds ``"observation_history"`` (N, H * 49), the H observations before the current
            one, oldest first (``policy.obs_history``; not in the paper, whose actor reads one observation).
            At an episode's start each of them is its first observation.

    Inputs: ``"action"`` (N, 12 + extra_actions), its first 12 the residual; optional ``"q_cpg"`` (N, 12), the planner's
    baseline joint positions (the default pose when absent). Outputs: ``"observation"``
    and every key of :mod:`synloco.keys`. The env's own ``"reward"`` is zero: reward
    terms are transforms (:mod:`synloco.rewards`). A robot whose physics blows up is
    terminated with ``"physics_unstable"`` set, and :attr:`num_unstable` counts them.
    A NaN or inf ``"action"``, ``"q_cpg"`` or :meth:`set_commands` command raises
    :class:`synloco.guards.NonFiniteError` naming the input and the robots.
    """

    def __init__(self, num_envs: int = 16, model: ModelConfig | None = None,
                 task: TaskConfig | None = None, nthread: int = 1, seed: int = 0,
                 action_clip: float = 10.0, extra_actions: int = 0, obs_history: int = 0, device: str = "cpu"):
        super().__init__(batch_size=torch.Size([num_envs]), device=device)
        self.model_cfg = model or ModelConfig()
        self.task_cfg = task or TaskConfig()
        self.mj_model = build_scene(self.model_cfg)
        self.backend = BatchBackend(self.mj_model, num_envs, nthread=nthread)
        self.task = Go1Task(self.backend, self.task_cfg, self.model_cfg, seed=seed)
        self._obs = np.zeros((num_envs, OBS_DIM))
        if int(obs_history) != obs_history or obs_history < 0:
            raise ValueError(f"obs_history must be an integer >= 0 (observations before the current one), "
                             f"got {obs_history!r}")
        self.obs_history = int(obs_history)
        self._hist = np.zeros((num_envs, self.obs_history, OBS_DIM))
        self._fresh = np.zeros(num_envs, dtype=bool)  # reset and not stepped yet: the history repeats this obs
        batch = (num_envs,)
        self.observation_spec = observation_composite(batch)
        if self.obs_history:
            self.observation_spec[K.OBSERVATION_HISTORY] = Unbounded((*batch, self.obs_history * OBS_DIM),
                                                                     dtype=torch.float32)
        if int(extra_actions) < 0:
            raise ValueError(f"extra_actions must be >= 0, got {extra_actions}")
        self.action_spec = Bounded(-action_clip, action_clip, (*batch, 12 + int(extra_actions)), dtype=torch.float32)
        self._clip = float(action_clip)
        self.reward_spec = Unbounded((*batch, 1), dtype=torch.float32)
        self.done_spec = Composite(
            done=Bounded(0, 1, (*batch, 1), dtype=torch.bool),
            terminated=Bounded(0, 1, (*batch, 1), dtype=torch.bool),
            truncated=Bounded(0, 1, (*batch, 1), dtype=torch.bool), shape=batch)

    @property
    def num_unstable(self) -> int:
        """Robots terminated and reset after a physics blow-up since construction."""
        return self.task.num_unstable

    @property
    def control_dt(self) -> float:
        """Policy step [s]."""
        return self.task.dt

    def set_commands(self, commands, tensordict: TensorDictBase | None = None) -> None:
        """Impose (N, 3) commands (v*_x, v*_y, w*_z) now, e.g. for an evaluation protocol.

        Also rewrites the command part of ``tensordict``'s ``"observation"`` and
        ``"commands"`` (the env's latest output), so the next action already sees
        them, and, for robots not stepped since their reset, of the observation
        history (there each past frame is the first observation, which now holds
        these commands). Set ``task.command_resample_s`` large to stop the task resampling.
        """
        cmd = np.asarray(commands, dtype=np.float64).reshape(self.batch_size[0], 3)
        require_finite("commands", cmd)
        task = self.task
        task.commands[:] = cmd
        task.features[K.COMMANDS] = cmd.copy()
        c = task.cfg
        self._obs[:, 0:3] = cmd * np.array([c.scale_lin_cmd, c.scale_lin_cmd, c.scale_ang])
        if self.obs_history:
            self._hist[self._fresh, :, 0:3] = self._obs[self._fresh, None, 0:3]
        if tensordict is not None:
            tensordict.set(K.COMMANDS, torch.as_tensor(cmd, dtype=torch.float32))
            obs = tensordict.get(K.OBSERVATION).clone()
            obs[:, 0:3] = torch.as_tensor(self._obs[:, 0:3], dtype=torch.float32)
            tensordict.set(K.OBSERVATION, obs)
            if self.obs_history:
                tensordict.set(K.OBSERVATION_HISTORY, self._history_tensor())

    def get_sim_state(self) -> dict:
        """Physics, task and observation state of every robot (numpy), for exact resume."""
        return {"backend": self.backend.state_dict(), "task": self.task.state_dict(), "obs": self._obs.copy(),
                "hist": self._hist.copy(), "fresh": self._fresh.copy()}

    def set_sim_state(self, state: dict) -> None:
        if state["obs"].shape != self._obs.shape:
            raise ValueError(f"saved env state is for {state['obs'].shape[0]} robots with "
                             f"{state['obs'].shape[1]} observations; this env has {self._obs.shape}")
        hist = state.get("hist", np.zeros((self._obs.shape[0], 0, OBS_DIM)))
        if hist.shape != self._hist.shape:
            raise ValueError(f"saved env state holds {hist.shape[1]} past observations per robot; this env "
                             f"keeps {self.obs_history} (obs_history)")
        self.backend.load_state_dict(state["backend"])
        self.task.load_state_dict(state["task"])
        self._obs[...] = state["obs"]
        self._hist[...] = hist
        self._fresh[...] = state.get("fresh", False)

    def _history_tensor(self) -> torch.Tensor:
        """The observation history as the env emits it: (N, H * 49) float32, oldest first."""
        return torch.from_numpy(self._hist.reshape(self._hist.shape[0], -1).astype(np.float32))

    def _outputs(self, **extra: torch.Tensor) -> TensorDict:
        out = features_to_tensors(self.task, self._obs)
        if self.obs_history:
            out[K.OBSERVATION_HISTORY] = self._history_tensor()
        out.update(extra)
        # every value was built here with the env's batch size and device: skip the
        # per-key validation of TensorDict(...) (a quarter of the env's own time per step)
        return TensorDict._new_unsafe(out, batch_size=self.batch_size, device=self.device)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = None if tensordict is None else tensordict.get("_reset", None)
        ids = np.arange(self.batch_size[0]) if mask is None else \
            np.flatnonzero(mask.reshape(-1).cpu().numpy())
        self.task.reset(ids)
        self._obs[ids] = self.task.observation(ids)
        self._hist[ids] = self._obs[ids, None]
        self._fresh[ids] = True
        zeros = torch.zeros((*self.batch_size, 1), dtype=torch.bool)
        return self._outputs(done=zeros, terminated=zeros.clone(), truncated=zeros.clone())

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get("action")
        if action.shape[-1] != self.action_spec.shape[-1]:
            raise ValueError(f"action has {action.shape[-1]} entries; this env takes {self.action_spec.shape[-1]} "
                             f"(12 joint residuals + {self.action_spec.shape[-1] - 12} extra)")
        action = action[..., :12].detach().cpu().numpy().clip(-self._clip, self._clip)
        q_base = tensordict.get(K.Q_BASE_INPUT, None)
        q_base = None if q_base is None else q_base.detach().cpu().numpy()
        time_before = self.backend.time().copy()
        self.task.apply_action(action, q_base)
        self.backend.step(self.task_cfg.n_substeps)
        self.task.after_physics(time_before)
        self._fresh[:] = False
        if self.obs_history:
            self._hist[:, :-1] = self._hist[:, 1:]
            self._hist[:, -1] = self._obs
        self._obs[:] = self.task.observation()
        term = torch.from_numpy(self.task.terminated.copy())[:, None]
        trunc = torch.from_numpy(self.task.truncated.copy())[:, None]
        return self._outputs(reward=torch.zeros((*self.batch_size, 1)), terminated=term,
                             truncated=trunc, done=term | trunc)

    def _set_seed(self, seed: int | None) -> None:
        self.task.seed(0 if seed is None else int(seed))
