"""The paper's experiments in simulation: ``python -m synloco.evaluate checkpoint=PATH``.

SYNLOCO Sec. V (docs/paper_readings.md Sec. 7) measured on the real Go1; this module runs the
same protocols on a trained policy, in MuJoCo, on flat ground under the
training randomisation (trunk mass, foot friction, sensor noise; no pushes)
unless a protocol says otherwise:

- ``ramp``: forward command 0 -> 1 m/s over ``ramp`` s, then 1 m/s for
  ``hold`` s; ``repeats`` robots, one repeat each (mean +- std over time);
- ``fixed``: forward commands 0.25, 0.5, 0.75, 1.0 m/s (v_y = w_z = 0) for
  ``fixed`` s, the first ``discard`` s dropped: trunk states (the paper's
  table), gait (frequency, diagonal/adjacent relations, duty factor, class),
  feet (clearance, step length, stance slip, share of the planned swing on the ground, XZ and 3D
  trajectories);
- ``robustness``: 11 kg payload at 0.8 m/s, 10 deg uphill and downhill, soft
  ground, a foot-friction sweep (randomisation off so the friction holds),
  pushes, and the ``menagerie`` contact preset (sim-to-sim): survival rate,
  the forward speed achieved (mean, fraction of the command, tracking error)
  and the heading change over the run;
- ``joystick``: smooth time-varying v*_x in [0, 1] m/s, v*_y in [-0.5, 0.5] m/s and w*_z in
  [-1, 1] rad/s, all three channels at once (the paper drives v*_x and w*_z; ``joystick.vy_max=0``).

The "varying" column of the trunk table pools the ramp and joystick runs.

Every robot acts deterministically (the actor's mean). Quantities are the
simulator's truth (the env's keys and the MuJoCo state), never the noisy
observation. A robot stops counting at its first termination (a fall) and
counts against the survival rate. The task's own command resampling is
disabled; each protocol imposes its commands every step with
:meth:`synloco.envs.batched.Go1Env.set_commands`, after ``settle`` s at zero
command that let the robot land from its spawn (not recorded).

Outputs in ``out_dir`` (default ``outputs/eval/<checkpoint name>``, ignored by
git): PNG plots, ``trunk_states.md/.csv``, ``metrics.json`` (every number; nan
as null), ``eval_config.yaml`` and ``report.md``; an earlier evaluation's files
there are removed first. Each protocol prints a line as it finishes.
``evaluate(cfg)`` is importable; the Hydra entry point at the bottom only wraps it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
import warnings
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from synloco import keys as K
from synloco.eval import metrics as M
from synloco.eval import plots as P
from synloco.eval.report import Section, markdown_table, trunk_table_markdown, write_report, write_trunk_table

PROTOCOLS = ("ramp", "fixed", "robustness", "joystick")
# what every protocol needs of the task, whatever the config: commands come from the protocol, no time limit,
# and the ground is the protocol's (a policy trained on slopes drawn per episode is evaluated on the flat
# ground or on the slope a protocol names)
# every protocol robot starts facing +x: the slope scenarios' floor rises along +x, so "uphill" is uphill
PROTOCOL_TASK = {"command_resample_s": 1.0e9, "episode_length_s": 1.0e6, "slope_prob": 0.0, "heading_prob": 0.0,
                 "spawn_yaw_range": 0.0, "mix_contact_prob": 0.0}


# ---------------------------------------------------------------------------
# config schema (conf/evaluate.yaml fills it)
# ---------------------------------------------------------------------------
@dataclass
class Durations:
    """Protocol durations [s] (the paper gives only the 1 s hold)."""

    settle: float = 1.0  # zero command after the spawn, not recorded
    ramp: float = 5.0  # 0 -> 1 m/s
    hold: float = 1.0  # then 1 m/s
    fixed: float = 10.0  # per fixed command
    discard: float = 2.0  # dropped from the start of fixed / robustness runs
    robustness: float = 10.0  # per scenario
    joystick: float = 20.0


@dataclass
class Scenario:
    """A robustness run: forward command and scene/task overrides."""

    vx: float = 0.5  # forward command [m/s]
    model: Dict[str, Any] = field(default_factory=dict)  # ModelConfig fields
    task: Dict[str, Any] = field(default_factory=dict)  # TaskConfig fields
    duration_s: Optional[float] = None  # None: durations.robustness; quick mode always uses the quick one
    num_robots: Optional[int] = None  # None: the config's num_robots


@dataclass
class Joystick:
    """Smooth driving commands: v*_x = vx_max (1 - cos(2 pi t / vx_period)) / 2,
    v*_y = vy_max sin(2 pi t / vy_period), w*_z = wz_max sin(2 pi t / wz_period)."""

    vx_max: float = 1.0  # m/s
    vx_period_s: float = 10.0
    vy_max: float = 0.5  # m/s; 0: the paper's protocol (forward and yaw only)
    vy_period_s: float = 13.0
    wz_max: float = 1.0  # rad/s
    wz_period_s: float = 7.0


@dataclass
class EvalConfig:
    """The evaluation's options; ``conf/evaluate.yaml`` holds the paper's scenarios and task defaults."""

    checkpoint: Optional[str] = None  # None: the shipped policy (synloco/assets/policy_synloco.pt)
    out_dir: Optional[str] = None  # None: outputs/eval/<checkpoint name>
    protocols: List[str] = field(default_factory=lambda: list(PROTOCOLS))
    num_robots: int = 8  # robots per fixed command and per robustness scenario
    repeats: int = 5  # ramp repeats (one robot each)
    seed: int = 0
    contact: Optional[str] = None  # contact preset for every run (its own solver options); None: as trained
    quick: bool = False  # use quick_durations (tests, smoke runs)
    durations: Durations = field(default_factory=Durations)
    quick_durations: Durations = field(default_factory=lambda: Durations(
        settle=0.3, ramp=0.8, hold=0.2, fixed=1.2, discard=0.2, robustness=0.6, joystick=1.0))
    speeds: List[float] = field(default_factory=lambda: [0.25, 0.5, 0.75, 1.0])  # m/s
    gait_plot_speed: float = 0.5  # contact diagram and 3D foot path at this speed [m/s]
    task: Dict[str, Any] = field(default_factory=dict)  # TaskConfig overrides for every run
    robustness: Dict[str, Scenario] = field(default_factory=dict)
    scenarios: Optional[List[str]] = None  # run only these robustness scenarios; None: all
    friction_sweep: List[float] = field(default_factory=list)  # foot friction coefficients
    friction_vx: float = 0.5  # m/s
    joystick: Joystick = field(default_factory=Joystick)
    plots: bool = True
    torch_threads: int = 1
    nthread: int = 1  # MuJoCo batch threads


def register_configs() -> None:
    """Register the schema (``evaluate_schema``) in Hydra's ConfigStore."""
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(name="evaluate_schema", node=EvalConfig)


