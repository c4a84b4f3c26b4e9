"""Export planner + policy as one deployable TorchScript module: ``python -m synloco.export``.

On the robot, at the policy rate (50 Hz, SYNLOCO Sec. IV), the module maps the
raw sensor readings to the *filtered* joint PD targets of Fig. 2 (docs/paper_readings.md Sec. 1):

    inputs:  commands (3: v*_x, v*_y [m/s], w*_z [rad/s]), trunk angular
             velocity (3, body frame [rad/s]), projected gravity (3, unit, body
             frame), joint positions (12 [rad]), joint velocities (12 [rad/s]),
             foot contacts (4, 0/1), legs FR, FL, RR, RL
    state:   oscillator state o (2), last action a_{t-1} (12), filter state s (12) and, for a
             policy trained with ``policy.obs_history=H``, the H observations before this one
    output:  s_t = alpha q_t + (1 - alpha) s_{t-1}, q_t = q_base + action_scale a_t [rad]

with ``q_base`` the planner's q_CPG (or the default pose for the no-CPG
ablation). It builds the 49-dim observation exactly as
:meth:`synloco.envs.task.Go1Task.observation` (the training config's scales, no
noise: the robot's sensors bring their own), appends the planner signal and the
observation history as :class:`synloco.modules.policy.PolicyInput` does, and runs the actor's mean.
The first call after construction or :meth:`DeployablePolicy.reset` is an
episode start, as in the env: the planner restarts at its phase-0 state, the
last action is zero, the filter starts at the measured joint positions and
each past observation is the first one.

Faults: the module never returns a NaN or inf target. A robot whose readings
hold a NaN or inf (or whose new target would not be finite, e.g. after an inf
command) keeps its last finite target, and its state (planner phase, last
action, filter, history) does not advance; ``module.fault`` (B,) is True for it after
that call and ``module.fault_count`` (B,) counts such calls since the last
reset. The next valid reading continues from the held state. At an episode
start without finite joint positions the held target is the default standing
pose. Inputs of the wrong size, or another number of robots than the module
was exported for, raise an error naming the input.

    python -m synloco.export checkpoint=runs/.../checkpoint_last.pt out=policy.pt

Then, without synloco: ``m = torch.jit.load("policy.pt"); targets = m(cmd, w, g, q, qd, c)``.
"""

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

import torch
from torch import nn

from synloco.envs.go1_model import DEFAULT_JOINT_POS
from synloco.envs.task import OBS_DIM
from synloco.keys import JOINT_NAMES, LEG_NAMES
from synloco.modules.policy import PLANNER_SIGNALS, GaussianHead

INPUTS = (  # (name, size, unit) of each forward() argument, in order
    ("commands", 3, "v*_x, v*_y [m/s], w*_z [rad/s]"),
    ("ang_vel", 3, "trunk angular velocity, body frame [rad/s]"),
    ("gravity", 3, "projected gravity, unit vector in the body frame"),
    ("joint_pos", 12, "joint positions [rad]"),
    ("joint_vel", 12, "joint velocities [rad/s]"),
    ("foot_contact", 4, "foot contacts, 1 = on the ground"),
)
METADATA_FILE = "synloco_export.json"


