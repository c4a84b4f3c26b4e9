"""Behaviour cloning of the gait planner from the dog trot: training phase 1 (SYNLOCO Sec. III-B; docs/paper_readings.md Sec. 3).

    python -m synloco.bc [cpg=clip_rate] [weights_path=...] [adam.iterations=...]

Demonstration: the clip's feet, retargeted to the Go1 and smoothed into a
periodic target (``synloco.motion``), sampled at ``samples_per_cycle`` phases
of one cycle and split at random 7:3 into train and validation samples. The
planner's input at phase p is its oscillator state ``o(p T)`` (one clip cycle
= one CPG period). Only the motor layer is fitted: a closed-form ridge fit to
the demonstration's joints by inverse kinematics, then Adam (cosine-decayed
learning rate) on the MSE between
forward kinematics of the planner's joints and the demo feet, with a penalty
outside the Go1 joint ranges. No environment interaction. Reports the RMSE of
the foot position (Euclidean, per foot, cm) on both sets, saves the weights
and PNG plots.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from synloco.modules import kinematics
from synloco.modules.checkpoint import save_planner
from synloco.modules.cpg_config import CPGConfig
from synloco.modules.cpg_network import CPGNetwork
from synloco.motion.data import DEFAULT_CLIP, data_dir
from synloco.motion.demonstration import DEFAULT_HARMONICS, load_demonstration
from synloco.motion.gait_stats import LEGS, height_correlations
from synloco.motion.plots import plot_foot_paths, plot_joint_angles
from synloco.motion.retarget import DEFAULT_LEG_SCALE, RetargetConfig

DENSE_SAMPLES = 400  # phases used for joint-range checks, correlations and plots


@dataclass(frozen=True)
class AdamConfig:
    lr: float = 1e-3
    iterations: int = 2000
    joint_limit_weight: float = 100.0  # penalty per rad^2 outside the Go1 joint ranges


@dataclass(frozen=True)
class BCConfig:
    cpg: CPGConfig = field(default_factory=CPGConfig)
    data_dir: str | None = None  # None: $SYNLOCO_DATA, else ../shared/data
    clip: str = DEFAULT_CLIP  # relative to data_dir, or absolute
    leg_scale: float | None = None  # None: Go1 / Laikago sagittal leg length (0.8466)
    foot_raise: float = 0.064  # [m]
    harmonics: int = DEFAULT_HARMONICS
    samples_per_cycle: int = 128
    val_fraction: float = 0.3
    seed: int = 0
    ridge: float = 1e-4  # closed-form warm start regulariser
    adam: AdamConfig = field(default_factory=AdamConfig)
    output_dir: str | None = None  # None: Hydra's run directory (or the working directory)
    weights_path: str | None = None  # None: <output_dir>/planner.pt
    plots: bool = True

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> BCConfig:
        valid = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - valid)
        if unknown:
            raise ValueError(f"unknown bc config keys {unknown}; valid keys: {sorted(valid)}")
        values = dict(values)
        values["cpg"] = CPGConfig.from_mapping(values.get("cpg", {}))
        values["adam"] = AdamConfig(**values.get("adam", {}))
        return cls(**values)

    def __post_init__(self):
        if not 0.0 < self.val_fraction < 1.0:
            raise ValueError(f"val_fraction must lie in (0, 1), got {self.val_fraction}")
        if self.samples_per_cycle < 10:
            raise ValueError(f"samples_per_cycle must be >= 10, got {self.samples_per_cycle}")

    @property
    def retarget(self) -> RetargetConfig:
        return RetargetConfig(leg_scale=self.leg_scale or DEFAULT_LEG_SCALE, foot_raise=self.foot_raise)

    def clip_path(self) -> Path:
        clip = Path(self.clip)
        return clip if clip.is_absolute() else data_dir(self.data_dir) / clip


@dataclass
class BCResult:
    train_rmse_cm: dict[str, float]
    val_rmse_cm: dict[str, float]
    frames_rmse_cm: dict[str, float]  # against the unsmoothed retargeted frames
    joint_min: list[float]
    joint_max: list[float]
    planner_height_corr: dict[str, float]
    demo_height_corr: dict[str, float]
    period_s: float
    weights_path: Path
    plot_paths: list[Path]
    network: CPGNetwork = field(repr=False)

    def meta(self) -> dict[str, Any]:
        keys = ("train_rmse_cm", "val_rmse_cm", "frames_rmse_cm", "joint_min", "joint_max",
                "planner_height_corr", "demo_height_corr", "period_s")
        return {k: getattr(self, k) for k in keys}


def rmse_per_foot_cm(pred: torch.Tensor, target: torch.Tensor) -> dict[str, float]:
    """sqrt(mean squared Euclidean foot error) per leg, (P, 4, 3) inputs [m] -> [cm]."""
    err = (pred - target).pow(2).sum(-1).mean(0).sqrt() * 100.0
    return {leg: float(e) for leg, e in zip(LEGS, err)}


def split_indices(n: int, val_fraction: float, seed: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Random train / validation indices (seeded)."""
    perm = torch.randperm(n, generator=torch.Generator().manual_seed(seed))
    n_val = round(n * val_fraction)
    return perm[n_val:].sort().values, perm[:n_val].sort().values


def _limit_penalty(q: torch.Tensor) -> torch.Tensor:
    lower, upper = kinematics.joint_limits(q.dtype)
    return (torch.relu(q - upper).pow(2) + torch.relu(lower - q).pow(2)).sum(-1).mean()


