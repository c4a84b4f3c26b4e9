"""Checks at the edges: value ranges of the config, and non-finite numbers where they enter.

A bad config value fails at start-up naming its key and valid range; a NaN or
inf in an input (action, planner baseline, command), a loss or a network weight
raises :class:`NonFiniteError` naming what holds it, before it can reach the
physics, a log or a checkpoint::

    >>> Range(0, 1, low_open=True).check("algo.gamma", 1.5)
    Traceback (most recent call last):
    ...
    ValueError: algo.gamma=1.5 is outside its valid range (0, 1]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch


class NonFiniteError(ValueError):
    """A NaN or inf in an input, a loss or a weight."""


# ---------------------------------------------------------------------------
# value ranges
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Range:
    """A closed or half-open interval of valid numbers; None is unbounded on that side."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False

    def __str__(self) -> str:
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        left = "(" if self.low_open or self.low is None else "["
        right = ")" if self.high_open or self.high is None else "]"
        kind = " (whole numbers)" if self.integer else ""
        return f"{left}{lo}, {hi}{right}{kind}"

    def contains(self, value) -> bool:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False
        if not math.isfinite(value) or (self.integer and value != int(value)):
            return False
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            return False
        if self.high is not None and (value > self.high or (self.high_open and value == self.high)):
            return False
        return True

    def check(self, key: str, value) -> None:
        """Raise ``ValueError`` naming ``key`` when ``value`` is not a number in the range."""
        if not self.contains(value):
            raise ValueError(f"{key}={value!r} is outside its valid range {self}")


POSITIVE = Range(0, None, low_open=True)
NON_NEGATIVE = Range(0, None)
COUNT = Range(1, None, integer=True)  # a whole number >= 1

#: training config keys and their valid ranges (``algo.num_minibatches`` is checked against the batch)
TRAIN_RANGES = {
    "checkpoint_every": Range(0, None, integer=True),
    "torch_threads": COUNT,
    "env.nthread": COUNT,
    "env.action_clip": POSITIVE,
    "algo.num_envs": COUNT,
    "algo.steps_per_env": COUNT,
    "algo.num_minibatches": COUNT,
    "algo.epochs": COUNT,
    "algo.iterations": COUNT,
    "algo.lr": POSITIVE,
    "algo.desired_kl": POSITIVE,
    "algo.lr_min": POSITIVE,
    "algo.lr_max": POSITIVE,
    "algo.gamma": Range(0, 1, low_open=True),
    "algo.lmbda": Range(0, 1),
    "algo.entropy_coef": NON_NEGATIVE,
    "algo.clip_epsilon": POSITIVE,
    "algo.value_coef": NON_NEGATIVE,
    "algo.max_grad_norm": POSITIVE,
    "logger.log_every": COUNT,
}


def _get(cfg, dotted: str):
    node = cfg
    for part in dotted.split("."):
        node = node.get(part) if hasattr(node, "get") else None
        if node is None:
            return None
    return node


def check_train_config(cfg) -> None:
    """Every key of :data:`TRAIN_RANGES` in its range, the mini-batches within the batch, and the
    scene and task options (:meth:`ModelConfig.validate`, :meth:`TaskConfig.validate`)."""
    from synloco.config import model_config, task_config

    for key, valid in TRAIN_RANGES.items():
        value = _get(cfg, key)
        if value is not None:
            valid.check(key, value)
    batch = cfg.algo.num_envs * cfg.algo.steps_per_env
    if cfg.algo.num_minibatches > batch:
        raise ValueError(f"algo.num_minibatches={cfg.algo.num_minibatches} is outside its valid range [1, {batch}] "
                         f"(at most the batch of algo.num_envs x algo.steps_per_env = {batch} frames)")
    for key, make in (("env.model", model_config), ("env.task", task_config)):
        options = make(cfg.env[key.split(".")[1]])
        try:
            options.validate()
        except ValueError as e:
            field = str(e).split("=")[0].split(" ")[0]
            raise ValueError(f"{key}.{e}" if hasattr(options, field) else f"{key}: {e}") from None
    from synloco.envs.task import check_ground

    try:
        check_ground(task_config(cfg.env.task), model_config(cfg.env.model))
    except ValueError as e:
        raise ValueError(f"env.task.{e}") from None


# ---------------------------------------------------------------------------
# non-finite numbers
# ---------------------------------------------------------------------------
def bad_rows(x) -> np.ndarray:
    """Indices of the rows (first axis) of ``x`` holding a NaN or inf."""
    x = x.detach().cpu().numpy() if isinstance(x, torch.Tensor) else np.asarray(x, dtype=np.float64)
    x = x.reshape(x.shape[0], -1) if x.ndim else x.reshape(1, 1)
    return np.flatnonzero(~np.isfinite(x).all(1))


def require_finite(name: str, x, what: str = "robots") -> None:
    """Raise :class:`NonFiniteError` naming ``name`` and the first bad rows of ``x``."""
    rows = bad_rows(x)
    if len(rows):
        shown = rows[:8].tolist()
        more = f" and {len(rows) - len(shown)} more" if len(rows) > len(shown) else ""
        raise NonFiniteError(f"{name} has NaN or inf values for {what} {shown}{more}")


def first_non_finite(tensors: dict) -> str | None:
    """The first key of ``tensors`` (a state dict, nested dicts allowed) whose floats are not all finite."""
    for key, value in tensors.items():
        if isinstance(value, dict):
            inner = first_non_finite(value)
            if inner is not None:
                return f"{key}.{inner}"
        elif isinstance(value, torch.Tensor) and value.is_floating_point() and not torch.isfinite(value).all():
            return str(key)
    return None


def check_update(stats: dict[str, float], loss_module, iteration: int) -> None:
    """After an iteration's PPO update: every summed loss and every network weight finite.

    Raised before the iteration is logged or checkpointed, so the last checkpoint
    (the one before this iteration) is never overwritten with a diverged policy.
    """
    bad = [k for k, v in stats.items() if not math.isfinite(v)]
    if bad:
        raise NonFiniteError(f"iteration {iteration}: {', '.join(bad)} not finite (the PPO update diverged: "
                             "try a lower algo.lr or algo.max_grad_norm); nothing of this iteration is saved")
    key = first_non_finite(loss_module.state_dict())
    if key is not None:
        raise NonFiniteError(f"iteration {iteration}: network parameter {key} holds NaN or inf after the "
                             "update; nothing of this iteration is saved")
