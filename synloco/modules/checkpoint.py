"""Saving and loading cloned planner weights (SYNLOCO Sec. III-B).

A planner file is a plain dict, loadable with ``torch.load(weights_only=True)``:
``{"format": FORMAT, "cpg": CPGConfig fields, "state_dict": CPGNetwork state
dict, "meta": fit report (numbers and strings)}``. The project ships the
weights fitted to the dog trot as ``synloco/assets/planner_trot.pt``
(``synloco/assets/README.md`` gives the command), so a user without the clip
can still train the feedback controller; ``synloco.modules.planner.load_planner``
wraps the loaded network in the TensorDict shell.
"""

from __future__ import annotations

import pickle
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch

from synloco.guards import first_non_finite
from synloco.modules.cpg_config import CPGConfig
from synloco.modules.cpg_network import CPGNetwork

FORMAT = "synloco.planner/1"
DEFAULT_WEIGHTS = Path(__file__).resolve().parents[1] / "assets" / "planner_trot.pt"
SHAPE_FIELDS = ("num_rbf", "rbf_sigma", "num_joints")  # must match to reuse motor weights


def save_planner(network: CPGNetwork, path: str | Path, meta: dict[str, Any] | None = None) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu().clone() for k, v in network.state_dict().items()}
    torch.save({"format": FORMAT, "cpg": network.cfg.to_dict(), "state_dict": state, "meta": meta or {}}, path)
    return path


def load_network(path: str | Path | None = None, cpg: CPGConfig | Mapping[str, Any] | None = None) -> CPGNetwork:
    """A ``CPGNetwork`` with cloned weights (default: the shipped trot weights).

    With ``cpg`` differing from the saved config in its oscillator fields only
    (alpha, frequency, phi, rate), the motor weights are reused on the new
    oscillator: the RBF centres sit at the same phases of its limit cycle, so
    the planner plays the same joint pattern per phase, at the new frequency.
    """
    path = Path(path) if path is not None else DEFAULT_WEIGHTS
    data = _read(path)
    saved = CPGConfig.from_mapping(data["cpg"])
    if cpg is not None and not isinstance(cpg, CPGConfig):
        cpg = CPGConfig.from_mapping(cpg)
    if cpg is None or cpg == saved:
        network = CPGNetwork(saved)
        network.load_state_dict(data["state_dict"])
        return network
    mismatched = [f for f in SHAPE_FIELDS if getattr(cpg, f) != getattr(saved, f)]
    if mismatched:
        raise ValueError(
            f"{path} was fitted with {', '.join(f'{f}={getattr(saved, f)}' for f in mismatched)}; "
            f"the requested config has {', '.join(f'{f}={getattr(cpg, f)}' for f in mismatched)}. "
            "Refit with `python -m synloco.bc` for that config."
        )
    network = CPGNetwork(cpg)
    network.motor.weight.data.copy_(data["state_dict"]["motor.weight"])
    return network


def load_meta(path: str | Path | None = None) -> dict[str, Any]:
    """The fit report saved with the weights."""
    return _read(Path(path) if path is not None else DEFAULT_WEIGHTS)["meta"]


def _read(path: Path) -> dict[str, Any]:
    """The planner file's dict (``weights_only`` load), or an error naming ``path`` and why it is unusable."""
    if not path.is_file():
        what = "is a directory, not a planner file" if path.is_dir() else "do not exist"
        raise FileNotFoundError(f"planner weights {path} {what} (planner.weights; `python -m synloco.bc` "
                                "writes one)")
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as e:
        raise ValueError(f"planner weights {path} hold Python objects besides tensors and numbers; an unsafe "
                         "pickle is never loaded") from e
    except Exception as e:  # empty or truncated file, not a torch file
        raise ValueError(f"planner weights {path} are corrupt or not a planner file of format {FORMAT!r} "
                         f"({type(e).__name__}{': ' + str(e).splitlines()[0] if str(e) else ''})") from e
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"planner weights {path} are not a planner file of format {FORMAT!r}")
    bad = first_non_finite(data.get("state_dict", {}))
    if bad is not None:
        raise ValueError(f"planner weights {path}: {bad} holds NaN or inf")
    return data