def fit_motor_weights(network: CPGNetwork, states: torch.Tensor, feet: torch.Tensor, cfg: BCConfig) -> None:
    """Fit ``network.motor.weight`` so FK(planner(states)) matches feet (P, 4, 3), in place."""
    phi = network.features(states).double()  # (P, H)
    joints = kinematics.inverse_kinematics(feet.double())  # (P, 12)
    gram = phi.T @ phi + cfg.ridge * torch.eye(phi.shape[1], dtype=phi.dtype)
    weight = torch.linalg.solve(gram, phi.T @ joints).T.contiguous().requires_grad_(True)  # (12, H)
    dense = network.features(network.cycle_states(torch.linspace(0, 1, DENSE_SAMPLES))).double()
    optimiser = torch.optim.Adam([weight], lr=cfg.adam.lr)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, T_max=max(cfg.adam.iterations, 1))
    target = feet.double()
    for _ in range(cfg.adam.iterations):
        optimiser.zero_grad()
        fk_loss = (kinematics.foot_positions(phi @ weight.T) - target).pow(2).mean()
        loss = fk_loss + cfg.adam.joint_limit_weight * _limit_penalty(dense @ weight.T)
        loss.backward()
        optimiser.step()
        schedule.step()
    with torch.no_grad():
        network.motor.weight.copy_(weight.detach().float())


def _planner_feet(network: CPGNetwork, phases: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    with torch.no_grad():
        joints = network(network.cycle_states(phases)).double()
    return joints, kinematics.foot_positions(joints)


def run_bc(cfg: DictConfig | Mapping[str, Any] | BCConfig, output_dir: str | Path | None = None) -> BCResult:
    """Fit, report, save weights and plots; returns the numbers (see module docstring)."""
    if not isinstance(cfg, BCConfig):
        container = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
        cfg = BCConfig.from_mapping(container)
    out = Path(output_dir or cfg.output_dir or ".")
    demo = load_demonstration(cfg.clip_path(), cfg.retarget, cfg.harmonics)
    network = CPGNetwork(cfg.cpg)

    phases = torch.arange(cfg.samples_per_cycle, dtype=torch.float64) / cfg.samples_per_cycle
    states, feet = network.cycle_states(phases), demo.feet(phases)
    train, val = split_indices(cfg.samples_per_cycle, cfg.val_fraction, cfg.seed)
    fit_motor_weights(network, states[train], feet[train], cfg)

    _, pred = _planner_feet(network, phases)
    _, pred_frames = _planner_feet(network, demo.frame_phases)
    dense_phases = torch.linspace(0, 1, DENSE_SAMPLES, dtype=torch.float64)
    dense_joints, dense_feet = _planner_feet(network, dense_phases)
    result = BCResult(
        train_rmse_cm=rmse_per_foot_cm(pred[train], feet[train]),
        val_rmse_cm=rmse_per_foot_cm(pred[val], feet[val]),
        frames_rmse_cm=rmse_per_foot_cm(pred_frames, demo.frame_feet),
        joint_min=dense_joints.min(0).values.tolist(),
        joint_max=dense_joints.max(0).values.tolist(),
        planner_height_corr=height_correlations(dense_feet[..., 2]),
        demo_height_corr=height_correlations(demo.feet(dense_phases)[..., 2]),
        period_s=network.period_s,
        weights_path=Path(cfg.weights_path) if cfg.weights_path else out / "planner.pt",
        plot_paths=[],
        network=network,
    )
    save_planner(network, result.weights_path, meta=result.meta() | {"clip": demo.clip.path.name})
    if cfg.plots:
        out.mkdir(parents=True, exist_ok=True)
        demo_joints = kinematics.inverse_kinematics(demo.feet(dense_phases))
        result.plot_paths = [
            plot_foot_paths(demo, dense_feet, dense_phases, out / "foot_paths.png"),
            plot_joint_angles(dense_phases, dense_joints, demo_joints, out / "joint_angles.png"),
        ]
    return result


def format_report(result: BCResult) -> str:
    lines = [
        "foot-position RMSE per foot [cm]; frames: vs the unsmoothed retargeted clip frames (loop seam included)",
        f"{'foot':<6}{'train cm':>10}{'val cm':>10}{'frames cm':>11}",
    ]
    for leg in LEGS:
        lines.append(
            f"{leg:<6}{result.train_rmse_cm[leg]:>10.3f}{result.val_rmse_cm[leg]:>10.3f}{result.frames_rmse_cm[leg]:>11.3f}"
        )
    names = ("hip", "thigh", "calf")
    for j, name in enumerate(names):
        lo = min(result.joint_min[j::3])
        hi = max(result.joint_max[j::3])
        lines.append(f"{name} range over the cycle [{lo:.3f}, {hi:.3f}] rad")
    corr = ", ".join(f"{k} {v:+.2f}" for k, v in result.planner_height_corr.items())
    demo = ", ".join(f"{k} {v:+.2f}" for k, v in result.demo_height_corr.items())
    lines += [
        f"foot-height correlation, planner: {corr}",
        f"foot-height correlation, demo:    {demo}",
        f"period {result.period_s:.4f} s; weights -> {result.weights_path}",
    ]
    lines += [f"plot -> {p}" for p in result.plot_paths]
    return "\n".join(lines)


@hydra.main(config_path="../conf", config_name="bc", version_base=None)
def main(cfg: DictConfig) -> None:
    output_dir = cfg.output_dir or HydraConfig.get().runtime.output_dir
    print(format_report(run_bc(cfg, output_dir)))


if __name__ == "__main__":
    main()
