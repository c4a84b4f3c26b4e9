"""A small TorchRL env that writes every env key of :mod:`synloco.keys` with random values.

It has no physics: each step draws fresh, well-formed values (unit gravity,
touchdowns only on feet in contact, ``prev_action`` equal to the previous
step's ``last_action``...). It exists to test reward terms and other consumers
of the key contract without MuJoCo, and shows that a term runs on any TorchRL
env that writes the keys it documents.

Examples:
    >>> from torchrl.envs.utils import check_env_specs
    >>> from synloco.rewards.testing import KeyContractEnv
    >>> env = KeyContractEnv(batch_size=[3], seed=0)
    >>> check_env_specs(env)
    >>> env.rollout(2)["next", "foot_pos_b"].shape
    torch.Size([3, 2, 4, 3])
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from synloco import keys

NUM_JOINTS = 12
NUM_FEET = 4
OBSERVATION_DIM = 49
NOMINAL_HEIGHT = 0.27  # [m]
# Nominal foot positions in the body frame [m], legs FR, FL, RR, RL.
NOMINAL_FEET_B = torch.tensor(
    [[0.19, -0.13, -0.27], [0.19, 0.13, -0.27], [-0.19, -0.13, -0.27], [-0.19, 0.13, -0.27]]
)

_FLOAT_SHAPES = {
    keys.OBSERVATION: (OBSERVATION_DIM,),
    keys.COMMANDS: (3,),
    keys.BASE_LIN_VEL: (3,),
    keys.BASE_ANG_VEL: (3,),
    keys.PROJECTED_GRAVITY: (3,),
    keys.BASE_HEIGHT: (1,),
    keys.JOINT_POS: (NUM_JOINTS,),
    keys.JOINT_VEL: (NUM_JOINTS,),
    keys.JOINT_ACC: (NUM_JOINTS,),
    keys.LAST_ACTION: (NUM_JOINTS,),
    keys.PREV_ACTION: (NUM_JOINTS,),
    keys.JOINT_BASE: (NUM_JOINTS,),
    keys.JOINT_TARGET: (NUM_JOINTS,),
    keys.FOOT_AIR_TIME: (NUM_FEET,),
    keys.FOOT_POS_B: (NUM_FEET, 3),
    keys.FOOT_POS_DES_B: (NUM_FEET, 3),
    keys.FOOT_COLLISIONS: (1,),
    keys.PUSH_AGE: (1,),
}
_BOOL_SHAPES = {
    keys.FOOT_CONTACT: (NUM_FEET,),
    keys.FOOT_FIRST_CONTACT: (NUM_FEET,),
    keys.PHYSICS_UNSTABLE: (1,),
}


class KeyContractEnv(EnvBase):
    """Writes all env keys of :mod:`synloco.keys`, random but well-formed; batch ``[N]``.

    Actions are 12 values in [-1, 1]; the reward is 0 (a reward transform
    replaces it); episodes never end. Every reset redraws all robots.

    Args:
        batch_size: ``[N]``, the number of robots.
        seed: seed of the env's own generator.
    """

    def __init__(self, batch_size: Sequence[int] = (4,), seed: int = 0):
        super().__init__(device="cpu", batch_size=torch.Size(batch_size))
        self.rng = torch.Generator().manual_seed(seed)
        batch = self.batch_size
        self.observation_spec = Composite(
            {k: Unbounded(shape=(*batch, *s), dtype=torch.float32) for k, s in _FLOAT_SHAPES.items()}
            | {k: Categorical(2, shape=(*batch, *s), dtype=torch.bool) for k, s in _BOOL_SHAPES.items()},
            shape=batch,
        )
        self.action_spec = Bounded(-1.0, 1.0, shape=(*batch, NUM_JOINTS), dtype=torch.float32)
        self.reward_spec = Unbounded(shape=(*batch, 1), dtype=torch.float32)

    def _set_seed(self, seed: int | None) -> None:
        if seed is not None:
            self.rng.manual_seed(seed)

    def _uniform(self, *shape: int, low: float = -1.0, high: float = 1.0) -> torch.Tensor:
        return low + (high - low) * torch.rand(*self.batch_size, *shape, generator=self.rng)

    def _normal(self, *shape: int, std: float = 1.0) -> torch.Tensor:
        return std * torch.randn(*self.batch_size, *shape, generator=self.rng)

    def _draw(self, last_action: torch.Tensor, prev_action: torch.Tensor) -> TensorDict:
        gravity = torch.tensor([0.0, 0.0, -1.0]) + self._normal(3, std=0.1)
        contact = self._uniform(NUM_FEET, low=0.0) < 0.5
        first_contact = contact & (self._uniform(NUM_FEET, low=0.0) < 0.5)
        foot_pos = NOMINAL_FEET_B + self._normal(NUM_FEET, 3, std=0.03)
        values = {
            keys.OBSERVATION: self._normal(OBSERVATION_DIM),
            keys.COMMANDS: self._uniform(3),  # [m/s, m/s, rad/s]
            keys.BASE_LIN_VEL: self._normal(3, std=0.5),  # [m/s]
            keys.BASE_ANG_VEL: self._normal(3, std=0.5),  # [rad/s]
            keys.PROJECTED_GRAVITY: gravity / torch.linalg.vector_norm(gravity, dim=-1, keepdim=True),
            keys.BASE_HEIGHT: NOMINAL_HEIGHT + self._normal(1, std=0.02),  # [m]
            keys.JOINT_POS: self._normal(NUM_JOINTS, std=0.3),  # [rad]
            keys.JOINT_VEL: self._normal(NUM_JOINTS, std=2.0),  # [rad/s]
            keys.JOINT_ACC: self._normal(NUM_JOINTS, std=100.0),  # [rad/s^2]
            keys.LAST_ACTION: last_action,
            keys.PREV_ACTION: prev_action,
            keys.JOINT_BASE: self._normal(NUM_JOINTS, std=0.3),  # [rad]
            keys.JOINT_TARGET: self._normal(NUM_JOINTS, std=0.3),  # [rad]
            keys.FOOT_CONTACT: contact,
            keys.FOOT_FIRST_CONTACT: first_contact,
            keys.FOOT_AIR_TIME: self._uniform(NUM_FEET, low=0.0, high=0.8) * (~contact | first_contact),
            keys.FOOT_POS_B: foot_pos,  # [m]
            keys.FOOT_POS_DES_B: foot_pos + self._normal(NUM_FEET, 3, std=0.05),  # [m]
            keys.FOOT_COLLISIONS: torch.randint(0, 3, (*self.batch_size, 1), generator=self.rng).float(),
            keys.PUSH_AGE: self._uniform(1, low=0.0, high=3.0),  # [s]
            keys.PHYSICS_UNSTABLE: torch.zeros(*self.batch_size, 1, dtype=torch.bool),
        }
        return TensorDict(values, batch_size=self.batch_size, device=self.device)

    def _done(self) -> dict[str, torch.Tensor]:
        never = torch.zeros(*self.batch_size, 1, dtype=torch.bool)
        return {"done": never, "terminated": never.clone()}

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        zeros = torch.zeros(*self.batch_size, NUM_JOINTS)
        out = self._draw(last_action=zeros, prev_action=zeros.clone())
        out.update(self._done())
        return out

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        out = self._draw(
            last_action=tensordict.get("action").clone(),
            prev_action=tensordict.get(keys.LAST_ACTION).clone(),
        )
        out.set("reward", torch.zeros(*self.batch_size, 1))
        out.update(self._done())
        return out