def validate(cfg) -> None:
    """Checks the schema cannot express."""
    bad = [p for p in cfg.protocols if p not in PROTOCOLS]
    if bad:
        raise ValueError(f"Unknown protocols {bad}; valid choices: {list(PROTOCOLS)}")
    for name in ("num_robots", "repeats"):
        if cfg[name] < 1:
            raise ValueError(f"{name} must be >= 1, got {cfg[name]!r}")
    d = durations(cfg)
    for name, value in dataclasses.asdict(d).items():
        if not (value >= 0 and math.isfinite(value)):
            raise ValueError(f"duration {name} must be >= 0 s, got {value!r}")
    if d.discard >= min(d.fixed, d.robustness):
        raise ValueError(f"discard ({d.discard} s) must be shorter than the fixed ({d.fixed} s) "
                         f"and robustness ({d.robustness} s) runs")
    if cfg.get("scenarios") is not None:
        known = robustness_scenarios(cfg, selected=False)
        bad = [name for name in cfg.scenarios if name not in known]
        if bad:
            raise ValueError(f"Unknown scenarios {bad}; valid choices: {list(known)}")
    for name, sc in robustness_scenarios(cfg).items():
        if sc.duration_s is not None and not sc.duration_s > d.discard:
            raise ValueError(f"robustness.{name}.duration_s ({sc.duration_s!r}) must be longer than "
                             f"discard ({d.discard} s)")
        if sc.num_robots is not None and sc.num_robots < 1:
            raise ValueError(f"robustness.{name}.num_robots must be >= 1, got {sc.num_robots!r}")


def durations(cfg) -> Durations:
    """The durations in use: ``quick_durations`` when ``quick``, else ``durations``."""
    node = cfg.quick_durations if cfg.quick else cfg.durations
    return Durations(**OmegaConf.to_container(node, resolve=True)) if OmegaConf.is_config(node) else node


def _plain(node) -> Any:
    return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node


# ---------------------------------------------------------------------------
# rollouts: truth from the simulator, time-major (T, N, ...)
# ---------------------------------------------------------------------------
@dataclass
class Rollout:
    """What one protocol run recorded after each policy step (t = dt, 2 dt, ...), time-major.

    ``commands`` (T, N, 3) are those the step acted on; ``lin_vel`` / ``ang_vel``
    (T, N, 3) body frame [m/s, rad/s]; ``height`` (T, N) above the terrain [m];
    ``pitch`` / ``roll`` (T, N) [rad] of the trunk quaternion; ``contact``
    (T, N, 4) bool; ``foot_w`` (T, N, 4, 3) world foot positions [m];
    ``foot_b`` / ``foot_des_b`` (T, N, 4, 3) actual and planner-baseline feet in
    the body frame [m]; ``specific_power`` (T, N) the joints' mechanical power
    sum |tau qdot| over the robot's weight m g [m/s]; ``phase`` (T, N) the planner's
    gait phase in [0, 1) the step acted on (:func:`synloco.eval.metrics.planner_phase`;
    nan without a planner); ``alive`` (T, N) False from a robot's first termination on.
    """

    dt: float
    commands: np.ndarray
    lin_vel: np.ndarray
    ang_vel: np.ndarray
    height: np.ndarray
    pitch: np.ndarray
    roll: np.ndarray
    contact: np.ndarray
    foot_w: np.ndarray
    foot_b: np.ndarray
    foot_des_b: np.ndarray
    specific_power: np.ndarray
    phase: np.ndarray
    alive: np.ndarray
    survived: np.ndarray  # (N,) bool: never terminated, settling included
    first_step: int = 0  # protocol step of the first sample (after() drops samples)

    _META = ("dt", "survived", "first_step")

    @property
    def t(self) -> np.ndarray:
        """(T,) time of each sample since the protocol started [s]."""
        return (self.first_step + np.arange(self.alive.shape[0]) + 1) * self.dt

    def after(self, start_s: float) -> Rollout:
        """The samples from ``start_s`` [s] on (e.g. dropping the first 2 s)."""
        k = int(round(start_s / self.dt))
        series = {f: getattr(self, f)[k:] for f in self._series()}
        return Rollout(dt=self.dt, survived=self.survived, first_step=self.first_step + k, **series)

    def head(self, seconds: float) -> Rollout:
        """The first ``seconds`` [s] of samples (with :meth:`after`, a window of the run)."""
        k = int(round(seconds / self.dt))
        series = {f: getattr(self, f)[:k] for f in self._series()}
        return Rollout(dt=self.dt, survived=self.survived, first_step=self.first_step, **series)

    def select(self, robots) -> Rollout:
        """Robots ``robots`` (indices or a bool mask) only."""
        series = {f: getattr(self, f)[:, robots] for f in self._series()}
        return Rollout(dt=self.dt, survived=self.survived[robots], first_step=self.first_step, **series)

    @classmethod
    def _series(cls) -> list[str]:
        """The time-major array fields."""
        return [f.name for f in dataclasses.fields(cls) if f.name not in cls._META]

    def alive_steps(self) -> np.ndarray:
        """(N,) samples of each robot before its first termination."""
        return self.alive.sum(0)


def _with_nthread(pol, nthread: int):
    """``pol`` with its env config's MuJoCo thread count replaced (the checkpoint's is for training)."""
    cfg = pol.cfg.copy()
    OmegaConf.set_struct(cfg, False)
    cfg.env.nthread = int(nthread)
    return dataclasses.replace(pol, cfg=cfg)


# the env.model options over a contact preset's physics, and the value that leaves the preset's own
SOLVER_OPTIONS = {"impratio": None, "noslip_iterations": 0}


