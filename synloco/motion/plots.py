"""PNG plots of behaviour cloning: demo vs planner feet and joints over one cycle (SYNLOCO Sec. III-B, Fig. 8).

Uses ``matplotlib.figure.Figure`` directly (no pyplot, no global backend state).
"""

from __future__ import annotations

from pathlib import Path

import torch
from matplotlib.figure import Figure

from synloco.motion.demonstration import FootDemonstration
from synloco.motion.gait_stats import LEGS

JOINT_NAMES = ("hip", "thigh", "calf")


def plot_foot_paths(demo: FootDemonstration, planner_feet: torch.Tensor, phases: torch.Tensor, path: Path) -> Path:
    """XZ foot paths per leg in the trunk frame: clip frames, smoothed demo, planner (P, 4, 3) [m]."""
    fig = Figure(figsize=(10, 5.5), layout="constrained")
    axes = fig.subplots(2, 2)
    smooth = demo.feet(phases)
    for i, (leg, ax) in enumerate(zip(LEGS, axes.flat)):
        ax.plot(demo.frame_feet[:, i, 0] * 100, demo.frame_feet[:, i, 2] * 100, "k.", ms=5, label="clip frames (Go1)")
        ax.plot(smooth[:, i, 0] * 100, smooth[:, i, 2] * 100, "k-", lw=1, label="smoothed demo")
        ax.plot(planner_feet[:, i, 0] * 100, planner_feet[:, i, 2] * 100, "C1--", lw=1.5, label="planner FK")
        ax.set_title(leg)
        ax.set_xlabel("x, forward [cm]")
        ax.set_ylabel("z, up [cm]")
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle("Foot paths in the trunk frame: demonstration vs cloned planner")
    fig.savefig(path, dpi=120)
    return path


def plot_joint_angles(phases: torch.Tensor, planner: torch.Tensor, demo: torch.Tensor, path: Path) -> Path:
    """Joints (P, 12) over one period: planner (solid) vs demo by inverse kinematics (dotted) [rad]."""
    fig = Figure(figsize=(9, 8), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for j, (name, ax) in enumerate(zip(JOINT_NAMES, axes)):
        for i, leg in enumerate(LEGS):
            ax.plot(phases, planner[:, 3 * i + j], f"C{i}-", label=f"{leg} planner")
            ax.plot(phases, demo[:, 3 * i + j], f"C{i}:", label=f"{leg} demo (IK)")
        ax.set_ylabel(f"{name} [rad]")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=4, fontsize=7)
    axes[-1].set_xlabel("phase (one CPG period)")
    fig.suptitle("Planner joint angles over one period")
    fig.savefig(path, dpi=120)
    return path
