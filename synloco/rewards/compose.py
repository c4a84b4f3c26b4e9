"""Composing reward terms into the env's reward: total = sum(weight * term * dt).

SYNLOCO Table I (reward functions and weights). :func:`make_reward_transform`
turns a ``{name: weight}`` mapping (the ``terms`` of ``conf/reward/*.yaml``)
into a :class:`RewardComposer`: the term transforms, then a
:class:`WeightedRewardSum` that writes ``"reward"``. Every term's unweighted
value stays in the data under ``("reward_terms", name)`` for logging.

Examples:
    >>> import torch
    >>> from torchrl.envs import TransformedEnv
    >>> from synloco.rewards import make_reward_transform
    >>> from synloco.rewards.testing import KeyContractEnv
    >>> rewards = make_reward_transform(
    ...     {"tracking_lin_vel": 1.0, "lin_vel_z": -2.0, "base_height": 0.0},
    ...     dt=0.02,
    ...     base_height_target=0.27,
    ... )
    >>> env = TransformedEnv(KeyContractEnv(batch_size=[2]), rewards)
    >>> td = env.rollout(3)
    >>> td["next", "reward"].shape
    torch.Size([2, 3, 1])
    >>> sorted(td["next", "reward_terms"].keys())
    ['base_height', 'lin_vel_z', 'tracking_lin_vel']
    >>> terms = td["next", "reward_terms"]
    >>> expected = 0.02 * (1.0 * terms["tracking_lin_vel"] - 2.0 * terms["lin_vel_z"])
    >>> bool(torch.allclose(td["next", "reward"], expected))
    True
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs import Compose, EnvBase, Transform

from synloco import keys
from synloco.rewards.base import (
    MissingRewardInputError,
    RewardTerm,
    check_keys_provided,
    check_number,
    parent_observation_spec,
)
from synloco.rewards.registry import TERM_REGISTRY, get_term_class, suggest, term_params

POLICY_DT = 0.02  # [s] 4 physics steps of 0.005 s per action (docs/paper_readings.md Sec. 1)

PAPER_WEIGHTS: dict[str, float] = {
    "tracking_lin_vel": 1.0,
    "tracking_ang_vel": 0.5,
    "lin_vel_z": -2.0,
    "ang_vel_xy": -0.05,
    "orientation": -5.0,
    "base_height": -1.0,
    "joint_acc": -1e-7,
    "action_rate": -0.005,
    "self_collision": -0.001,
    "feet_air_time": 1.5,
    "foot_position": 0.3,
}
"""SYNLOCO Table I weights; ``conf/reward/synloco.yaml`` holds the same."""


class WeightedRewardSum(Transform):
    """Writes ``reward = dt * sum_i(weight_i * term_i)`` from the logged terms.

    With ``only_positive`` the sum is clipped at 0 (``reward = dt * max(0, sum)``), as
    legged_gym's ``only_positive_rewards`` (its default), on which the paper's Isaac Gym
    training builds; the paper (Sec. IV-B) does not say. Without it a robot that is losing
    its balance earns less than nothing per step, so ending the episode early pays: a
    push-trained policy, pushed, earned -0.081 per step until it fell against +0.032 when
    walking. Clipping did not help there: it also drops the penalties that steer a pushed
    robot upright, and falls rose (``docs/paper_readings.md`` Sec. 5).

    Reads ``("reward_terms", name)`` for each weighted term and *replaces* the
    env's ``"reward"`` (the base env's own reward is discarded). A weight of 0
    is allowed: that term must still be present (it is computed and logged)
    but is skipped in the sum, so not even a non-finite value of it leaks in.

    Args:
        weights: ``{term name: weight}``, numbers (bool, str, None rejected).
        dt: policy period [s]; the paper's total is sum(weight * term * dt).
        out_key: the reward key to write.
        only_positive: clip the total at 0 (see above).

    Examples:
        >>> import torch
        >>> from tensordict import TensorDict
        >>> td = TensorDict({("reward_terms", "lin_vel_z"): torch.tensor([[4.0]])}, batch_size=[1])
        >>> WeightedRewardSum({"lin_vel_z": -2.0}, dt=0.02)(td)["reward"]  # -2 * 4 * 0.02
        tensor([[-0.1600]])
    """

    def __init__(
        self, weights: Mapping[str, float], dt: float = POLICY_DT, out_key: str = "reward",
        only_positive: bool = False,
    ):
        if not weights:
            raise ValueError("WeightedRewardSum needs at least one weighted term")
        checked = {
            name: check_number(f"reward term {name!r}", "weight", w) for name, w in weights.items()
        }
        super().__init__(
            in_keys=[(keys.REWARD_TERMS, name) for name in checked], out_keys=[out_key]
        )
        self.weights = checked
        self.dt = check_number("WeightedRewardSum", "dt", dt, positive=True)
        if not isinstance(only_positive, bool):
            raise TypeError(f"WeightedRewardSum: only_positive must be true or false, got {only_positive!r}")
        self.only_positive = only_positive

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        total = torch.zeros((*next_tensordict.batch_size, 1), device=next_tensordict.device)
        for key, weight in zip(self.in_keys, self.weights.values()):
            term = next_tensordict.get(key, None)
            if term is None:
                raise MissingRewardInputError(
                    f"WeightedRewardSum: {key!r} is not in the data; is its term before it?"
                )
            if weight != 0.0:
                total = total + weight * term
        if self.only_positive:
            total = total.clamp_min(0.0)
        next_tensordict.set(self.out_keys[0], total * self.dt)
        return next_tensordict

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        check_keys_provided("WeightedRewardSum", self.in_keys, observation_spec)
        return observation_spec

    def transform_reward_spec(self, reward_spec: Composite) -> Composite:
        reward_spec[self.out_keys[0]] = Unbounded(
            shape=(*reward_spec.shape, 1), dtype=torch.float32, device=reward_spec.device
        )
        return reward_spec

    def __repr__(self) -> str:
        clip = ", only_positive=True" if self.only_positive else ""
        return f"{type(self).__name__}(dt={self.dt}, weights={self.weights}{clip})"


class RewardComposer(Compose):
    """A :class:`~torchrl.envs.Compose` of reward terms followed by their :class:`WeightedRewardSum`.

    When attached to an env (``TransformedEnv(env, composer)``,
    ``env.append_transform(composer)``, inside another Compose) it checks at
    once that the env provides every key each term reads: one build of the
    env up to it, each term seeing the keys of the terms before it.

    Args:
        terms: the term transforms, with distinct names.
        weights: ``{term name: weight}`` with exactly the terms' names.
        dt: policy period [s].
        only_positive: clip the weighted sum at 0 (:class:`WeightedRewardSum`).
    """

    def __init__(
        self, terms: Sequence[RewardTerm], weights: Mapping[str, float], dt: float = POLICY_DT,
        only_positive: bool = False,
    ):
        names = [term.name for term in terms]
        if len(set(names)) != len(names):
            raise ValueError(f"RewardComposer: duplicate term names in {names}")
        if set(names) != set(weights):
            raise ValueError(
                f"RewardComposer: weights for {sorted(weights)} but terms {sorted(names)}"
            )
        super().__init__(*terms, WeightedRewardSum({n: weights[n] for n in names}, dt,
                                                   only_positive=only_positive))

    #: its terms leave the attachment check to it (:meth:`RewardTerm.set_container`)
    checks_its_terms = True

    def set_container(self, container: Transform | EnvBase) -> None:
        super().set_container(container)
        self.check_terms()

    def check_terms(self) -> None:
        """Raises :class:`MissingRewardInputError` if the env up to here lacks a key some term reads."""
        spec = parent_observation_spec(self)
        if spec is not None:
            for term in self.terms.values():
                spec = term.transform_observation_spec(spec)

    @property
    def terms(self) -> dict[str, RewardTerm]:
        """The term transforms by name, in order."""
        return {t.name: t for t in self.transforms[:-1]}

    @property
    def weighted_sum(self) -> WeightedRewardSum:
        """The final transform, which writes the reward."""
        return self.transforms[-1]

    @property
    def weights(self) -> dict[str, float]:
        return dict(self.weighted_sum.weights)

    @property
    def dt(self) -> float:
        return self.weighted_sum.dt

    @property
    def only_positive(self) -> bool:
        return self.weighted_sum.only_positive

    def set_weight(self, name: str, weight: float) -> None:
        """The weight of term ``name`` from now on (0: computed and logged, not added)."""
        if name not in self.weighted_sum.weights:
            raise ValueError(f"RewardComposer: no term {name!r} in this reward; its terms: {list(self.terms)}")
        self.weighted_sum.weights[name] = check_number(f"reward term {name!r}", "weight", weight)

    def replace_term(self, *terms: RewardTerm) -> None:
        """Puts each term where the term of the same name stands (new parameters, the same output key).

        The terms are checked against the env at once, as at construction; the old ones are detached.
        """
        names = list(self.terms)
        unknown = [term.name for term in terms if term.name not in names]
        if unknown:
            raise ValueError(f"RewardComposer: no term {unknown[0]!r} to replace; its terms: {names}")
        self.empty_cache()
        if self.parent is not None:
            self.parent.empty_cache()
        for term in terms:
            index = names.index(term.name)
            old = self.transforms[index]
            self.transforms[index] = term
            old.reset_parent()
            term.set_container(self)
        self.check_terms()

    def clone(self) -> RewardComposer:
        return type(self)([t.clone() for t in self.terms.values()], self.weights, self.dt,
                          only_positive=self.only_positive)


def make_reward_transform(
    terms: Mapping[str, float], dt: float = POLICY_DT, only_positive: bool = False,
    **term_params_: object
) -> RewardComposer:
    """Builds the reward from ``{term name: weight}`` and flat term parameters.

    Validated here, before any env exists: every name must be registered
    (:data:`TERM_REGISTRY`; unknown names are reported with close matches),
    every weight a finite number (bool, str and None are errors), ``dt > 0``,
    and every parameter accepted by some registered term. Each parameter goes
    to the selected terms that accept it (``tracking_sigma`` to both tracking
    terms); one accepted only by unselected terms is ignored, so a variant
    that drops a term keeps the base config's parameters.

    Args:
        terms: ``{name: weight}``, e.g. :data:`PAPER_WEIGHTS` or the ``terms``
            of ``conf/reward/synloco.yaml``. Weight 0: computed and logged,
            not added.
        dt: policy period [s], 0.02 in the paper.
        only_positive: clip the weighted sum at 0, as legged_gym's
            ``only_positive_rewards`` (:class:`WeightedRewardSum`).
        **term_params_: e.g. ``tracking_sigma=0.25``, ``base_height_target=0.27``,
            ``base_height_sigma=8.1e-4``, ``air_time_target=0.5``,
            ``air_time_min_command=0.1`` (None: no gate), ``foot_position_sigma=0.02``,
            ``foot_position_stride_speed=None`` (None: the paper's planner target),
            ``foot_position_stride="forward"`` (or ``"twist"``).

    Returns:
        a :class:`RewardComposer` to put on a TorchRL env.
    """
    if not isinstance(terms, Mapping):
        raise TypeError(f"terms must be a mapping {{name: weight}}, got {type(terms).__name__}")
    if not terms:
        raise ValueError(f"no reward terms given; valid terms: {sorted(TERM_REGISTRY)}")
    classes = {name: get_term_class(name) for name in terms}
    weights = {name: check_number(f"reward term {name!r}", "weight", w) for name, w in terms.items()}
    known = {p for cls in TERM_REGISTRY.values() for p in term_params(cls)}
    for param in term_params_:
        if param not in known:
            raise ValueError(
                f"unknown reward parameter {param!r}.{suggest(param, known)} "
                f"Valid parameters: {sorted(known)}"
            )
    transforms = []
    for cls in classes.values():
        accepted = term_params(cls)
        transforms.append(cls(**{p: v for p, v in term_params_.items() if p in accepted}))
    return RewardComposer(transforms, weights, dt, only_positive=only_positive)


def reward_term_means(tensordict: TensorDictBase, prefix: str = "reward/") -> dict[str, float]:
    """``{prefix + name: mean}`` of the logged terms of a batch (STYLE 5: ``reward/<name>``).

    Reads ``("next", "reward_terms")`` if present (a collected batch), else
    ``"reward_terms"``.
    """
    logged = tensordict.get(("next", keys.REWARD_TERMS), None)
    if logged is None:
        logged = tensordict.get(keys.REWARD_TERMS)
    return {prefix + name: logged.get(name).float().mean().item() for name in logged.keys()}
