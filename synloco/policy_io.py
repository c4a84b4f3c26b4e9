"""Load a trained policy from a checkpoint, and build envs to run it in.

Used by ``synloco.evaluate``, ``synloco.play`` and the export::

    >>> from synloco.policy_io import load_policy, make_eval_env   # doctest: +SKIP
    >>> pol = load_policy("runs/.../checkpoint_last.pt")
    >>> env = make_eval_env(pol, num_envs=4, model={"contact": "menagerie"})
    >>> td = pol.policy(env.reset())                                  # planner -> actor

The checkpoint carries its resolved config, so the env, planner and networks are
rebuilt exactly as trained; ``model`` / ``task`` overrides change the scene
(payload, ground, friction, contact preset) or the task (pushes, noise).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from torchrl.objectives import ClipPPOLoss

from synloco.checkpoint import CheckpointError, load_networks, read_checkpoint
from synloco.config import policy_config
from synloco.modules.planner import GaitPlanner
from synloco.modules.policy import make_actor_critic

DEFAULT_POLICY = Path(__file__).resolve().parent / "assets" / "policy_synloco.pt"


@dataclasses.dataclass
class LoadedPolicy:
    cfg: DictConfig  # the training config, resolved
    planner: GaitPlanner | None
    policy: torch.nn.Module  # collector graph: planner -> policy input -> actor
    actor: torch.nn.Module
    critic: torch.nn.Module
    iteration: int
    frames: int
    path: Path


def resolve_checkpoint(path: str | Path | None) -> Path:
    """``path``, or the shipped reference policy when None."""
    if path is None:
        if not DEFAULT_POLICY.is_file():
            raise CheckpointError("no checkpoint given and no shipped policy at "
                                  f"{DEFAULT_POLICY}; pass checkpoint=PATH (a run's checkpoint_last.pt)")
        return DEFAULT_POLICY
    return Path(path)


def load_policy(path: str | Path | None = None) -> LoadedPolicy:
    """The policy of a training checkpoint (weights_only load), ready to act.

    Every network tensor must load (:func:`synloco.checkpoint.load_networks`): a checkpoint
    with missing, extra, misshapen or non-finite weights raises ``CheckpointError``.
    """
    from synloco import train as T

    path = resolve_checkpoint(path)
    data = read_checkpoint(path)
    cfg = OmegaConf.create(data["config"])
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner, num_envs=1)
    policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
    loss = ClipPPOLoss(actor, critic)
    load_networks(data, loss, path)
    for m in (policy, actor, critic):
        m.eval()
    return LoadedPolicy(cfg, planner, policy, actor, critic, int(data["iteration"]), int(data["frames"]), path)


def make_eval_env(pol: LoadedPolicy, num_envs: int, model: dict | None = None, task: dict | None = None,
                  seed: int = 0):
    """The training env of ``pol`` for ``num_envs`` robots, with scene/task overrides."""
    from synloco import train as T

    cfg = pol.cfg.copy()
    OmegaConf.set_struct(cfg, False)
    if model:
        cfg.env.model = OmegaConf.merge(cfg.env.model, model)
    if task:
        cfg.env.task = OmegaConf.merge(cfg.env.task, task)
    return T.make_env(cfg, pol.planner, num_envs=num_envs, seed=seed)
