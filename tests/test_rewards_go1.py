"""The full reward stack on the real Go1 envs: batched and dm-control."""

import torch
from torchrl.envs import TransformedEnv
from torchrl.envs.utils import check_env_specs

from synloco import keys as K
from synloco import rewards as R
from synloco.envs.batched import Go1Env
from synloco.envs.dm_task import make_torchrl_dm_env


def test_full_stack_on_batched_env_specs_and_weighted_sum_on_a_rollout():
    env = TransformedEnv(Go1Env(num_envs=6, seed=0), R.make_reward_transform(R.PAPER_WEIGHTS, dt=0.02))
    check_env_specs(env)
    td = env.rollout(60, break_when_any_done=False)  # spawn, fall to the ground, touchdowns
    nxt = td["next"]
    terms = nxt[K.REWARD_TERMS]
    expected = 0.02 * sum(w * terms[n] for n, w in R.PAPER_WEIGHTS.items())
    torch.testing.assert_close(nxt["reward"], expected)
    assert nxt[K.FOOT_FIRST_CONTACT].any(), "the rollout should contain touchdowns"
    assert (terms["feet_air_time"] != 0).any()
    assert (terms["tracking_lin_vel"] > 0).all() and (terms["tracking_lin_vel"] <= 1).all()
    for name in R.PAPER_WEIGHTS:
        assert torch.isfinite(terms[name]).all(), name


def test_full_stack_on_the_dm_control_task():
    env = TransformedEnv(make_torchrl_dm_env(seed=0), R.make_reward_transform(R.PAPER_WEIGHTS, dt=0.02))
    check_env_specs(env)
    nxt = env.rollout(5)["next"]
    assert set(nxt[K.REWARD_TERMS].keys()) == set(R.PAPER_WEIGHTS)
