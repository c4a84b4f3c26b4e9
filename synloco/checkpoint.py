"""Training checkpoints: save everything an exact resume needs, load them safely.

A checkpoint (``.pt``, or gzip-compressed ``.pt.gz``) is a plain dict of tensors, numbers and strings, read back with
``torch.load(weights_only=True)``: networks and optimiser, learning rate,
iteration and frame count, torch's RNG, the curriculum, the config (YAML), and
the collector's carrier plus every robot's physics and task state, so a resumed
run continues the interrupted trajectories exactly. Loading checks the format,
the experiment and the network shapes, and says what differs; networks load
strictly and completely (:func:`load_networks`), and a checkpoint holding NaN or
inf weights is neither read back nor written.
"""

from __future__ import annotations

import gzip
import io
import os
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from synloco.guards import NonFiniteError, first_non_finite

FORMAT = "synloco.train/1"
TMP_SUFFIX = ".tmp"  # checkpoint_last.pt is written as checkpoint_last.pt.tmp, then renamed


class CheckpointError(ValueError):
    """A missing, corrupt or mismatched checkpoint."""


def _to_torch(x):
    if isinstance(x, np.ndarray):
        return {"__ndarray__": torch.from_numpy(np.ascontiguousarray(x)).clone()}
    if isinstance(x, dict):
        return {k: _to_torch(v) for k, v in x.items()}
    return x


def _to_numpy(x):
    if isinstance(x, dict):
        if set(x) == {"__ndarray__"}:
            return x["__ndarray__"].numpy()
        return {k: _to_numpy(v) for k, v in x.items()}
    return x


def pack_env_state(base_env) -> dict:
    """Every robot's physics, task and observation state (``get_sim_state``) as tensors, for ``torch.save``."""
    return _to_torch(base_env.get_sim_state())


def unpack_env_state(saved: dict) -> dict:
    """The inverse of :func:`pack_env_state`: what ``set_sim_state`` takes."""
    return _to_numpy(saved)


def save_checkpoint(path, cfg: DictConfig, env, loss_module, optim, lr: float, iteration: int,
                    frames: int, curriculum, collector, recipe=None) -> Path:
    """Write a checkpoint atomically (a crash mid-write never corrupts the last one).

    ``cfg`` is the config in force (``synloco.recipe.Recipe.config``), so that a checkpoint's
    policy is rebuilt with the planner and reward it trained with; ``recipe`` its place in the recipe.
    """
    path = Path(path)
    base = env.base_env
    state = {
        "format": FORMAT,
        "experiment": str(cfg.name),
        "config": OmegaConf.to_yaml(cfg, resolve=True),
        "obs_dim": int(base.observation_spec["observation"].shape[-1]),
        "action_dim": int(base.action_spec.shape[-1]),
        "num_envs": int(base.batch_size[0]),
        "iteration": int(iteration),
        "frames": int(frames),
        "lr": float(lr),
        "loss_module": loss_module.state_dict(),
        "optimizer": optim.state_dict(),
        "torch_rng": torch.get_rng_state(),
        "curriculum": {"interval_s": curriculum.interval_s, "max_vel": curriculum.max_vel,
                       "level": curriculum.level},
        "env_state": pack_env_state(base),
        "carrier": collector._carrier.to_dict(),
        "recipe": None if recipe is None else recipe.state_dict(),
    }
    bad = first_non_finite(state["loss_module"])
    if bad is not None:
        raise NonFiniteError(f"not writing {str(path)!r}: network parameter {bad} holds NaN or inf")
    return save_atomically(state, path)