class Planner(nn.Module):
    """The CPG network's layers, scriptable: state (B, 2) -> (q_cpg (B, 12), next state)."""

    def __init__(self, network):
        super().__init__()
        self.oscillator = network.oscillator
        self.rbf = network.rbf
        self.motor = network.motor
        self.register_buffer("init_state", network.init_state.detach().clone())
        self.register_buffer("joint_offset", network.joint_offset.detach().clone())  # planner.stance_width

    def forward(self, o: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.motor(self.rbf(o)) + self.joint_offset, self.oscillator(o)


class DeployablePolicy(nn.Module):
    """Raw 50 Hz readings -> filtered PD joint targets [rad], stateful (module docstring).

    Args:
        planner: the CPG layers, or None for the no-CPG ablation (``q_base`` = default pose).
        actor: the actor MLP, policy input -> action mean (12).
        signals: the planner signals the actor sees (``PolicyConfig.planner_signal``).
        batch_size: robots per call; inputs are (batch_size, n) or, for one robot, (n,).
        action_scale: rad per unit action; filter_alpha: s_t = alpha q_t + (1 - alpha) s_{t-1};
        action_clip: |a| limit applied before the residual (as the env does);
        scale_lin_cmd, scale_ang, scale_joint_vel: the observation scales (docs/paper_readings.md Sec. 4).
        obs_history: past observations the actor reads after the current one (``policy.obs_history``).
    """

    signals: List[str]  # declared for TorchScript (empty without a planner); no postponed annotations here

    def __init__(self, planner: Optional[Planner], actor: nn.Module, signals: tuple[str, ...],
                 batch_size: int = 1, action_scale: float = 0.25, filter_alpha: float = 0.7,
                 action_clip: float = 10.0, scale_lin_cmd: float = 2.0, scale_ang: float = 0.25,
                 scale_joint_vel: float = 0.05, obs_history: int = 0):
        super().__init__()
        bad = [s for s in signals if s not in PLANNER_SIGNALS]
        if bad:
            raise ValueError(f"Unknown planner_signal {bad}; valid choices: {list(PLANNER_SIGNALS)}")
        if batch_size < 1:
            raise ValueError(f"batch_size must be >= 1, got {batch_size!r}")
        if int(obs_history) != obs_history or obs_history < 0:
            raise ValueError(f"obs_history must be an integer >= 0, got {obs_history!r}")
        self.has_planner = planner is not None
        self.planner = planner if planner is not None else _NoPlanner()
        self.actor = actor
        if signals and planner is None:
            raise ValueError(f"planner signals {list(signals)} need a planner (the no-CPG ablation has none)")
        self.signals = list(signals)
        self.action_scale, self.filter_alpha, self.action_clip = float(action_scale), float(filter_alpha), \
            float(action_clip)
        self.control_dt = 0.02  # s, the rate the state advances at (overwritten by from_loaded)
        self.register_buffer("default_q", torch.as_tensor(DEFAULT_JOINT_POS, dtype=torch.float32))
        self.register_buffer("cmd_scale", torch.tensor([scale_lin_cmd, scale_lin_cmd, scale_ang]))
        self.scale_ang, self.scale_joint_vel = float(scale_ang), float(scale_joint_vel)
        self.register_buffer("cpg_state", torch.zeros(batch_size, 2))
        self.register_buffer("last_action", torch.zeros(batch_size, 12))
        self.register_buffer("filtered", torch.zeros(batch_size, 12))
        self.obs_history = int(obs_history)
        self.register_buffer("history", torch.zeros(batch_size, self.obs_history, OBS_DIM))  # oldest first
        self.register_buffer("started", torch.zeros((), dtype=torch.bool))
        self.register_buffer("fault", torch.zeros(batch_size, dtype=torch.bool))  # held at the last call
        self.register_buffer("fault_count", torch.zeros(batch_size, dtype=torch.int64))  # held calls since reset

    @torch.jit.export
    def reset(self) -> None:
        """The next call is an episode start (planner phase 0, zero last action, filter = joints)."""
        self.started.fill_(False)
        self.fault.fill_(False)
        self.fault_count.zero_()

    @torch.jit.export
    def check_inputs(self, commands: torch.Tensor, ang_vel: torch.Tensor, gravity: torch.Tensor,
                     joint_pos: torch.Tensor, joint_vel: torch.Tensor, foot_contact: torch.Tensor) -> None:
        """Raise ``ValueError`` naming the first input that is not (B, n) for this module's B robots
        (or (n,) each, for a module of one robot)."""
        tensors = [commands, ang_vel, gravity, joint_pos, joint_vel, foot_contact]
        names = ["commands", "ang_vel", "gravity", "joint_pos", "joint_vel", "foot_contact"]
        sizes = [3, 3, 3, 12, 12, 4]
        robots = self.cpg_state.shape[0]
        single = commands.dim() == 1 and robots == 1
        for i in range(len(tensors)):
            expected = [sizes[i]] if single else [robots, sizes[i]]
            if list(tensors[i].shape) != expected:
                msg = "input {} has shape {}, expected {} (module exported for batch_size={})".format(
                    names[i], list(tensors[i].shape), expected, robots)
                raise ValueError(msg)

    @torch.jit.export
    def observation(self, commands: torch.Tensor, ang_vel: torch.Tensor, gravity: torch.Tensor,
                    joint_pos: torch.Tensor, joint_vel: torch.Tensor, foot_contact: torch.Tensor) -> torch.Tensor:
        """(B, 49) policy observation of the env (docs/paper_readings.md Sec. 4 order and scales, no noise), state unchanged."""
        last = self.last_action if bool(self.started) else torch.zeros_like(self.last_action)
        return torch.cat([commands * self.cmd_scale, ang_vel * self.scale_ang, gravity,
                          joint_pos - self.default_q, joint_vel * self.scale_joint_vel,
                          foot_contact.to(torch.float32), last], -1)

    def forward(self, commands: torch.Tensor, ang_vel: torch.Tensor, gravity: torch.Tensor,
                joint_pos: torch.Tensor, joint_vel: torch.Tensor, foot_contact: torch.Tensor) -> torch.Tensor:
        """Filtered PD targets (B, 12) or (12,) [rad] for one 50 Hz step; advances the state."""
        self.check_inputs(commands, ang_vel, gravity, joint_pos, joint_vel, foot_contact)
        single = commands.dim() == 1
        if single:
            commands, ang_vel, gravity = commands.unsqueeze(0), ang_vel.unsqueeze(0), gravity.unsqueeze(0)
            joint_pos, joint_vel = joint_pos.unsqueeze(0), joint_vel.unsqueeze(0)
            foot_contact = foot_contact.unsqueeze(0)
        valid = torch.ones_like(self.fault)
        for reading in [commands, ang_vel, gravity, joint_pos, joint_vel, foot_contact]:
            valid = valid & torch.isfinite(reading).all(-1)
        obs = self.observation(commands, ang_vel, gravity, joint_pos, joint_vel, foot_contact)
        if not bool(self.started):  # episode start, as Go1Task.reset and the planner's is_init
            self.cpg_state.copy_(self.planner.init_state.expand_as(self.cpg_state))
            self.last_action.zero_()
            known = torch.isfinite(joint_pos).all(-1, keepdim=True)
            self.filtered.copy_(torch.where(known, joint_pos, self.default_q.expand_as(joint_pos)))
            self.history.copy_(obs.unsqueeze(1).expand_as(self.history))
            self.started.fill_(True)
        o = self.cpg_state.clone()
        q_cpg, o_next = self.planner(o)
        parts = [obs]
        for signal in self.signals:  # as PolicyInput: (o0, o1) and q_cpg - q_default
            parts.append(o if signal == "oscillator" else q_cpg - self.default_q)
        parts.append(self.history.flatten(1))  # as the env's observation_history (none for H = 0)
        action = self.actor(torch.cat(parts, -1)).clamp(-self.action_clip, self.action_clip)
        q_base = q_cpg if self.has_planner else self.default_q.expand_as(action)
        q = q_base + self.action_scale * action
        filtered = self.filter_alpha * q + (1.0 - self.filter_alpha) * self.filtered
        ok = (valid & torch.isfinite(filtered).all(-1)).unsqueeze(-1)  # else: hold (module docstring)
        self.filtered.copy_(torch.where(ok, filtered, self.filtered))
        self.last_action.copy_(torch.where(ok, action, self.last_action))
        self.cpg_state.copy_(torch.where(ok, o_next, self.cpg_state))
        if self.obs_history > 0:
            shifted = torch.cat([self.history[:, 1:], obs.unsqueeze(1)], 1)
            self.history.copy_(torch.where(ok.unsqueeze(-1), shifted, self.history))
        self.fault.copy_(~ok.squeeze(-1))
        self.fault_count.add_(self.fault.to(torch.int64))
        out = self.filtered.clone()
        return out.squeeze(0) if single else out

    @classmethod
    def from_loaded(cls, pol, batch_size: int = 1) -> "DeployablePolicy":
        """The deployable module of a :class:`synloco.policy_io.LoadedPolicy` (weights copied)."""
        if pol.planner is not None and pol.planner.phase_rate > 0:
            raise ValueError(f"this policy sets its planner's rate (planner.phase_rate={pol.planner.phase_rate}), "
                             "which the deployable module does not play: it runs the planner at its own rate")
        extra = list(pol.cfg.policy.get("actor_privileged", []) or [])
        if extra:
            raise ValueError(f"this policy's actor reads {extra} (policy.actor_privileged), which the deployable "
                             "module does not compute (base_lin_vel etc. need an estimator on a robot)")
        head = next((m for m in pol.actor.modules() if isinstance(m, GaussianHead)), None)
        if head is None:
            raise TypeError("the policy's actor has no GaussianHead: not a synloco.train checkpoint")
        actor = nn.Sequential(*[_copy(m) for m in head.net.children()])
        task = pol.cfg.env.task
        planner = Planner(pol.planner.network) if pol.planner is not None else None
        signals = tuple(pol.cfg.policy.planner_signal) if planner is not None else ()
        module = cls(_copy(planner) if planner is not None else None, actor, signals, batch_size=batch_size,
                     action_scale=task.action_scale, filter_alpha=task.filter_alpha,
                     action_clip=pol.cfg.env.action_clip, scale_lin_cmd=task.scale_lin_cmd,
                     scale_ang=task.scale_ang, scale_joint_vel=task.scale_joint_vel,
                     obs_history=int(pol.cfg.policy.get("obs_history", 0)))
        module.control_dt = float(pol.cfg.env.model.timestep) * int(task.n_substeps)
        return module.eval()


class _NoPlanner(nn.Module):
    """Placeholder of the no-CPG ablation (TorchScript needs a module with the same interface)."""

    def __init__(self):
        super().__init__()
        self.register_buffer("init_state", torch.zeros(2))

    def forward(self, o: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return torch.zeros(o.shape[0], 12, dtype=o.dtype), o


def _copy(module: nn.Module) -> nn.Module:
    """A frozen copy of ``module`` (the export never shares tensors with the training graph)."""
    import copy

    m = copy.deepcopy(module)
    m.requires_grad_(False)
    return m


def metadata(pol, module: DeployablePolicy) -> dict:
    """What a robot-side caller needs: inputs, output, rates, the joint order, the source checkpoint."""
    return {
        "format": "synloco.export/1",
        "checkpoint": str(pol.path), "iteration": pol.iteration, "frames": pol.frames,
        "experiment": str(pol.cfg.name), "planner": module.has_planner,
        "control_dt_s": module.control_dt, "batch_size": int(module.cpg_state.shape[0]),
        "obs_history": module.obs_history,
        "inputs": [{"name": n, "size": s, "unit": u} for n, s, u in INPUTS],
        "output": "filtered PD joint targets s_t [rad] (12), for Kp=75, Kd=1.5 joint PD",
        "faults": "a robot with a NaN or inf reading keeps its last finite target; module.fault (B,) flags it",
        "legs": list(LEG_NAMES), "joints": list(JOINT_NAMES),
    }


def export_policy(pol, batch_size: int = 1) -> torch.jit.ScriptModule:
    """``DeployablePolicy.from_loaded(pol)`` compiled with ``torch.jit.script``."""
    return torch.jit.script(DeployablePolicy.from_loaded(pol, batch_size))


def save_exported(pol, out: str | Path, batch_size: int = 1) -> Path:
    """Script and save the deployable module with its metadata (``synloco_export.json`` inside)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    eager = DeployablePolicy.from_loaded(pol, batch_size)
    scripted = torch.jit.script(eager)
    torch.jit.save(scripted, str(out), _extra_files={METADATA_FILE: json.dumps(metadata(pol, eager), indent=2)})
    return out


def load_exported(path: str | Path) -> tuple[torch.jit.ScriptModule, dict]:
    """(module, metadata) of a saved export."""
    files = {METADATA_FILE: ""}
    module = torch.jit.load(str(path), _extra_files=files)
    return module, json.loads(files[METADATA_FILE]) if files[METADATA_FILE] else {}


@dataclass
class ExportConfig:
    checkpoint: Optional[str] = None  # a run's checkpoint_last.pt; None: the shipped policy
    out: str = "policy.pt"  # TorchScript file to write
    batch_size: int = 1  # robots per call


def main() -> None:
    import hydra
    from hydra.core.config_store import ConfigStore

    os.environ.setdefault("MUJOCO_GL", "disable")
    ConfigStore.instance().store(name="export_schema", node=ExportConfig)

    @hydra.main(config_path="../conf", config_name="export", version_base=None)
    def _main(cfg: ExportConfig) -> None:
        from synloco.policy_io import load_policy

        pol = load_policy(cfg.checkpoint)
        path = save_exported(pol, cfg.out, cfg.batch_size)
        print(f"exported {pol.path} (iteration {pol.iteration}, planner: {pol.planner is not None}) -> {path}")

    _main()


if __name__ == "__main__":
    main()