def make_protocol_env(pol, cfg, num_envs: int, model: dict | None = None, task: dict | None = None):
    """The eval env: ``cfg.task``, ``task``, then :data:`PROTOCOL_TASK` over the training task;
    ``cfg.contact`` then ``model`` over the training scene.

    A contact preset named here is that preset's physics: a training run's solver options over the preset
    (:data:`SOLVER_OPTIONS`) are dropped with it unless ``model`` sets them too.
    """
    from synloco.policy_io import make_eval_env

    model_over = {} if cfg.contact is None else {"contact": cfg.contact}
    model_over.update(_plain(model) or {})
    if "contact" in model_over:
        for key, preset_value in SOLVER_OPTIONS.items():
            model_over.setdefault(key, preset_value)
    task_over = {**(_plain(cfg.task) or {}), **(_plain(task) or {}), **PROTOCOL_TASK}
    return make_eval_env(pol, num_envs, model=model_over, task=task_over, seed=int(cfg.seed))


def act(pol, td):
    """The deterministic action (the actor's mean) for the env's latest output ``td``."""
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
        return pol.policy(td)


def run_rollout(pol, env, commands: Callable[[int], np.ndarray], steps: int, settle_steps: int = 0) -> Rollout:
    """``settle_steps`` at zero command, then ``steps`` steps of ``commands(k)`` (N, 3), recorded.

    Commands are imposed before every step (the task's resampling must be off: :data:`PROTOCOL_TASK`).
    """
    from torchrl.envs.utils import step_mdp

    base = env.base_env
    n = base.batch_size[0]
    task, backend = base.task, base.backend
    rows: dict[str, list] = {k: [] for k in ("commands", "lin_vel", "ang_vel", "height", "quat", "contact",
                                             "foot_w", "foot_b", "foot_des_b", "specific_power", "phase", "alive")}
    alive = np.ones(n, bool)
    td = env.reset()
    weight = backend.total_mass() * M.GRAVITY  # the episode's randomised masses
    for k in range(settle_steps + steps):
        cmd = np.zeros((n, 3)) if k < settle_steps else np.asarray(commands(k - settle_steps), float)
        base.set_commands(np.broadcast_to(cmd, (n, 3)).copy(), td)
        td = env.step(act(pol, td))
        nxt = td["next"]
        phase = M.planner_phase(td[K.CPG_SIGNAL].numpy()) if K.CPG_SIGNAL in td.keys() else np.full(n, np.nan)
        alive &= ~nxt["terminated"].reshape(n).numpy()
        if k >= settle_steps:
            rows["commands"].append(nxt[K.COMMANDS].numpy())
            rows["lin_vel"].append(nxt[K.BASE_LIN_VEL].numpy())
            rows["ang_vel"].append(nxt[K.BASE_ANG_VEL].numpy())
            rows["height"].append(nxt[K.BASE_HEIGHT].reshape(n).numpy())
            rows["quat"].append(backend.qpos[:, 3:7].copy())
            rows["contact"].append(nxt[K.FOOT_CONTACT].numpy())
            rows["foot_w"].append(backend.site_xpos[:, task.foot_sites].copy())
            rows["foot_b"].append(nxt[K.FOOT_POS_B].numpy())
            rows["foot_des_b"].append(nxt[K.FOOT_POS_DES_B].numpy())
            power = np.abs(backend.actuator_force * backend.actuator_velocity).sum(1)
            rows["specific_power"].append(power / weight)
            rows["phase"].append(phase)
            rows["alive"].append(alive.copy())
        td = step_mdp(td)
    arr = {k: np.stack(v) for k, v in rows.items()}
    pitch, roll = M.pitch_roll_from_quat(arr.pop("quat"))
    return Rollout(dt=base.control_dt, pitch=pitch, roll=roll, survived=alive.copy(), **arr)


# ---------------------------------------------------------------------------
# metrics of a rollout
# ---------------------------------------------------------------------------
NAN = float("nan")


def _nanmean(values, axis=0):
    """Mean ignoring nan, nan (no warning) where every value is nan."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(np.asarray(values, dtype=np.float64), axis=axis)


def trunk_stats(r: Rollout, with_velocity: bool = True) -> dict[str, float]:
    """:func:`~synloco.eval.metrics.trunk_state_stats` over the valid (alive) samples; nan if none."""
    v = r.alive
    if not v.any():
        return {k: NAN for k in M.TRUNK_TABLE_ROWS}
    vel = r.lin_vel[..., 0][v] if with_velocity else None
    return M.trunk_state_stats(vel, r.height[v], r.pitch[v], r.roll[v])


def channel_tracking(r: Rollout, channel: int) -> dict[str, float]:
    """Command channel ``channel`` (0 v_x, 1 v_y [m/s], 2 w_z [rad/s]) against its measured velocity over
    the valid samples: mean, std, mae, rmse; nan where no sample is valid."""
    v = r.alive
    if not v.any():
        return {"mean": NAN, "std": NAN, "mae": NAN, "rmse": NAN}
    measured = r.ang_vel[..., 2] if channel == 2 else r.lin_vel[..., channel]
    return M.tracking_stats(measured[v], r.commands[..., channel][v])


def forward_tracking(r: Rollout) -> dict[str, float]:
    """Forward velocity vs command over the valid samples: mean, std, mae, rmse [m/s]."""
    return channel_tracking(r, 0)


def yaw_drift(r: Rollout) -> float:
    """Asked to walk straight (w*_z = 0): each robot's mean w_z over its alive samples, in absolute
    value, averaged over robots [rad/s]; nan if none is alive."""
    alive = r.alive.astype(np.float64)
    n = alive.sum(0)
    if not (n > 0).any():
        return NAN
    mean_wz = (r.ang_vel[..., 2] * alive).sum(0)[n > 0] / n[n > 0]
    return float(np.abs(mean_wz).mean())


def robot_gait(r: Rollout, i: int) -> dict[str, Any] | None:
    """Gait and foot metrics of robot ``i`` over its alive samples; None under two gait cycles' worth (1.3 s)."""
    n = int(r.alive_steps()[i])
    if n * r.dt < 1.3:
        return None
    c = r.contact[:n, i]
    rel = M.phase_relations(c, r.dt)
    clearance = M.foot_clearance(r.foot_w[:n, i, :, 2], c)
    step = M.step_length(r.foot_w[:n, i], c)
    slip = M.stance_slip(r.foot_w[:n, i], c)
    front, rear = M.front_rear_mean(clearance)
    swing_contact = M.planned_swing_contact(c, r.foot_des_b[:n, i])
    swing_front, swing_rear = M.front_rear_mean(swing_contact)
    return {
        "frequency_hz": rel.frequency_hz, "gait": M.classify_gait(rel),
        "duty_factor": M.duty_factor(c).tolist(),
        "diagonal_correlation": rel.diagonal_correlation, "adjacent_correlation": rel.adjacent_correlation,
        "diagonal_agreement": rel.diagonal_agreement, "adjacent_agreement": rel.adjacent_agreement,
        "clearance_m": clearance.tolist(), "clearance_front_m": front, "clearance_rear_m": rear,
        "step_length_m": step.tolist(), "stance_slip_m": slip.tolist(),
        "planned_swing_contact": swing_contact.tolist(), "planned_swing_contact_front": swing_front,
        "planned_swing_contact_rear": swing_rear,
    }


