"""The gait planner as a TensorDictModule: a thin, key-aware shell (SYNLOCO Sec. III-A, Fig. 2).

Keys (``synloco.keys``): reads ``cpg_state`` (N, 2) and ``is_init`` (N, 1)
bool; writes ``cpg_signal`` (N, 2), the state used at this step, ``q_cpg``
(N, 12) baseline joints [rad], and ``("next", "cpg_state")``, the state after
one update. Where ``is_init`` is True the oscillator restarts at its phase-0
state, so each robot's planner restarts at its own episode start, also under
partial resets inside a torchrl ``Collector`` (docs/paper_readings.md Sec. 2 and 4).

The env needs two transforms, like torchrl's ``LSTMModule``:
``InitTracker()`` (writes ``is_init``) and ``planner.make_tensordict_primer()``
(declares ``cpg_state`` so it exists, as zeros, at reset; ``env.step`` keeps the
``("next", "cpg_state")`` the planner wrote and ``step_mdp`` carries it over).
Called on a tensordict without a ``"next"`` entry, e.g. by a critic on a
batch of observations, the module creates ``"next"`` and writes the next state
there; on collected data it rewrites the same value the collector stored.
Any leading batch shape works.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.data import Unbounded
from torchrl.envs.transforms import TensorDictPrimer

from synloco.keys import CPG_SIGNAL, CPG_STATE, IS_INIT, Q_CPG
from synloco.modules.checkpoint import DEFAULT_WEIGHTS, load_network
from synloco.modules.cpg_config import CPGConfig
from synloco.modules.cpg_network import CPGNetwork
from synloco.modules.oscillator import rotate_clockwise


class GaitPlanner(TensorDictModuleBase):
    """CPG gait planner over TensorDicts; ``network`` is the plain ``CPGNetwork``."""

    def __init__(self, network: CPGNetwork, phase_rate: float = 0.0):
        super().__init__()
        self.network = network
        # > 0: the policy's last action sets the rate (PhaseAdvance rewrites the next state); 0: the paper's
        self.phase_rate = float(phase_rate)
        self.in_keys = [CPG_STATE, IS_INIT]
        self.out_keys = [CPG_SIGNAL, Q_CPG, ("next", CPG_STATE)]

    @classmethod
    def from_config(cls, cfg: CPGConfig) -> GaitPlanner:
        """An untrained planner (motor weights zero); use ``load_planner`` for cloned weights."""
        return cls(CPGNetwork(cfg))

    @property
    def init_state(self) -> torch.Tensor:
        """The phase-0 state, (2,)."""
        return self.network.init_state

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        for key, hint in ((CPG_STATE, "planner.make_tensordict_primer()"), (IS_INIT, "torchrl.envs.InitTracker()")):
            if key not in tensordict.keys():
                raise KeyError(f"GaitPlanner needs the key {key!r}; add {hint} to the env's transforms")
        state = tensordict.get(CPG_STATE)
        is_init = tensordict.get(IS_INIT)
        o = torch.where(is_init, self.network.init_state.to(state.dtype), state)
        tensordict.set(CPG_SIGNAL, o)
        tensordict.set(Q_CPG, self.network(o))
        tensordict.set(("next", CPG_STATE), self.network.step(o))
        return tensordict

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """Declares ``cpg_state`` (2,) in the env's specs so it exists (zeros) at reset."""
        return TensorDictPrimer({CPG_STATE: Unbounded(shape=(2,), dtype=torch.float32)}, expand_specs=True)


class PhaseAdvance(TensorDictModuleBase):
    """The planner's rate set by the policy (an extension, not in the paper, whose rhythm is fixed).

    Placed after the actor: reads ``cpg_signal`` (the state the planner used at this step) and the
    action's last entry ``u``, writes ``("next", "cpg_state")``: one oscillator update, then a
    further clockwise turn by ``rate u' 2 pi / T`` (``u' = clip(u, -1, 1)``, ``T`` the measured
    period in updates), so the gait cycle runs at ``1 + rate u'`` times its nominal frequency. At
    ``u = 0`` the state is the planner's own next state bit for bit. A turn keeps the state on the
    nearly circular cycle (its radius varies by under 1 %), so the RBF layer reads it as a phase.
    """

    def __init__(self, network: CPGNetwork, rate: float):
        super().__init__()
        if not 0.0 < float(rate) < 1.0:
            raise ValueError(f"planner.phase_rate must lie in (0, 1) to advance the planner, got {rate}")
        self.network, self.rate = network, float(rate)
        self.in_keys = [CPG_SIGNAL, "action"]
        self.out_keys = [("next", CPG_STATE)]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        o = tensordict.get(CPG_SIGNAL)
        u = tensordict.get("action")[..., -1].clamp(-1.0, 1.0)
        turn = self.rate * u * (2.0 * math.pi / self.network.steps_per_cycle)
        nxt = rotate_clockwise(self.network.step(o), torch.cos(turn), torch.sin(turn))  # as the oscillator turns
        tensordict.set(("next", CPG_STATE), nxt)
        return tensordict


def load_planner(
    path: str | Path | None = None, cpg: CPGConfig | Mapping[str, Any] | None = None, trainable: bool = False
) -> GaitPlanner:
    """The ``GaitPlanner`` with cloned weights; frozen unless ``trainable`` (RL only learns the residual)."""
    network = load_network(path, cpg)
    network.requires_grad_(trainable)
    return GaitPlanner(network)


def load_default_planner(cpg: CPGConfig | Mapping[str, Any] | None = None) -> GaitPlanner:
    """The planner with the shipped trot weights (``synloco/assets/planner_trot.pt``)."""
    return load_planner(DEFAULT_WEIGHTS, cpg)
