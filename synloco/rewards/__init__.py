"""SYNLOCO reward terms as composable TorchRL transforms (SYNLOCO Table I, reward functions).

- :mod:`synloco.rewards.functional`: the math, plain tensor functions.
- :mod:`synloco.rewards.terms`: one :class:`RewardTerm` transform per term,
  writing its unweighted value under ``("reward_terms", name)``.
- :mod:`synloco.rewards.compose`: :func:`make_reward_transform` builds the
  env's ``"reward" = sum(weight * term * dt)`` from ``{name: weight}``.
- :mod:`synloco.rewards.testing`: a small env writing every key of the contract.

Examples:
    >>> from torchrl.envs import TransformedEnv
    >>> from synloco.rewards import PAPER_WEIGHTS, make_reward_transform
    >>> from synloco.rewards.testing import KeyContractEnv
    >>> env = TransformedEnv(KeyContractEnv(batch_size=[2]), make_reward_transform(PAPER_WEIGHTS))
    >>> len(env.rollout(2)["next", "reward_terms"].keys())
    11
"""

from synloco.rewards.base import MissingRewardInputError, RewardTerm
from synloco.rewards.compose import (
    PAPER_WEIGHTS,
    POLICY_DT,
    RewardComposer,
    WeightedRewardSum,
    make_reward_transform,
    reward_term_means,
)
from synloco.rewards.registry import TERM_REGISTRY, get_term_class, register_term, term_params
from synloco.rewards.terms import (
    ActionRate,
    AngVelXY,
    BaseHeight,
    FeetAirTime,
    FeetClearance,
    FootPosition,
    JointAcc,
    LinVelZ,
    Orientation,
    SelfCollision,
    SwingContact,
    Termination,
    TrackingAngVel,
    TrackingLinVel,
)

__all__ = [
    "PAPER_WEIGHTS",
    "POLICY_DT",
    "TERM_REGISTRY",
    "ActionRate",
    "AngVelXY",
    "BaseHeight",
    "FeetAirTime",
    "FeetClearance",
    "FootPosition",
    "JointAcc",
    "LinVelZ",
    "MissingRewardInputError",
    "Orientation",
    "RewardComposer",
    "RewardTerm",
    "SelfCollision",
    "SwingContact",
    "Termination",
    "TrackingAngVel",
    "TrackingLinVel",
    "WeightedRewardSum",
    "get_term_class",
    "make_reward_transform",
    "register_term",
    "reward_term_means",
    "term_params",
]