def gait_summary(r: Rollout) -> dict[str, Any]:
    """:func:`robot_gait` averaged over robots (nan-aware); gait class counts; robots used."""
    per_robot = [g for g in (robot_gait(r, i) for i in range(r.alive.shape[1])) if g is not None]
    out: dict[str, Any] = {"robots": len(per_robot), "gait_counts": dict(Counter(g["gait"] for g in per_robot))}
    if not per_robot:
        return out
    for key, value in per_robot[0].items():
        if key != "gait":
            mean = _nanmean([g[key] for g in per_robot])
            out[key] = mean.tolist() if np.ndim(mean) else float(mean)
    out["gait"] = Counter(g["gait"] for g in per_robot).most_common(1)[0][0]
    out["step_length_mean_m"] = float(_nanmean(out["step_length_m"]))
    out["stance_slip_mean_m"] = float(_nanmean(out["stance_slip_m"]))
    return out


def _plot_robot(r: Rollout) -> int | None:
    """The robot to plot: the first survivor, else the one alive longest (None if none recorded)."""
    steps = r.alive_steps()
    if steps.max(initial=0) < 2:
        return None
    return int(np.flatnonzero(r.survived)[0]) if r.survived.any() else int(np.argmax(steps))


# ---------------------------------------------------------------------------
# protocols
# ---------------------------------------------------------------------------
@dataclass
class Context:
    """What every protocol needs: the policy, the config, durations, output folder, collected sections."""

    pol: Any
    cfg: Any
    d: Durations
    out: Path
    sections: list = field(default_factory=list)
    varying: list = field(default_factory=list)  # rollouts pooled into the "varying" trunk column

    def steps(self, seconds: float) -> int:
        return int(round(seconds / self.dt))

    @property
    def dt(self) -> float:
        return float(self.pol.cfg.env.model.timestep) * int(self.pol.cfg.env.task.n_substeps)


def ramp_protocol(ctx: Context) -> dict:
    """Ramp 0 -> 1 m/s then hold (SYNLOCO Sec. V, Fig. "velocity tracking"), ``repeats`` robots."""
    d, n = ctx.d, int(ctx.cfg.repeats)
    env = make_protocol_env(ctx.pol, ctx.cfg, n)
    steps = ctx.steps(d.ramp + d.hold)

    def command(k: int) -> np.ndarray:  # step k acts at t = k dt; the last one at ramp + hold - dt
        return np.array([M.ramp_command(k * ctx.dt, d.ramp, d.hold, 1.0), 0.0, 0.0])

    r = run_rollout(ctx.pol, env, command, steps, ctx.steps(d.settle))
    ctx.varying.append(r)
    out = {"repeats": n, "survival_rate": M.survival_rate(~r.alive), "tracking": forward_tracking(r)}
    hold = r.after(d.ramp)
    out["hold_tracking"] = forward_tracking(hold)
    images = []
    if r.survived.any():
        traces = r.lin_vel[:, r.survived, 0].T
        mean, std = M.mean_std_over_repeats(traces)
        out["mean_abs_error_of_mean_trace"] = float(np.abs(mean - r.commands[:, 0, 0]).mean())
        out["mean_std_over_repeats"] = float(std.mean())
        if ctx.cfg.plots:
            images.append(P.plot_velocity_tracking(
                r.t, r.commands[:, 0, 0], traces, ctx.out / "velocity_tracking.png",
                title=f"Ramp 0 -> 1 m/s in {d.ramp:g} s, hold {d.hold:g} s ({int(r.survived.sum())} repeats)"))
    t = out["tracking"]
    ctx.sections.append(Section(
        "Velocity tracking (ramp)",
        f"Forward command ramped 0 -> 1 m/s over {d.ramp:g} s, then held {d.hold:g} s; {n} repeats "
        f"(one robot each, own randomisation draw). Survival {out['survival_rate']:.0%}; "
        f"mean |v*_x - v_x| {_fmt(t['mae'])} m/s over the run, "
        f"{_fmt(out['hold_tracking']['mae'])} m/s during the hold (mean v_x {_fmt(out['hold_tracking']['mean'])} "
        "m/s). The paper attributes its high-speed lag to the missing trunk velocity observation.",
        images=images))
    return out


def fixed_protocol(ctx: Context) -> dict:
    """Fixed forward commands: trunk states, gait and feet per speed (SYNLOCO Sec. V)."""
    d, cfg, n = ctx.d, ctx.cfg, int(ctx.cfg.num_robots)
    speeds = [float(v) for v in cfg.speeds]
    env = make_protocol_env(ctx.pol, cfg, n * len(speeds))
    per_robot = np.repeat(np.array([[v, 0.0, 0.0] for v in speeds]), n, axis=0)
    r = run_rollout(ctx.pol, env, lambda k: per_robot, ctx.steps(d.fixed), ctx.steps(d.settle)).after(d.discard)
    results, images = {}, []
    for j, v in enumerate(speeds):
        rv = r.select(slice(j * n, (j + 1) * n))
        cot = M.cost_of_transport(rv.specific_power, np.hypot(rv.lin_vel[..., 0], rv.lin_vel[..., 1]), rv.alive)
        results[f"{v:g}"] = {"survival_rate": M.survival_rate(~rv.alive), "trunk": trunk_stats(rv),
                             "tracking": forward_tracking(rv), "yaw_drift": yaw_drift(rv), "gait": gait_summary(rv),
                             "cost_of_transport": _nanmean(cot).item()}
        if cfg.plots:
            images += _foot_plots(ctx, rv, v, is_gait_speed=math.isclose(v, cfg.gait_plot_speed))
    _fixed_sections(ctx, results, images)
    return results