def save_atomically(state: dict, path) -> Path:
    """``torch.save`` to ``path`` + ``.tmp``, then rename: a crash mid-write leaves the old file whole."""
    path = Path(path)
    tmp = path.with_name(path.name + TMP_SUFFIX)
    try:
        torch.save(state, tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def remove_partial_writes(run_dir) -> list[Path]:
    """Delete the ``*.tmp`` files a killed :func:`save_checkpoint` left in ``run_dir``; returns them."""
    stale = sorted(Path(run_dir).glob(f"*{TMP_SUFFIX}"))
    for p in stale:
        p.unlink(missing_ok=True)
    return stale


def read_checkpoint(path, fmt: str = FORMAT, kind: str = "a synloco training checkpoint") -> dict:
    """The raw checkpoint dict of format ``fmt``, or a ``CheckpointError`` saying why it can't be read."""
    path = Path(path)
    if path.is_dir():
        inside = sorted(p.name for p in path.glob("checkpoint*.pt*"))
        hint = f"; it holds {inside}" if inside else ""
        raise CheckpointError(f"checkpoint {str(path)!r} is a directory: pass a checkpoint file, e.g. "
                              f"{str(path / 'checkpoint_last.pt')!r}{hint}")
    if not path.is_file():
        raise CheckpointError(f"checkpoint {str(path)!r} does not exist")
    try:
        if path.suffix == ".gz":  # e.g. a resume point committed to git, gzip -k checkpoint.pt
            with gzip.open(path, "rb") as f:
                data = torch.load(io.BytesIO(f.read()), map_location="cpu", weights_only=True)
        else:
            data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:  # truncated file, not a torch file, unsafe pickle
        raise CheckpointError(f"checkpoint {str(path)!r} is corrupt or not a synloco checkpoint: {e}") from e
    if not isinstance(data, dict) or data.get("format") != fmt:
        raise CheckpointError(f"{str(path)!r} is not {kind} (format {fmt!r})")
    return data


def load_checkpoint(path, cfg: DictConfig | None = None) -> dict:
    """Read a checkpoint and check it fits ``cfg`` (same experiment, env size and shapes)."""
    data = read_checkpoint(path)
    if "optimizer" not in data:
        raise CheckpointError(f"{str(path)!r} is a release policy (networks only); resume needs a run's "
                              "checkpoint_*.pt")
    if cfg is not None:
        if data["experiment"] != cfg.name:
            raise CheckpointError(f"checkpoint {str(path)!r} is from experiment {data['experiment']!r}, "
                                  f"not {cfg.name!r}; resume it with +experiment={data['experiment']}")
        if data["num_envs"] != cfg.algo.num_envs:
            raise CheckpointError(f"checkpoint {str(path)!r} has {data['num_envs']} envs; the config asks for "
                                  f"algo.num_envs={cfg.algo.num_envs}")
        data["env_state"] = unpack_env_state(data["env_state"])
    bad = first_non_finite(data["optimizer"].get("state", {}))
    if bad is not None:
        raise CheckpointError(f"checkpoint {str(path)!r}: optimiser state {bad} holds NaN or inf (a diverged run); "
                              "resume from an earlier checkpoint_*.pt")
    return data


def load_networks(data: dict, loss_module, path="checkpoint") -> None:
    """Every network tensor of ``data`` into ``loss_module``, or a ``CheckpointError`` saying why not.

    Strict and complete: the checkpoint must hold exactly the parameters and buffers of the
    policy built from its config (none missing, none extra, same shapes, all finite), and after
    loading each one must equal the checkpoint's (torchrl's loss modules accept some renamed keys
    silently, so the copy itself is checked).
    """
    own, src = network_tensors(loss_module.state_dict()), network_tensors(data["loss_module"])
    missing, extra = sorted(set(own) - set(src)), sorted(set(src) - set(own))
    if missing or extra:
        raise CheckpointError(f"checkpoint {str(path)!r} does not hold this policy's networks: "
                              f"missing {_few(missing)}, extra {_few(extra)} (saved by another version of the "
                              "policy graph, or not a synloco.train checkpoint)")
    check_compatible(data, loss_module)
    bad = first_non_finite(src)
    if bad is not None:
        raise CheckpointError(f"checkpoint {str(path)!r}: network parameter {bad} holds NaN or inf (a diverged "
                              "run); use an earlier checkpoint_*.pt")
    loss_module.load_state_dict(src, strict=False)
    loaded = loss_module.state_dict()
    wrong = [k for k in own if not torch.equal(loaded[k].cpu(), src[k].cpu())]
    if wrong:
        raise CheckpointError(f"checkpoint {str(path)!r}: parameters {_few(wrong)} did not load into the policy")


def network_tensors(state: dict) -> dict:
    """The actor's and critic's tensors of a loss module's state dict, without the loss's own
    coefficients (``clip_epsilon``, ``clip_value``, ...), which depend on ``algo`` and not on the policy."""
    return {k: v for k, v in state.items() if k.split(".", 1)[0].endswith("_network_params")}


def _few(keys: list[str], n: int = 3) -> str:
    """``keys`` for a message: the first ``n`` and how many more."""
    if not keys:
        return "none"
    more = f" and {len(keys) - n} more" if len(keys) > n else ""
    return f"{keys[:n]}{more}"


def check_compatible(data: dict, loss_module) -> None:
    """Network shapes of the checkpoint against ``loss_module``, naming the first mismatch."""
    own = loss_module.state_dict()
    for key, value in data["loss_module"].items():
        if key in own and own[key].shape != value.shape:
            raise CheckpointError(f"checkpoint parameter {key} has shape {tuple(value.shape)}, the policy "
                                  f"built from this config has {tuple(own[key].shape)} (other observation "
                                  f"size or planner setting?)")


def warm_start(data: dict, loss_module, old_layout: dict, new_layout: dict, path="checkpoint") -> list[str]:
    """Start a new run from a checkpoint's networks (``train(init_from=...)``); returns the padded keys.

    The optimiser, iteration and environment start fresh. Every parameter must have its shape,
    except the first layers of a network whose input grew by blocks appended at the end
    (``old_layout`` a prefix of ``new_layout``, as :func:`synloco.modules.policy.input_layout`
    gives them, e.g. ``policy.actor_privileged=[base_lin_vel]`` added): their new input columns
    start at zero, so the new policy acts exactly as the checkpoint's until training uses them.
    Likewise the actor's output may grow by action entries appended at the end (``planner.phase_rate``
    added): the new rows of its last layer and their biases start at zero (mean 0: the planner's own
    rate), their log-std at this config's initial value (which the run's std cap then caps).
    """
    for net in ("actor", "critic"):
        old, new = tuple(old_layout[net]), tuple(new_layout[net])
        if new[:len(old)] != old:
            raise CheckpointError(f"checkpoint {str(path)!r}: the {net}'s inputs {list(old)} are not a prefix of "
                                  f"this config's {list(new)}; a warm start can only append inputs")
    own, src = network_tensors(loss_module.state_dict()), network_tensors(data["loss_module"])
    if set(own) != set(src):
        diff = sorted(set(own) ^ set(src))
        raise CheckpointError(f"checkpoint {str(path)!r} has other networks than this config "
                              f"(first differing parameter {diff[0]}; planner on in one and off in the other?)")
    acts = [(src[k].shape[0], v.shape[0]) for k, v in own.items() if k.startswith("actor") and k.endswith("log_std")]
    old_act, new_act = acts[0] if acts else (0, 0)
    state, padded = {}, []
    for key, mine in own.items():
        theirs = src[key]
        if theirs.shape == mine.shape:
            state[key] = theirs
        elif theirs.ndim == 2 and mine.ndim == 2 and theirs.shape[0] == mine.shape[0] \
                and theirs.shape[1] < mine.shape[1]:
            grown = torch.zeros_like(mine)
            grown[:, :theirs.shape[1]] = theirs
            state[key], padded = grown, padded + [key]
        elif key.startswith("actor") and theirs.ndim == mine.ndim and theirs.shape[1:] == mine.shape[1:] \
                and (theirs.shape[0], mine.shape[0]) == (old_act, new_act) and old_act < new_act:
            # the actor's outputs: its last layer's rows, their biases, the log-std
            grown = mine.detach().clone() if key.endswith("log_std") else torch.zeros_like(mine)
            grown[:theirs.shape[0]] = theirs
            state[key], padded = grown, padded + [key]
        else:
            raise CheckpointError(f"checkpoint parameter {key} has shape {tuple(theirs.shape)}, the policy "
                                  f"built from this config has {tuple(mine.shape)}; a warm start can only "
                                  "widen a first layer's inputs or append actions to the actor's output")
    loss_module.load_state_dict(state, strict=False)  # the loss coefficients stay this config's
    return padded


RELEASE_KEYS = ("format", "experiment", "config", "obs_dim", "action_dim", "num_envs", "iteration",
                "frames", "lr", "loss_module")


def export_release(src, dst) -> Path:
    """A small copy of a training checkpoint with the networks only (for evaluation and play)."""
    data = read_checkpoint(src)
    dst = Path(dst)
    dst.parent.mkdir(parents=True, exist_ok=True)
    torch.save({k: data[k] for k in RELEASE_KEYS}, dst)
    return dst
