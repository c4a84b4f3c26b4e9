"""The policy graph of SYNLOCO (Fig. 2) and its critic, built from env specs.

    planner (GaitPlanner) -> policy input -> actor MLP -> action a (residual)
                                                         env: q = q_CPG + scale * a

For the no-CPG ablation the planner is absent: the policy input is the env's
observation alone and the env's residual hook uses the default pose.
Network input sizes are read off a reset tensordict of the env, never typed
into a config (STYLE.md point 8).
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase, TensorDictSequential
from torch import nn
from torchrl.modules import MLP as TorchRLMLP
from torchrl.modules import ProbabilisticActor, ValueOperator
from torchrl.modules.distributions import IndependentNormal

from synloco import keys as K
from synloco.envs.go1_model import DEFAULT_JOINT_POS
from synloco.modules.cpg_network import CPGNetwork
from synloco.modules.planner import GaitPlanner, PhaseAdvance

POLICY_INPUT = "policy_input"
CRITIC_INPUT = "critic_input"
PLANNER_SIGNALS = ("oscillator", "q_cpg")
# Inputs appended to the paper's (policy.critic_privileged / actor_privileged): env key -> scale.
# The first three are the simulator's truth (privileged; the paper's actor sees none of them,
# docs/paper_readings.md Sec. 4); leg_velocity is the leg-odometry estimate a robot can compute from its own
# noisy readings (synloco.modules.kinematics.leg_odometry), not privileged.
PRIVILEGED = {K.BASE_LIN_VEL: 2.0, K.BASE_HEIGHT: 1.0, K.FOOT_AIR_TIME: 1.0, K.LEG_VELOCITY: 2.0}


@dataclasses.dataclass
class PolicyConfig:
    """Actor and critic MLPs (SYNLOCO Sec. IV: [512, 256, 128], ELU)."""

    actor_hidden: tuple[int, ...] = (512, 256, 128)
    critic_hidden: tuple[int, ...] = (512, 256, 128)
    activation: str = "elu"
    init_noise_std: float = 1.0  # initial action std (rsl_rl's value)
    planner_signal: tuple[str, ...] = PLANNER_SIGNALS  # what of the planner the networks see
    # extra keys for the critic only (PRIVILEGED); () = the paper's symmetric critic
    critic_privileged: tuple[str, ...] = ()
    # extra keys for the actor too (PRIVILEGED): NOT the paper's policy, which lacks the trunk
    # velocity on purpose (docs/paper_readings.md Sec. 4); base_lin_vel is sim-only (a robot needs an estimator),
    # leg_velocity is the leg-odometry estimate from the actor's own readings
    actor_privileged: tuple[str, ...] = ()
    # the H observations before the current one, also read by both networks (the env's
    # "observation_history"); 0 = the paper's actor, which reads the current observation only
    obs_history: int = 0

    def __post_init__(self):
        if int(self.obs_history) != self.obs_history or self.obs_history < 0:
            raise ValueError(f"policy.obs_history must be an integer >= 0 (observations before the current one), "
                             f"got {self.obs_history!r}")


ACTIVATIONS = {"elu": nn.ELU, "relu": nn.ReLU, "tanh": nn.Tanh}
# The dtype the networks' hidden layers compute in (algo.precision): None = float32 throughout.
PRECISIONS = {"float32": None, "bfloat16": torch.bfloat16}


class MLP(TorchRLMLP):
    """torchrl's MLP whose hidden layers may compute in a lower precision (``compute_dtype``).

    With ``compute_dtype`` set, the hidden layers run under ``torch.autocast`` (weights and
    gradients stay float32; on CPUs with AMX or AVX512-BF16 a bfloat16 matmul is several times
    faster) and the output layer in float32, so the action mean and the value keep float32
    resolution. The parameters and their names are torchrl's: a checkpoint does not depend on it.
    """

    compute_dtype: torch.dtype | None = None

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
        if self.compute_dtype is None:
            return super().forward(*inputs)
        x = torch.cat(inputs, -1) if len(inputs) > 1 else inputs[0]
        *hidden, out = self
        with torch.autocast(x.device.type, dtype=self.compute_dtype):
            for layer in hidden:
                x = layer(x)
        return out(x.float())


PRECISION_CHOICES = ("auto", *PRECISIONS)


def native_bfloat16() -> bool:
    """Whether this CPU multiplies bfloat16 matrices in hardware (AMX tiles or AVX512-BF16)."""
    checks = (getattr(torch.cpu, "_is_amx_tile_supported", None), getattr(torch.cpu, "_is_avx512_bf16_supported", None))
    return any(check is not None and check() for check in checks)


def resolve_precision(precision: str) -> str:
    """``precision`` itself, or for ``"auto"`` bfloat16 where :func:`native_bfloat16`, else float32
    (without hardware support bfloat16 is emulated, slower than float32)."""
    if precision not in PRECISION_CHOICES:
        raise ValueError(f"Unknown precision {precision!r}; valid choices: {list(PRECISION_CHOICES)}")
    if precision == "auto":
        return "bfloat16" if native_bfloat16() else "float32"
    return precision


def set_precision(module: nn.Module, precision: str) -> None:
    """Every :class:`MLP` in ``module`` computes its hidden layers in ``precision`` (:data:`PRECISION_CHOICES`)."""
    precision = resolve_precision(precision)
    for m in module.modules():
        if isinstance(m, MLP):
            m.compute_dtype = PRECISIONS[precision]


class PlannerReadout(TensorDictModuleBase):
    """The planner's outputs at the current state, without advancing it (for the critic).

    Reads ``cpg_state`` and ``is_init``; writes ``cpg_signal`` and ``q_cpg``,
    exactly as :class:`GaitPlanner` does for the same inputs.
    """

    def __init__(self, network: CPGNetwork):
        super().__init__()
        self.network = network
        self.in_keys, self.out_keys = [K.CPG_STATE, K.IS_INIT], [K.CPG_SIGNAL, K.Q_CPG]

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        o = torch.where(td.get(K.IS_INIT), self.network.init_state, td.get(K.CPG_STATE))
        td.set(K.CPG_SIGNAL, o)
        td.set(K.Q_CPG, self.network(o))
        return td


class PolicyInput(TensorDictModuleBase):
    """Concatenates the env's observation, the planner signals, privileged keys (:data:`PRIVILEGED`) and,
    with ``history``, the env's past observations (``"observation_history"``).

    ``option`` names the config field the privileged keys came from, for the error message.
    """

    def __init__(self, signals: Sequence[str], privileged: Sequence[str] = (), out_key: str = POLICY_INPUT,
                 option: str = "actor_privileged", history: bool = False):
        super().__init__()
        bad = [s for s in signals if s not in PLANNER_SIGNALS]
        if bad:
            raise ValueError(f"Unknown planner_signal {bad}; valid choices: {list(PLANNER_SIGNALS)}")
        bad = [k for k in privileged if k not in PRIVILEGED]
        if bad:
            raise ValueError(f"Unknown {option} {bad}; valid choices: {list(PRIVILEGED)}")
        self.signals, self.privileged, self.history = tuple(signals), tuple(privileged), bool(history)
        self.in_keys = [K.OBSERVATION] + [K.CPG_SIGNAL if s == "oscillator" else K.Q_CPG for s in signals] \
            + list(self.privileged) + ([K.OBSERVATION_HISTORY] if self.history else [])
        self.out_keys = [out_key]
        self.register_buffer("default_q", torch.as_tensor(DEFAULT_JOINT_POS, dtype=torch.float32))

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        parts = [td.get(K.OBSERVATION)]
        for s in self.signals:
            parts.append(td.get(K.CPG_SIGNAL) if s == "oscillator" else td.get(K.Q_CPG) - self.default_q)
        for k in self.privileged:
            parts.append(td.get(k).to(torch.float32) * PRIVILEGED[k])
        if self.history:
            parts.append(td.get(K.OBSERVATION_HISTORY))
        td.set(self.out_keys[0], torch.cat(parts, -1))
        return td


def _mlp(out: int, hidden: Sequence[int], activation: str) -> MLP:
    if activation not in ACTIVATIONS:
        raise ValueError(f"Unknown activation {activation!r}; valid choices: {sorted(ACTIVATIONS)}")
    return MLP(out_features=out, num_cells=list(hidden), activation_class=ACTIVATIONS[activation])


class GaussianHead(nn.Module):
    """MLP mean and a state-independent std (rsl_rl's actor): (loc, scale)."""

    def __init__(self, net: nn.Module, n_act: int, init_std: float):
        super().__init__()
        self.net = net
        self.log_std = nn.Parameter(torch.full((n_act,), float(init_std)).log())

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        loc = self.net(x)
        return loc, self.log_std.exp().expand_as(loc)


def input_layout(cfg: PolicyConfig, planner: bool) -> dict[str, tuple[str, ...]]:
    """The order of the actor's and critic's input blocks, as :func:`make_actor_critic` builds them."""
    signals = tuple(cfg.planner_signal) if planner else ()
    history = (K.OBSERVATION_HISTORY,) if cfg.obs_history else ()
    return {"actor": (K.OBSERVATION, *signals, *cfg.actor_privileged, *history),
            "critic": (K.OBSERVATION, *signals, *critic_extra(cfg), *history)}


def critic_extra(cfg: PolicyConfig) -> tuple[str, ...]:
    """The critic's privileged keys after the actor's observation: its own, then the actor's others (an input
    added to the actor's lands after the critic's, so a warm start only appends); the observation history,
    when read, comes last in both networks."""
    return tuple(cfg.critic_privileged) + tuple(k for k in cfg.actor_privileged if k not in cfg.critic_privileged)


def make_actor_critic(env, cfg: PolicyConfig, planner: GaitPlanner | None):
    """(policy, actor, critic) for ``env`` (a TransformedEnv carrying the planner's primer).

    ``policy`` is the collector's module (planner -> input -> actor, then with ``planner.phase_rate``
    above 0 :class:`~synloco.modules.planner.PhaseAdvance`, which reads the action's last entry); ``actor`` and
    ``critic`` are what ``ClipPPOLoss`` trains (both start from the planner readout
    so they see the same input on collected data).
    """
    signals = cfg.planner_signal if planner is not None else ()
    to_input = PolicyInput(signals, cfg.actor_privileged, history=cfg.obs_history > 0)
    probe = env.fake_tensordict()
    if planner is not None:
        PlannerReadout(planner.network)(probe)
    n_in = to_input(probe).get(POLICY_INPUT).shape[-1]
    n_act = env.action_spec.shape[-1]
    head = GaussianHead(_mlp(n_act, cfg.actor_hidden, cfg.activation), n_act, cfg.init_noise_std)
    head(torch.zeros(1, n_in))  # materialise the lazy first layer on the input size
    dist_params = TensorDictModule(head, in_keys=[POLICY_INPUT], out_keys=["loc", "scale"])
    prefix = [PlannerReadout(planner.network)] if planner is not None else []
    actor = ProbabilisticActor(
        TensorDictSequential(*prefix, to_input, dist_params),
        in_keys=["loc", "scale"], out_keys=["action"], spec=env.action_spec,
        distribution_class=IndependentNormal, return_log_prob=True)
    to_critic_input = PolicyInput(signals, critic_extra(cfg), out_key=CRITIC_INPUT, option="critic_privileged",
                                  history=cfg.obs_history > 0)
    n_critic_in = to_critic_input(probe).get(CRITIC_INPUT).shape[-1]
    value_net = _mlp(1, cfg.critic_hidden, cfg.activation)
    value_net(torch.zeros(1, n_critic_in))
    critic = TensorDictSequential(*prefix, to_critic_input,
                                  ValueOperator(value_net, in_keys=[CRITIC_INPUT]))
    if planner is None:
        policy = actor
    elif planner.phase_rate > 0:  # the action's last entry sets the planner's rate
        policy = TensorDictSequential(planner, actor, PhaseAdvance(planner.network, planner.phase_rate))
    else:
        policy = TensorDictSequential(planner, actor)
    return policy, actor, critic