def _foot_plots(ctx: Context, r: Rollout, v: float, is_gait_speed: bool) -> list[Path]:
    """XZ foot trajectories at speed ``v``; at the gait speed also the contact diagram and RL's 3D path."""
    i = _plot_robot(r)
    if i is None:
        return []
    n = min(int(r.alive_steps()[i]), ctx.steps(3.0))
    rb, rl = r.select([i]), K.LEG_NAMES.index("RL")
    foot_b, des_b, c = rb.foot_b[:n, 0], rb.foot_des_b[:n, 0], rb.contact[:n, 0]
    paths = [P.plot_foot_trajectories_xz(
        foot_b, ctx.out / f"foot_xz_{v:g}.png", foot_pos_des_b=des_b, contacts=c,
        title=f"Foot trajectories, body frame, {v:g} m/s (black: planner baseline)",
        floor_z=ctx.pol.cfg.reward.get("foot_position_floor"))]  # .get: checkpoints saved before the key
    if is_gait_speed:
        paths.insert(0, P.plot_contact_pattern(c, r.dt, ctx.out / f"contact_pattern_{v:g}.png",
                                               title=f"Gait pattern at {v:g} m/s"))
        paths.append(P.plot_foot_path_3d(foot_b[:, rl], ctx.out / f"foot_path_3d_RL_{v:g}.png",
                                         foot_pos_des=des_b[:, rl], leg="RL",
                                         title=f"RL foot path, body frame, {v:g} m/s"))
    return paths


def _fixed_sections(ctx: Context, results: dict, images: list) -> None:
    d = ctx.d
    header = ["command (m/s)", "survival", "v_x mean (m/s)", "v_x abs. error (m/s)", "yaw drift (rad/s)",
              "gait (robots)", "freq (Hz)",
              "duty factor", "diag corr", "adj corr", "clearance front/rear (cm)", "step length (m)",
              "stance slip (cm)", "cost of transport"]
    rows = []
    for v, res in results.items():
        g, t = res["gait"], res["tracking"]
        counts = ", ".join(f"{k} {c}" for k, c in g["gait_counts"].items()) or "/"
        rows.append([v, f"{res['survival_rate']:.0%}", t["mean"], t["mae"], res["yaw_drift"], counts,
                     g.get("frequency_hz", NAN),
                     _nanmean(g["duty_factor"]).item() if "duty_factor" in g else NAN,
                     g.get("diagonal_correlation", NAN), g.get("adjacent_correlation", NAN),
                     f"{_fmt(100 * g.get('clearance_front_m', NAN), 1)} / {_fmt(100 * g.get('clearance_rear_m', NAN), 1)}",
                     g.get("step_length_mean_m", NAN), 100 * g.get("stance_slip_mean_m", NAN),
                     res.get("cost_of_transport", NAN)])
    ctx.sections.append(Section(
        "Gait and feet at fixed forward commands",
        f"{ctx.cfg.num_robots} robots per command, {d.fixed:g} s each, the first {d.discard:g} s dropped. "
        "Paper (real Go1): a trot (diagonal feet in phase, adjacent in antiphase) at about 1.5 Hz, "
        "duty factor > 0.5, foot clearance about 7 cm front and 4 cm rear at every speed, step length "
        "growing with speed, the stance foot fixed on the ground. The yaw drift is each robot's mean w_z "
        "(the command is 0) in absolute value, averaged over robots. Gait metrics are per robot over its "
        "alive samples (at least 1.3 s), then averaged. The cost of transport is each robot's mean joint "
        "power sum |tau qdot| (sampled at 50 Hz) over its weight m g and its mean speed |v_xy|, averaged over "
        "robots.",
        tables=[markdown_table(header, rows)], images=images))


def trunk_table(ctx: Context, fixed: dict | None) -> dict:
    """The paper's trunk-state table from the fixed runs and the pooled varying runs; writes .md/.csv."""
    stats: dict = {}
    if ctx.varying:
        pooled = _concat(ctx.varying)
        stats["varying"] = trunk_stats(pooled, with_velocity=False)
    for v, res in (fixed or {}).items():
        if any(math.isclose(float(v), c) for c in M.TRUNK_TABLE_COLUMNS[1:]):
            stats[v] = res["trunk"]
    if not stats:
        return {}
    md, csv = write_trunk_table(stats, ctx.out)
    ours = M.trunk_state_table(stats)
    ctx.sections.append(Section(
        "Trunk states",
        "Trunk states at forward commands, ours (paper, real Go1); \"varying\" pools the ramp and joystick "
        "runs. Height is above the terrain; the MuJoCo Go1 stands lower (about 0.27 m) than the real "
        f"one (0.317 m). Files: `{md.name}`, `{csv.name}`.",
        tables=[trunk_table_markdown(ours)]))
    return {row: list(values) for row, values in ours.items()}


def _concat(rollouts: list[Rollout]) -> Rollout:
    """Rollouts of the same dt stacked along the robot axis, each cut to the shortest run."""
    t = min(r.alive.shape[0] for r in rollouts)
    series = {f: np.concatenate([getattr(r, f)[:t] for r in rollouts], axis=1) for f in Rollout._series()}
    return Rollout(dt=rollouts[0].dt, survived=np.concatenate([r.survived for r in rollouts]), **series)


def robustness_scenarios(cfg, selected: bool = True) -> dict[str, Scenario]:
    """The configured scenarios plus one per friction of the sweep (randomisation off so it holds);
    only ``cfg.scenarios`` (when set and ``selected``)."""
    out = {name: Scenario(**_plain(s)) if not isinstance(s, Scenario) else s for name, s in cfg.robustness.items()}
    for mu in cfg.friction_sweep:
        out[f"friction_{float(mu):g}"] = Scenario(vx=float(cfg.friction_vx), model={"foot_friction": float(mu)},
                                                  task={"randomize": False})
    if selected and cfg.get("scenarios") is not None:
        out = {name: out[name] for name in cfg.scenarios}
    return out


