"""PNG figures of the evaluation, after SYNLOCO Sec. V (gait diagram, tracking, foot paths) and the ablations.

Uses ``matplotlib.figure.Figure`` directly: no pyplot, no global backend
state, no side effect on import. Every function saves one PNG, creating its
folder, and returns the path. Legs are ordered FR, FL, RR, RL.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from synloco.eval.metrics import foot_clearance, mean_std_over_repeats
from synloco.keys import LEG_NAMES

DPI = 120


def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def _check(name: str, arr: np.ndarray, shape: tuple[int | None, ...]) -> np.ndarray:
    """``arr`` if its shape matches ``shape`` (None: any size), else a ValueError."""
    if arr.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, arr.shape)):
        want = "(" + ", ".join("T" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    return arr


def plot_contact_pattern(contacts, dt: float, path: str | Path, title: str = "Gait pattern") -> Path:
    """Gait diagram: one bar per foot, dark where the foot is in stance (SYNLOCO Sec. V, Fig. "gait pattern").

    ``contacts`` is (T, 4) bool sampled every ``dt`` [s].
    """
    c = _check("contacts", np.asarray(contacts, dtype=bool), (None, 4))
    fig = Figure(figsize=(9, 2.6), layout="constrained")
    ax = fig.subplots()
    for row, leg in enumerate(LEG_NAMES):
        padded = np.concatenate(([False], c[:, row], [False]))
        edges = np.flatnonzero(padded[1:] != padded[:-1])
        spans = [(a * dt, (b - a) * dt) for a, b in zip(edges[::2], edges[1::2])]
        ax.broken_barh(spans, (row - 0.4, 0.8), facecolors=f"C{row}")
    ax.set_yticks(range(4), LEG_NAMES)
    ax.set_ylim(3.6, -0.6)
    ax.set_xlim(0.0, c.shape[0] * dt)
    ax.set_xlabel("time [s]")
    ax.set_title(f"{title} (bars: stance)")
    ax.grid(axis="x", alpha=0.3)
    return _save(fig, path)


def plot_velocity_tracking(
    t, command, velocities, path: str | Path, title: str = "Forward velocity tracking"
) -> Path:
    """Command vs measured velocity, mean +- std band over repeats (SYNLOCO Sec. V, Fig. "velocity tracking").

    ``t`` (T,) [s], ``command`` (T,) [m/s], ``velocities`` (R, T) [m/s], one row per repeat.
    """
    t = _check("t", np.asarray(t, dtype=np.float64), (None,))
    command = _check("command", np.asarray(command, dtype=np.float64), (t.size,))
    v = _check("velocities", np.atleast_2d(np.asarray(velocities, dtype=np.float64)), (None, t.size))
    mean, std = mean_std_over_repeats(v)
    fig = Figure(figsize=(7, 3.8), layout="constrained")
    ax = fig.subplots()
    ax.plot(t, command, "k--", lw=1.5, label="command")
    ax.plot(t, mean, "C0-", lw=1.5, label=f"measured, mean of {v.shape[0]}")
    ax.fill_between(t, mean - std, mean + std, color="C0", alpha=0.25, lw=0, label="+- 1 std")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("forward velocity [m/s]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_foot_trajectories_xz(
    foot_pos_b,
    path: str | Path,
    foot_pos_des_b=None,
    contacts=None,
    title: str = "Foot trajectories in the trunk frame",
    floor_z: float | None = None,
) -> Path:
    """XZ foot paths per leg in the body frame: actual vs planner baseline (SYNLOCO Sec. V, Fig. "foot trajectories").

    ``foot_pos_b`` and ``foot_pos_des_b`` are (T, 4, 3) [m] (the env's
    ``foot_pos_b`` and ``foot_pos_des_b``). With ``contacts`` (T, 4) bool, a
    dashed line marks each foot's mean clearance above its stance level
    (:func:`synloco.eval.metrics.foot_clearance`). With ``floor_z`` [m] (the
    foot-position term's ``reward.foot_position_floor``), a dotted line draws the
    term's target: the planner baseline with every height below ``floor_z`` raised to it.
    """
    if floor_z is not None and (foot_pos_des_b is None or not floor_z < 0.0):
        raise ValueError(f"floor_z needs foot_pos_des_b and a height below the trunk (negative) [m]; got {floor_z!r}")
    actual = _check("foot_pos_b", np.asarray(foot_pos_b, dtype=np.float64), (None, 4, 3))
    desired = None
    if foot_pos_des_b is not None:
        desired = _check("foot_pos_des_b", np.asarray(foot_pos_des_b, dtype=np.float64), actual.shape)
    clearance = stance_z = None
    if contacts is not None:
        c = _check("contacts", np.asarray(contacts, dtype=bool), actual.shape[:2])
        clearance = foot_clearance(actual, c)
        stance_z = np.array([actual[c[:, i], i, 2].mean() if c[:, i].any() else np.nan for i in range(4)])
    fig = Figure(figsize=(10, 5.5), layout="constrained")
    axes = fig.subplots(2, 2)
    for i, (leg, ax) in enumerate(zip(LEG_NAMES, axes.flat)):
        if desired is not None:
            ax.plot(desired[:, i, 0] * 100, desired[:, i, 2] * 100, "k-", lw=1, label="planner baseline")
        if floor_z is not None:
            target_z = np.maximum(desired[:, i, 2], floor_z)
            ax.plot(desired[:, i, 0] * 100, target_z * 100, "k:", lw=1.5, label="target on the floor")
        ax.plot(actual[:, i, 0] * 100, actual[:, i, 2] * 100, f"C{i}-", lw=1, alpha=0.8, label="actual")
        if clearance is not None and np.isfinite(clearance[i]):
            level = (stance_z[i] + clearance[i]) * 100
            ax.axhline(level, color="0.3", ls="--", lw=1, label=f"mean clearance {clearance[i] * 100:.1f} cm")
        ax.set_title(leg)
        ax.set_xlabel("x, forward [cm]")
        ax.set_ylabel("z, up [cm]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title)
    return _save(fig, path)


def plot_foot_path_3d(
    foot_pos,
    path: str | Path,
    foot_pos_des=None,
    leg: str = "RL",
    title: str | None = None,
) -> Path:
    """3D path of one foot (T, 3) [m] beside the planner baseline (T, 3) in black.

    Any frame, the body frame as in SYNLOCO Sec. V (Fig. "rear left foot trajectories").
    """
    actual = _check("foot_pos", np.asarray(foot_pos, dtype=np.float64), (None, 3))
    fig = Figure(figsize=(6, 5), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    if foot_pos_des is not None:
        desired = _check("foot_pos_des", np.asarray(foot_pos_des, dtype=np.float64), actual.shape)
        ax.plot(*(desired.T * 100), "k-", lw=1.5, label="planner baseline")
    ax.plot(*(actual.T * 100), "C1-", lw=1, label="actual")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.set_zlabel("z [cm]")
    ax.set_title(title or f"{leg} foot path")
    ax.legend(fontsize=8)
    return _save(fig, path)


def _draw_curves(ax, curves, ylabel: str, title: str) -> None:
    for k, (label, (steps, values)) in enumerate(curves.items()):
        steps = _check(f"steps of {label!r}", np.asarray(steps, dtype=np.float64), (None,))
        vals = _check(f"values of {label!r}", np.atleast_2d(np.asarray(values, dtype=np.float64)), (None, steps.size))
        mean, std = mean_std_over_repeats(vals)
        ax.plot(steps, mean, f"C{k}-", lw=1.5, label=f"{label} ({vals.shape[0]} seeds)")
        ax.fill_between(steps, mean - std, mean + std, color=f"C{k}", alpha=0.2, lw=0)
    ax.set_xlabel("env steps")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def plot_learning_curves(
    curves: Mapping[str, tuple[Sequence[float], Sequence[Sequence[float]]]],
    path: str | Path,
    ylabel: str,
    title: str = "Learning curves",
) -> Path:
    """Metric vs env steps per experiment, mean +- std over seeds (the CPG / behaviour-cloning ablations).

    ``curves`` maps an experiment label to ``(steps (S,), values (seeds, S))``.
    """
    if not curves:
        raise ValueError("curves is empty: give at least one experiment")
    fig = Figure(figsize=(7, 4), layout="constrained")
    _draw_curves(fig.subplots(), curves, ylabel, title)
    return _save(fig, path)


def plot_learning_panels(
    panels: Mapping[str, Mapping[str, tuple[Sequence[float], Sequence[Sequence[float]]]]],
    path: str | Path,
    title: str = "Learning curves",
) -> Path:
    """Several metrics in one figure, one panel each: ``panels`` maps a y label to curves as
    :func:`plot_learning_curves` takes them."""
    if not panels or not all(panels.values()):
        raise ValueError("panels is empty or has an empty panel: give at least one experiment per panel")
    cols = min(2, len(panels))
    rows = -(-len(panels) // cols)
    fig = Figure(figsize=(6 * cols, 3.6 * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    for ax, (ylabel, curves) in zip(axes, panels.items()):
        _draw_curves(ax, curves, ylabel, ylabel)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    fig.suptitle(title)
    return _save(fig, path)


def plot_speed_panels(
    panels: Mapping[str, Mapping[tuple[str, str], tuple[Sequence[float], Sequence[Sequence[float]]]]],
    path: str | Path,
    title: str = "Evaluation against the commanded speed",
) -> Path:
    """Evaluation metrics against the commanded forward speed, one panel each (the ablations' gaits).

    ``panels`` maps a y label to ``{(experiment, preset): (speeds (S,), values (seeds, S))}``, NaN
    where a seed has no value (no foot lifted: no frequency to measure). A point is the mean over the
    seeds that have it, its bar their std; an experiment keeps its colour and a preset its line style
    in every panel.
    """
    if not panels or not all(panels.values()):
        raise ValueError("panels is empty or has an empty panel: give at least one experiment per panel")
    experiments = list(dict.fromkeys(e for curves in panels.values() for e, _ in curves))
    presets = list(dict.fromkeys(p for curves in panels.values() for _, p in curves))
    cols = min(3, len(panels))
    rows = -(-len(panels) // cols)
    fig = Figure(figsize=(4.6 * cols, 3.4 * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    for ax, (ylabel, curves) in zip(axes, panels.items()):
        for (experiment, preset), (speeds, values) in curves.items():
            x = _check(f"speeds of {experiment!r}", np.asarray(speeds, dtype=np.float64), (None,))
            v = _check(f"values of {experiment!r}", np.atleast_2d(np.asarray(values, dtype=np.float64)), (None, x.size))
            with warnings.catch_warnings():  # a speed no seed has stays NaN: not drawn
                warnings.simplefilter("ignore", RuntimeWarning)
                mean, std = np.nanmean(v, axis=0), np.nanstd(v, axis=0)
            k, dash = experiments.index(experiment), "-" if presets.index(preset) == 0 else "--"
            ax.errorbar(x, mean, yerr=std, fmt=f"C{k}o{dash}", ms=4, lw=1.3, capsize=2,
                        label=f"{experiment}, {preset} ({v.shape[0]} seed{'s' * (v.shape[0] > 1)})")
        ax.set_xlabel("commanded v_x (m/s)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    fig.suptitle(title)
    return _save(fig, path)
