"""The base class of a reward term transform, and the checks shared by the rewards package."""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from contextvars import ContextVar
from typing import ClassVar

import torch
from tensordict import TensorDictBase, unravel_key
from tensordict.utils import NestedKey
from torch import Tensor
from torchrl.data import Composite, Unbounded
from torchrl.envs import EnvBase, Transform

from synloco import keys


class MissingRewardInputError(KeyError):
    """A reward transform reads a key that the env (or the data) does not provide."""

    def __str__(self) -> str:
        return str(self.args[0])


def check_number(owner: str, name: str, value: object, *, positive: bool = False) -> float:
    """Returns ``value`` as a float, or raises naming ``owner`` and ``name``.

    Booleans, strings and None are rejected (``True`` is an int in Python, and a
    weight of ``True`` is far more likely a config slip than a 1).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(
            f"{owner}: {name} must be a number, got {value!r} ({type(value).__name__})"
        )
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{owner}: {name} must be finite, got {value!r}")
    if positive and value <= 0.0:
        raise ValueError(f"{owner}: {name} must be > 0, got {value!r}")
    return value


def check_keys_provided(owner: str, required: Sequence[NestedKey], spec: Composite) -> None:
    """Raises :class:`MissingRewardInputError` if a required key is not a leaf of ``spec``."""
    provided = {unravel_key(k) for k in spec.keys(True, True)}
    missing = [k for k in required if unravel_key(k) not in provided]
    if missing:
        raise MissingRewardInputError(
            f"{owner} reads {', '.join(map(repr, missing))}, which the env does not provide. "
            f"The env provides: {sorted(map(str, provided))}. Write the key in the env "
            f"(see synloco.keys) or rename it upstream (torchrl RenameTransform)."
        )


class RewardTerm(Transform):
    """One SYNLOCO reward term (SYNLOCO Table I, reward functions) as a TorchRL transform.

    A term only *reads* the keys the env writes (:mod:`synloco.keys`) and writes
    its unweighted value, shape ``(*batch, 1)`` float32, under
    ``("reward_terms", name)``, both at reset and under ``"next"`` after each
    step. It keeps no state, so enabling one term never changes another.

    The value is declared in the observation spec (so ``check_env_specs``
    passes and collectors keep it). The keys a term reads are its ``in_keys``;
    they are checked against the parent env's observation spec as soon as the
    term is attached to an env (directly, inside a Compose, or by
    ``append_transform``), again whenever the env builds its specs, and at run
    time: a missing key is an error naming the key, the term and the keys the
    env provides.

    Subclasses set the class attribute ``name``, pass the keys they read to
    ``__init__`` and implement :meth:`compute`, which receives each in_key as a
    keyword argument of the same name and returns a ``(*batch, 1)`` tensor
    (usually by calling a function of :mod:`synloco.rewards.functional`).
    Term parameters are keyword-only ``__init__`` arguments whose names are
    unique across terms: they are the flat parameter names of the reward
    config (``conf/reward/``).

    Called directly on a TensorDict (as in a replay buffer), a term computes
    its value from the root keys of that TensorDict.
    """

    name: ClassVar[str]

    def __init__(self, reads: Sequence[str]):
        super().__init__(in_keys=list(reads), out_keys=[(keys.REWARD_TERMS, self.name)])

    @property
    def out_key(self) -> tuple[str, str]:
        """Where the unweighted value is written: ``("reward_terms", name)``."""
        return self.out_keys[0]

    def compute(self, **inputs: Tensor) -> Tensor:
        """The unweighted term, (*batch, 1), from the tensors of the in_keys."""
        raise NotImplementedError

    def _owner(self) -> str:
        return f"reward term {self.name!r} ({type(self).__name__})"

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        inputs = {}
        for key in self.in_keys:
            value = next_tensordict.get(key, None)
            if value is None:
                raise MissingRewardInputError(
                    f"{self._owner()} reads {key!r}, which is not in the data. "
                    f"Present keys: {sorted(map(str, next_tensordict.keys(True, True)))}"
                )
            inputs[key] = value
        term = self.compute(**inputs)
        expected = (*next_tensordict.batch_size, 1)
        if tuple(term.shape) != expected:
            shapes = {key: tuple(v.shape) for key, v in inputs.items()}
            raise ValueError(
                f"{self._owner()} computed shape {tuple(term.shape)}, expected {expected}. "
                f"Input shapes: {shapes} (see synloco.keys for the expected ones)"
            )
        next_tensordict.set(self.out_key, term.to(torch.float32))
        return next_tensordict

    def _reset(
        self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
    ) -> TensorDictBase:
        return self._call(tensordict_reset)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict)

    def check_inputs(self, observation_spec: Composite) -> None:
        """Raises :class:`MissingRewardInputError` if a key this term reads is not in the spec."""
        check_keys_provided(self._owner(), self.in_keys, observation_spec)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        self.check_inputs(observation_spec)
        observation_spec[self.out_key] = Unbounded(
            shape=(*observation_spec.shape, 1),
            dtype=torch.float32,
            device=observation_spec.device,
        )
        return observation_spec

    def set_container(self, container: Transform | EnvBase) -> None:
        super().set_container(container)
        if not getattr(container, "checks_its_terms", False):
            check_inputs_against_parent(self)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, in_keys={self.in_keys})"


# True while an attachment check rebuilds a parent env: the transforms cloned
# into that throwaway parent are attached too, and must not check (and rebuild)
# in turn. It only gates validation; no reward value depends on it.
_CHECK_IN_PROGRESS: ContextVar[bool] = ContextVar("synloco_reward_check", default=False)


def parent_observation_spec(transform: Transform) -> Composite | None:
    """The observation spec of ``transform``'s parent env (the env up to it), or None without one yet.

    Building the parent clones the transforms before ``transform``; the ones among them that check
    their own parent on attachment skip it while this runs.
    """
    if _CHECK_IN_PROGRESS.get():
        return None
    token = _CHECK_IN_PROGRESS.set(True)
    try:
        parent = transform.parent
        return None if parent is None else parent.full_observation_spec.clone()
    except Exception:
        # Some upstream transforms cannot build specs before they are
        # initialised (e.g. a lazy ObservationNorm); the same check then runs
        # in transform_observation_spec when the env builds its specs.
        return None
    finally:
        _CHECK_IN_PROGRESS.reset(token)
        transform.empty_cache()


def check_inputs_against_parent(term: RewardTerm) -> None:
    """Checks ``term``'s in_keys against its parent env's spec, if it has a parent yet."""
    spec = parent_observation_spec(term)
    if spec is not None:
        term.check_inputs(spec)