def robustness_protocol(ctx: Context) -> dict:
    """Payload, slopes, soft ground, friction, pushes, contact preset (Sec. V-B): survival, and what the
    robots achieved: forward speed (mean, fraction of the command, error) and heading change."""
    d, n = ctx.d, int(ctx.cfg.num_robots)
    results = {}
    for name, sc in robustness_scenarios(ctx.cfg).items():
        robots = n if sc.num_robots is None else int(sc.num_robots)
        seconds = d.robustness if sc.duration_s is None or ctx.cfg.quick else float(sc.duration_s)
        env = make_protocol_env(ctx.pol, ctx.cfg, robots, model=sc.model, task=sc.task)
        cmd = np.array([sc.vx, 0.0, 0.0])
        settle = ctx.steps(d.settle)
        r = run_rollout(ctx.pol, env, lambda k: cmd, ctx.steps(seconds), settle)
        measured = r.after(d.discard)
        t = forward_tracking(measured)
        heading = np.abs(np.degrees(M.heading_change(measured.ang_vel[..., 2], measured.dt, measured.alive)))
        survival = M.survival_rate(~r.alive)
        results[name] = {"vx_command": sc.vx, "survival_rate": survival,
                         "survival_ci95": list(M.wilson_interval(round(survival * robots), robots)),
                         "tracking_error": t["mae"], "mean_velocity": t["mean"], "velocity_std": t["std"],
                         "speed_ratio": t["mean"] / sc.vx if sc.vx else NAN,
                         "heading_change_deg": float(heading.mean()), "heading_change_max_deg": float(heading.max()),
                         "robots": robots, "duration_s": seconds, "model": dict(sc.model), "task": dict(sc.task)}
        if _one_push(env.base_env.task, ctx.steps(seconds) + settle):
            task = env.base_env.task
            results[name]["falls_by_push"] = M.falls_by_push(task.last_push, ~r.survived)
            results[name]["falls_by_push_direction"] = M.falls_by_push_direction(task.last_push,
                                                                                 task.last_push_heading, ~r.survived)
            results[name].update(_push_timing(r, task.push_step - 1 - settle))
    rows = [[name, f"{res['vx_command']:g}", _rate_ci(res["survival_rate"], res["survival_ci95"]), res["mean_velocity"],
             _pct(res["speed_ratio"]), res["tracking_error"],
             f"{_fmt(res['heading_change_deg'], 1)} / {_fmt(res['heading_change_max_deg'], 1)}",
             f"{res['robots']} x {res['duration_s']:g} s", _describe(res["model"], res["task"])]
            for name, res in results.items()]
    push_rows = [[name, f"{b['lo']:g}-{b['hi']:g}", b["robots"], _pct(b["fall_rate"])]
                 for name, res in results.items() for b in res.get("falls_by_push", [])]
    direction_rows = [[name, b["direction"], b["robots"], _pct(b["fall_rate"])]
                      for name, res in results.items() for b in res.get("falls_by_push_direction", [])]
    phase_rows = [[name, f"{b['lo']:g}-{b['hi']:g}", b["robots"], _pct(b["fall_rate"])]
                  for name, res in results.items() for b in res.get("falls_by_push_phase", [])]
    delay_rows = [[name, res["push_to_fall_s"]["falls"], _fmt(res["push_to_fall_s"]["median"], 2),
                   _fmt(res["push_to_fall_s"]["max"], 2)]
                  for name, res in results.items() if "push_to_fall_s" in res]
    ctx.sections.append(Section(
        "Robustness",
        f"{n} robots per scenario, {d.robustness:g} s, unless the row says otherwise; speed and heading after "
        f"the first {d.discard:g} s. The heading change is each robot's turn off its straight-ahead course "
        "(|integrated yaw rate|), the mean over robots / the largest. "
        "Survival with its 95 % (Wilson) interval over the robots. "
        "Slopes: the robot walks +x, so +deg is uphill. The paper's payload is 11 kg (4.5 kg under and 6.5 kg "
        "on top of the trunk) at 0.8 m/s, far beyond the +-1 kg trained; `menagerie` is the other contact "
        "preset (sim-to-sim).",
        tables=[markdown_table(["scenario", "v*_x (m/s)", "survival", "v_x mean (m/s)", "v_x / v*_x",
                                "v_x abs. error (m/s)", "heading change (deg)", "robots x time", "changes"], rows)]
        + ([markdown_table(["scenario (one push per robot)", "push size \\|dv_xy\\| (m/s)", "robots", "falls"],
                           push_rows)] if push_rows else [])
        + ([markdown_table(["scenario (one push per robot)", "push towards (trunk frame, 90 deg sectors)",
                            "robots", "falls"], direction_rows)] if direction_rows else [])
        + ([markdown_table(["scenario (one push per robot)", "planner phase at the push (0: episode start)",
                            "robots", "falls"], phase_rows)] if phase_rows else [])
        + ([markdown_table(["scenario (one push per robot)", "falls", "push to fall, median (s)",
                            "push to fall, max (s)"], delay_rows)] if delay_rows else [])))
    return results


def _push_timing(r: Rollout, push_row: np.ndarray) -> dict:
    """Falls by the planner phase at each robot's push (none without a planner) and the time from the
    push to each fall; ``push_row`` (N,) the sample of each robot's push."""
    out = {}
    if np.isfinite(r.phase).all():
        out["falls_by_push_phase"] = M.falls_by_push_phase(r.phase[push_row, np.arange(len(push_row))], ~r.survived)
    delay = M.push_to_fall_s(r.alive, push_row, r.dt)
    fell = delay[np.isfinite(delay)]
    out["push_to_fall_s"] = {"falls": int(fell.size), "median": float(np.median(fell)) if fell.size else NAN,
                             "max": float(fell.max()) if fell.size else NAN}
    return out


def _rate_ci(rate: float, ci) -> str:
    return f"{rate:.0%} ({ci[0]:.0%}-{ci[1]:.0%})"


def _one_push(task, steps: int) -> bool:
    """Whether a run of ``steps`` steps from the reset pushes every robot exactly once (the first push
    comes within ``push_jitter_steps`` of ``push_steps``, the second no sooner than that before ``2 push_steps``)."""
    p, j = task.push_steps, task.push_jitter_steps
    return bool(task.cfg.randomize) and p > 0 and p + j <= steps < 2 * p - j


def _pct(x: float | None) -> str:
    return "/" if x is None or x != x else f"{x:.0%}"


def _describe(model: dict, task: dict) -> str:
    items = [f"{k}={_short(v)}" for k, v in {**model, **task}.items()]
    return ", ".join(items) or "training conditions"


def _short(v) -> str:
    if isinstance(v, list) and v and isinstance(v[0], dict) and "mass" in v[0]:
        return "+".join(f"{p['mass']:g} kg" for p in v)
    return f"{v:g}" if isinstance(v, float) else str(v)


