"""The Go1's left-right mirror symmetry on the networks' inputs and the actions (an extension, not in the paper).

Mirrored in the trunk's sagittal plane (x forward, z up; y flips), a robot state is again a
state of the same robot, and a symmetric policy answers the mirrored input with the mirrored
action. Each map is a signed permutation matrix ``S`` (``x_mirror = x @ S.T``, ``S @ S = I``):

- commands (v*_x, v*_y, w*_z) -> (v*_x, -v*_y, -w*_z); a body-frame velocity (v_x, v_y, v_z)
  -> (v_x, -v_y, v_z); an angular velocity (w_x, w_y, w_z) -> (-w_x, w_y, -w_z); gravity in the
  body frame (g_x, g_y, g_z) -> (g_x, -g_y, g_z);
- joints, joint velocities, actions and the planner's joint targets: each leg takes its mirror
  leg's values, the hip (abduction) with its sign flipped (``kinematics.mirror_matrix``; the default
  pose holds the hips at 0, so angles relative to it mirror the same way); per-foot values
  (contact, air time) swap legs;
- the planner's oscillator state o -> -o: half a period on along its limit cycle, where a
  symmetric trot's left legs play its right legs' mirror image (``CPGNetwork.symmetrise``;
  exact for ``planner.symmetric``).

``algo.symmetry_coef`` trains the actor towards ``mu(S x) = M mu(x)`` (``train.symmetry_loss``);
``algo.augment_symmetry`` adds every frame's mirror image to the PPO batch (:func:`with_mirror`).
"""

from __future__ import annotations

from typing import Sequence

import torch

from synloco import keys as K
from synloco.envs.task import OBS_DIM
from synloco.modules.kinematics import MIRROR_LEGS, mirror_matrix
from synloco.modules.policy import CRITIC_INPUT, PLANNER_SIGNALS, POLICY_INPUT

_COMMANDS = (1.0, -1.0, -1.0)
_LINEAR = (1.0, -1.0, 1.0)  # a velocity in the body frame; gravity in the body frame too
_ANGULAR = (-1.0, 1.0, -1.0)


def _diag(signs: Sequence[float]) -> torch.Tensor:
    return torch.diag(torch.tensor(signs, dtype=torch.float32))


def _legs() -> torch.Tensor:
    """(4, 4) per-foot values of the mirror legs."""
    return torch.eye(4)[list(MIRROR_LEGS)]


def observation_mirror() -> torch.Tensor:
    """(49, 49) on the env's observation (``Go1Task.observation``): commands, angular velocity,
    gravity, joint positions, joint velocities, foot contacts, last action."""
    joints = mirror_matrix()
    return torch.block_diag(_diag(_COMMANDS), _diag(_ANGULAR), _diag(_LINEAR), joints, joints, _legs(), joints)


#: each input block the networks can see (synloco.modules.policy.input_layout) -> its mirror
BLOCKS = {
    K.OBSERVATION: observation_mirror,
    "oscillator": lambda: -torch.eye(2),
    "q_cpg": mirror_matrix,
    K.BASE_LIN_VEL: lambda: _diag(_LINEAR),
    K.LEG_VELOCITY: lambda: _diag(_LINEAR),
    K.BASE_HEIGHT: lambda: torch.eye(1),
    K.FOOT_AIR_TIME: _legs,
}


def history_mirror(frames: int) -> torch.Tensor:
    """(49 H, 49 H) on the observation history (``policy.obs_history = H``): each past observation mirrored."""
    return torch.block_diag(*[observation_mirror()] * frames) if frames else torch.zeros(0, 0)


def _block_mirror(block: str, width: int) -> torch.Tensor:
    """The mirror of one input block; the history's size is read off its ``width``."""
    return history_mirror(width // OBS_DIM) if block == K.OBSERVATION_HISTORY else BLOCKS[block]()


def input_mirror(blocks: Sequence[str], obs_history: int = 0) -> torch.Tensor:
    """(D, D) on an input made of ``blocks`` in this order (``input_layout(...)["actor"]``); a
    ``"observation_history"`` block holds ``obs_history`` observations."""
    valid = (*BLOCKS, K.OBSERVATION_HISTORY)
    bad = [b for b in blocks if b not in valid]
    if bad:
        raise ValueError(f"no mirror image known for the input block(s) {bad}; valid blocks: {sorted(valid)}")
    return torch.block_diag(*(_block_mirror(b, obs_history * OBS_DIM) for b in blocks))


def action_mirror(num_actions: int = 12) -> torch.Tensor:
    """(A, A) on the actions: the 12 joint offsets from the planner's or the default pose, then any
    entry the mirror image keeps (the planner's rate, ``planner.phase_rate``: the mirrored robot
    plays the same rhythm half a cycle on)."""
    if num_actions < 12:
        raise ValueError(f"the actions hold the 12 joint offsets first, got {num_actions} entries")
    return torch.block_diag(mirror_matrix(), torch.eye(num_actions - 12))


#: what the actor and critic compute from the collected keys: left out of a mirrored batch
_DERIVED = (K.CPG_SIGNAL, K.Q_CPG, POLICY_INPUT, CRITIC_INPUT)
#: the collected keys an input block is read as it is (synloco.modules.policy.PolicyInput); the planner's
#: blocks are recomputed from its mirrored state
_RAW_KEYS = tuple(k for k in BLOCKS if k not in PLANNER_SIGNALS) + (K.OBSERVATION_HISTORY,)


def mirror_batch(batch, init_state: torch.Tensor | None):
    """The mirror image of a batch of collected frames (PPO's, one frame per row), for rsl_rl's symmetry
    data augmentation: the same transitions seen from the mirrored robot.

    The networks' inputs are mirrored where they are read from: the observation, the privileged keys
    present (:data:`BLOCKS`) and the observation history, and the planner's state o -> -o (``init_state``,
    the planner's phase-0 state, stands in where ``is_init`` is set; None without a planner), from which the actor and critic
    recompute the planner's signals. The action and the collecting distribution's mean mirror by
    :func:`action_mirror`, its std by the same permutation. The advantage, the return and the action's
    log-probability under the collecting policy stay (they are the original frame's: exact for a
    symmetric policy, rsl_rl's reading). Returns a new TensorDict; ``batch`` is left as it is.
    """
    out = batch.clone(recurse=False).exclude(*_DERIVED)  # the networks recompute them from the mirrored keys
    for key in _RAW_KEYS:
        if key in batch.keys():
            x = batch.get(key)
            out.set(key, x @ _block_mirror(key, x.shape[-1]).to(x.dtype).T)
    if init_state is not None:
        state = torch.where(batch.get(K.IS_INIT), init_state, batch.get(K.CPG_STATE))
        out.set(K.CPG_STATE, -state)
        out.set(K.IS_INIT, torch.zeros_like(batch.get(K.IS_INIT)))
    m = action_mirror(batch.get("action").shape[-1]).to(batch.get("action").dtype)
    for key in ("action", "loc"):
        out.set(key, batch.get(key) @ m.T)
    out.set("scale", batch.get("scale") @ m.abs().T)
    return out


def with_mirror(batch, init_state: torch.Tensor | None):
    """``batch`` followed by its :func:`mirror_batch` (twice the rows), without the keys the networks compute
    from the others (both halves get them anew from the loss's forward pass)."""
    return torch.cat([batch.exclude(*_DERIVED), mirror_batch(batch, init_state)])
