"""The explicit registry of reward terms: name -> :class:`RewardTerm` subclass.

Built-in terms register themselves in :mod:`synloco.rewards.terms`; a user's
term registers with the same decorator::

    >>> import torch
    >>> from synloco.rewards import RewardTerm, register_term, TERM_REGISTRY
    >>> @register_term
    ... class JointVelSq(RewardTerm):
    ...     '''||qdot||^2 [rad^2/s^2].'''
    ...     name = "joint_vel_sq"
    ...     def __init__(self):
    ...         super().__init__(reads=["joint_vel"])
    ...     def compute(self, joint_vel):
    ...         return torch.sum(joint_vel**2, dim=-1, keepdim=True)
    >>> TERM_REGISTRY["joint_vel_sq"] is JointVelSq
    True
    >>> _ = TERM_REGISTRY.pop("joint_vel_sq")  # keep this example from leaking
"""

from __future__ import annotations

import difflib
import inspect
from collections.abc import Iterable

from synloco.rewards.base import RewardTerm

TERM_REGISTRY: dict[str, type[RewardTerm]] = {}


def register_term(cls: type[RewardTerm]) -> type[RewardTerm]:
    """Class decorator: adds a :class:`RewardTerm` subclass under its ``name``.

    Raises if the class is not a RewardTerm, has no ``name``, or the name is
    taken by another class.
    """
    if not (isinstance(cls, type) and issubclass(cls, RewardTerm)):
        raise TypeError(f"register_term expects a RewardTerm subclass, got {cls!r}")
    name = cls.__dict__.get("name")
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"{cls.__name__} must set a class attribute `name` (an identifier), got {name!r}")
    registered = TERM_REGISTRY.get(name)
    if registered is not None and registered is not cls:
        raise ValueError(
            f"reward term name {name!r} is already registered by {registered.__qualname__}"
        )
    TERM_REGISTRY[name] = cls
    return cls


def suggest(name: str, choices: Iterable[str]) -> str:
    """' Did you mean ...?' for the close matches of ``name`` in ``choices``, or ''."""
    close = difflib.get_close_matches(name, list(choices), n=3, cutoff=0.6)
    return f" Did you mean {' or '.join(map(repr, close))}?" if close else ""


def get_term_class(name: str) -> type[RewardTerm]:
    """The registered class for ``name``; an unknown name is an error listing valid ones."""
    if not isinstance(name, str) or name not in TERM_REGISTRY:
        raise ValueError(
            f"unknown reward term {name!r}.{suggest(str(name), TERM_REGISTRY)} "
            f"Valid terms: {sorted(TERM_REGISTRY)}"
        )
    return TERM_REGISTRY[name]


def term_params(cls: type[RewardTerm]) -> tuple[str, ...]:
    """The parameter names a term class accepts (its keyword-only ``__init__`` arguments)."""
    signature = inspect.signature(cls.__init__)
    return tuple(
        p.name for p in signature.parameters.values() if p.kind is inspect.Parameter.KEYWORD_ONLY
    )