def joystick_command(t, cfg: Joystick) -> np.ndarray:
    """(T, 3) smooth driving commands at times ``t`` [s]: v*_x in [0, vx_max], v*_y in [-vy_max, vy_max],
    w*_z in [-wz_max, wz_max]; periods without a common divisor, so the channels meet in every combination."""
    t = np.asarray(t, dtype=np.float64)
    vx = 0.5 * cfg.vx_max * (1.0 - np.cos(2.0 * np.pi * t / cfg.vx_period_s))
    vy = cfg.vy_max * np.sin(2.0 * np.pi * t / cfg.vy_period_s)
    wz = cfg.wz_max * np.sin(2.0 * np.pi * t / cfg.wz_period_s)
    return np.stack([vx, vy, wz], axis=-1)


def joystick_protocol(ctx: Context) -> dict:
    """Time-varying v*_x, v*_y and w*_z (SYNLOCO Sec. V, joystick driving): tracking errors."""
    d, n = ctx.d, int(ctx.cfg.num_robots)
    js = Joystick(**_plain(ctx.cfg.joystick))
    env = make_protocol_env(ctx.pol, ctx.cfg, n)
    r = run_rollout(ctx.pol, env, lambda k: joystick_command(k * ctx.dt, js), ctx.steps(d.joystick),
                    ctx.steps(d.settle))
    ctx.varying.append(r)
    out = {"survival_rate": M.survival_rate(~r.alive),
           **{name: channel_tracking(r, i) for i, name in enumerate(("vx", "vy", "wz"))}}
    out["wz"]["cycle"] = yaw_cycle_tracking(r)
    images = []
    if ctx.cfg.plots and r.survived.any():
        images.append(plot_joystick(r.select(r.survived), ctx.out / "joystick.png"))
    ctx.sections.append(Section(
        "Joystick driving",
        f"v*_x = {js.vx_max:g} (1 - cos(2 pi t / {js.vx_period_s:g} s)) / 2, v*_y = {js.vy_max:g} sin(2 pi t / "
        f"{js.vy_period_s:g} s), w*_z = {js.wz_max:g} sin(2 pi t / {js.wz_period_s:g} s), {d.joystick:g} s, "
        f"{n} robots. Survival {out['survival_rate']:.0%}; mean |v*_x - v_x| {_fmt(out['vx']['mae'])} m/s, "
        f"mean |v*_y - v_y| {_fmt(out['vy']['mae'])} m/s, mean |w*_z - w_z| {_fmt(out['wz']['mae'])} rad/s. "
        f"Averaged over one gait cycle ({_fmt(out['wz']['cycle']['cycle_s'], 2)} s), w_z = "
        f"{_fmt(out['wz']['cycle']['gain'], 2)} w*_z {out['wz']['cycle']['offset']:+.3f} rad/s (mean error "
        f"{_fmt(out['wz']['cycle']['cycle_mae'])} rad/s); about that average w_z oscillates with a std of "
        f"{_fmt(out['wz']['cycle']['wobble_std'])} rad/s (the gait's own yaw).",
        images=images))
    return out


def yaw_cycle_tracking(r: Rollout) -> dict[str, float]:
    """w_z against w*_z averaged over one gait cycle (:func:`synloco.eval.metrics.cycle_tracking`): the
    turning gain and error the step frequency's yaw wobble leaves out, and that wobble's std [rad/s].
    The cycle is the median over robots of the rollout's stepping frequency; nan without one."""
    freqs = [f for i in np.flatnonzero(r.survived) if np.isfinite(f := M.gait_frequency(r.contact[:, i], r.dt))]
    if not freqs:
        return {"cycle_s": NAN, **M.NO_CYCLE}
    window = max(1, int(round(1.0 / (float(np.median(freqs)) * r.dt))))
    return {"cycle_s": window * r.dt, **M.cycle_tracking(r.ang_vel[..., 2], r.commands[..., 2], window, r.alive)}


def plot_joystick(r: Rollout, path: Path) -> Path:
    """Commanded vs measured v_x, v_y (when it is driven) and w_z over time, mean +- std over robots
    (one PNG)."""
    from matplotlib.figure import Figure

    channels = [(r.lin_vel, 0, "v_x [m/s]"), (r.lin_vel, 1, "v_y [m/s]"), (r.ang_vel, 2, "w_z [rad/s]")]
    if not np.any(r.commands[..., 1]):
        del channels[1]
    fig = Figure(figsize=(8, 2.5 * len(channels)), layout="constrained")
    axes = fig.subplots(len(channels), 1, sharex=True)
    for ax, (series, idx, label) in zip(axes, channels):
        mean, std = M.mean_std_over_repeats(series[..., idx].T)
        ax.plot(r.t, r.commands[:, 0, idx], "k--", lw=1.5, label="command")
        ax.plot(r.t, mean, "C0-", lw=1.5, label=f"measured, mean of {r.alive.shape[1]}")
        ax.fill_between(r.t, mean - std, mean + std, color="C0", alpha=0.25, lw=0)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Joystick driving")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=P.DPI)
    return path


def _fmt(x: float, digits: int = 3) -> str:
    return "/" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


# ---------------------------------------------------------------------------
# the entry point
# ---------------------------------------------------------------------------
def default_out_dir(path: Path) -> Path:
    """``outputs/eval/<name>``: the file stem, prefixed by the run folder for ``checkpoint_*`` files."""
    name = f"{path.parent.name}__{path.stem}" if path.stem.startswith("checkpoint") else path.stem
    return Path("outputs") / "eval" / name


def _solver_options(pol, cfg) -> dict:
    """The training run's solver options over the contact preset's that the evaluation runs with (those
    it set) when it evaluates as trained (``contact`` null), else none."""
    if cfg.contact is not None:
        return {}
    model = pol.cfg.env.model
    return {k: model.get(k) for k, off in SOLVER_OPTIONS.items() if model.get(k, off) != off}


def _solver_note(options: dict) -> str:
    if not options:
        return ""
    return " with " + ", ".join(f"{k} {v:g}" for k, v in options.items()) + " (the training run's)"


# what evaluate() writes into its folder (with the PNGs of PLOT_PATTERNS)
REPORT_FILES = ("report.md", "metrics.json", "eval_config.yaml", "trunk_states.md", "trunk_states.csv")
PLOT_PATTERNS = ("velocity_tracking.png", "foot_xz_*.png", "contact_pattern_*.png", "foot_path_3d_*.png",
                 "joystick.png")


def clear_previous(out: Path) -> list[Path]:
    """Removes the files an earlier evaluation wrote in ``out`` and returns them.

    A rerun with fewer protocols would otherwise leave the earlier run's plots
    beside the new report. Only a folder holding an earlier ``eval_config.yaml``
    is touched, and only the names of :data:`REPORT_FILES` and :data:`PLOT_PATTERNS`.
    """
    if not (out / "eval_config.yaml").is_file():
        return []
    stale = [out / name for name in REPORT_FILES if (out / name).is_file()]
    stale += sorted({p for pattern in PLOT_PATTERNS for p in out.glob(pattern) if p.is_file()})
    for path in stale:
        path.unlink()
    return stale


def _json_safe(x):
    """``x`` with numpy types as Python ones and nan / inf as None (strict JSON)."""
    if isinstance(x, dict):
        return {str(k): _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_json_safe(v) for v in (x.tolist() if isinstance(x, np.ndarray) else x)]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def evaluate(cfg: DictConfig | EvalConfig) -> dict:
    """Run ``cfg.protocols`` on ``cfg.checkpoint``; write plots, tables, metrics.json, report.md.

    Returns ``{"out_dir", "report", "metrics"}`` (metrics as written to metrics.json).
    """
    from synloco.policy_io import load_policy

    if not OmegaConf.is_config(cfg):
        cfg = OmegaConf.structured(cfg)
    validate(cfg)
    torch.set_num_threads(int(cfg.torch_threads))
    pol = _with_nthread(load_policy(cfg.checkpoint), cfg.nthread)
    out = Path(cfg.out_dir) if cfg.out_dir else default_out_dir(pol.path)
    out.mkdir(parents=True, exist_ok=True)
    clear_previous(out)
    d = durations(cfg)
    ctx = Context(pol=pol, cfg=cfg, d=d, out=out)
    metrics: dict[str, Any] = {
        "checkpoint": str(pol.path), "experiment": str(pol.cfg.name), "iteration": pol.iteration,
        "frames": pol.frames, "planner": pol.planner is not None, "num_robots": int(cfg.num_robots),
        "contact": cfg.contact or str(pol.cfg.env.model.contact), "solver_options": _solver_options(pol, cfg),
        "quick": bool(cfg.quick),
        "durations_s": dataclasses.asdict(d), "seed": int(cfg.seed)}
    setup = Section("Setup", (
        f"Checkpoint `{pol.path}` (experiment `{pol.cfg.name}`, iteration {pol.iteration}, {pol.frames} frames, "
        f"planner {'on' if pol.planner is not None else 'off (no-CPG ablation)'}). Contact preset "
        f"`{metrics['contact']}`{_solver_note(metrics['solver_options'])}; deterministic actions; flat ground under the training randomisation without "
        f"pushes unless noted; {d.settle:g} s of settling at zero command before each run."
        + (" **Quick mode: durations too short for meaningful numbers.**" if cfg.quick else "")))
    ctx.sections.append(setup)
    runners = {"ramp": ramp_protocol, "fixed": fixed_protocol, "robustness": robustness_protocol,
               "joystick": joystick_protocol}
    todo = [name for name in PROTOCOLS if name in cfg.protocols]  # the trunk table needs ramp/joystick pooled first
    for i, name in enumerate(todo, 1):
        start = time.perf_counter()
        metrics[name] = runners[name](ctx)
        lines = protocol_lines(name, _json_safe(metrics[name]))
        print(f"[{i}/{len(todo)}] {name} ({time.perf_counter() - start:.0f} s): " + "\n    ".join(lines), flush=True)
    table = trunk_table(ctx, metrics.get("fixed"))
    if table:
        metrics["trunk_table"] = {"columns": [str(c) for c in M.TRUNK_TABLE_COLUMNS], "ours": table,
                                  "paper": {k: list(v) for k, v in M.PAPER_TRUNK_TABLE.items()}}
    metrics = _json_safe(metrics)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
    (out / "eval_config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    report = write_report(out, _ordered(ctx.sections), title=f"SYNLOCO evaluation: {pol.cfg.name}")
    return {"out_dir": str(out), "report": str(report), "metrics": metrics}


def _ordered(sections: list[Section]) -> list[Section]:
    """Setup, then the trunk table (computed last, read first), then the protocols in order."""
    trunk = [x for x in sections if x.title == "Trunk states"]
    rest = [x for x in sections if x.title != "Trunk states"]
    return rest[:1] + trunk + rest[1:]


def protocol_lines(name: str, m: dict) -> list[str]:
    """Terminal lines of one protocol's metrics (as in metrics.json): what each run achieved."""
    if name == "ramp":
        return [f"ramp: survival {_pct(m['survival_rate'])}, |v*-v| {_fmt(m['tracking']['mae'])} m/s, "
                f"v_x {_fmt(m['hold_tracking']['mean'])} m/s in the 1 m/s hold"]
    if name == "fixed":
        return [f"{v} m/s: survival {_pct(res['survival_rate'])}, v_x {_fmt(res['tracking']['mean'])} m/s, "
                f"gait {res['gait'].get('gait', '/')}, {_fmt(res['gait'].get('frequency_hz'), 2)} Hz"
                for v, res in m.items()]
    if name == "robustness":
        return [f"{sc}: survival {_pct(res['survival_rate'])}, v_x {_fmt(res['mean_velocity'])} m/s "
                f"({_pct(res.get('speed_ratio'))} of {res['vx_command']:g}), heading change "
                f"{_fmt(res.get('heading_change_deg'), 1)} deg (max {_fmt(res.get('heading_change_max_deg'), 1)})"
                for sc, res in m.items()]
    if name == "joystick":
        return [f"joystick: survival {_pct(m['survival_rate'])}, |v*x-vx| {_fmt(m['vx']['mae'])} m/s, "
                f"|v*y-vy| {_fmt(m['vy']['mae'])} m/s, |w*z-wz| {_fmt(m['wz']['mae'])} rad/s"]
    return []


def summary_lines(result: dict) -> list[str]:
    """A few lines for the terminal: every protocol's :func:`protocol_lines`, then the report's path."""
    m = result["metrics"]
    lines = [f"checkpoint {m['checkpoint']} (iteration {m['iteration']})"]
    for name in PROTOCOLS:
        if name in m:
            lines += protocol_lines(name, m[name])
    lines.append(f"report: {result['report']}")
    return lines


register_configs()


def main() -> None:
    import hydra

    os.environ.setdefault("MUJOCO_GL", "disable")

    @hydra.main(config_path="../conf", config_name="evaluate", version_base=None)
    def _main(cfg: DictConfig) -> None:
        print("\n".join(summary_lines(evaluate(cfg))))

    _main()


if __name__ == "__main__":
    main()
