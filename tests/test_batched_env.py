"""The batched TorchRL env against the dm-control task, partial resets, blow-ups."""

import numpy as np
import pytest
import torch
from dm_control.rl import control
from torchrl.envs.utils import check_env_specs

from synloco import keys as K
from synloco.envs.batched import Go1Env
from synloco.envs.dm_task import make_dm_env, make_torchrl_dm_env
from synloco.envs.task import TaskConfig


def test_dm_control_task_is_a_plain_environment():
    env = make_dm_env(seed=0)
    assert isinstance(env, control.Environment)
    ts = env.reset()
    assert ts.observation["observation"].shape == (49,)
    ts = env.step(np.zeros(12))
    assert np.isfinite(ts.observation["observation"]).all()


def test_check_env_specs_dm_control_wrapper():
    check_env_specs(make_torchrl_dm_env(seed=0))


@pytest.mark.parametrize("contact", ["fast", "menagerie"])
def test_batched_matches_dm_control_over_episodes(contact):
    """Same seed and actions -> same trajectories, resets included (1 s episodes)."""
    from synloco.envs.go1_model import ModelConfig

    task, model = TaskConfig(episode_length_s=1.0, push_interval_s=0.3), ModelConfig(contact=contact)
    dm = make_dm_env(task, model, seed=11)
    bat = Go1Env(num_envs=1, task=task, model=model, seed=11)
    rng = np.random.default_rng(0)
    ts, td = dm.reset(), bat.reset()
    episodes, worst = 0, 0.0
    for _ in range(160):
        a = rng.normal(size=12).astype(np.float32)
        ts = dm.step(a.astype(np.float64))
        td = bat.step(td.set("action", torch.from_numpy(a)[None]))["next"]
        for key in (K.OBSERVATION, K.JOINT_POS, K.BASE_LIN_VEL, K.FOOT_POS_B, K.COMMANDS):
            worst = max(worst, float(np.abs(ts.observation[key] - td[key][0].numpy()).max()))
        assert ts.last() == bool(td["done"]), "episode ends must coincide"
        if ts.last():
            episodes += 1
            ts, td = dm.reset(), bat.reset()
    assert episodes >= 3
    assert worst < 1e-4, worst


def test_partial_reset_leaves_other_robots_bit_identical():
    env = Go1Env(num_envs=6, seed=0)
    td = env.reset()
    for _ in range(20):
        td = env.step(td.set("action", torch.randn(6, 12) * 0.3))["next"]
    qpos, qvel = env.backend.qpos.copy(), env.backend.qvel.copy()
    before = td.clone()
    mask = torch.tensor([True, False, False, True, False, False])[:, None]
    out = env.reset(td.clone().set("_reset", mask))
    keep = ~mask[:, 0].numpy()
    assert np.array_equal(env.backend.qpos[keep], qpos[keep]) and np.array_equal(env.backend.qvel[keep], qvel[keep])
    for key in (K.OBSERVATION, K.JOINT_POS, K.FOOT_AIR_TIME, K.JOINT_ACC, K.COMMANDS):
        assert torch.equal(out[key][keep], before[key][keep]), key
    assert not torch.equal(out[K.JOINT_POS][~keep], before[K.JOINT_POS][~keep])


def test_forced_blow_up_resets_only_that_robot_and_is_counted():
    env = Go1Env(num_envs=4, seed=0)
    td = env.reset()
    td = env.step(td.set("action", torch.zeros(4, 12)))["next"]
    env.backend.qvel[2, 6:] = 1e12  # absurd joint velocities
    td = env.step(td.set("action", torch.zeros(4, 12)))
    nxt = td["next"]
    assert nxt[K.PHYSICS_UNSTABLE][:, 0].tolist() == [False, False, True, False]
    assert nxt["terminated"][:, 0].tolist() == [False, False, True, False]
    assert env.num_unstable == 1
    for key in nxt.keys(True, True):
        v = nxt[key]
        if v.is_floating_point():
            assert torch.isfinite(v).all(), key
    out = env.reset(nxt.clone().set("_reset", nxt["done"]))
    assert torch.isfinite(out[K.OBSERVATION]).all()
    td = env.step(out.set("action", torch.zeros(4, 12)))["next"]
    assert not td["done"].any()


def test_foot_target_is_fk_of_the_baseline_and_outputs_do_not_alias_state():
    from synloco.modules.kinematics import foot_positions

    env = Go1Env(num_envs=3, seed=0)
    td = env.reset()
    q_cpg = td[K.JOINT_BASE] + torch.tensor([0.1, 0.3, -0.2] * 4)
    td.set(K.Q_BASE_INPUT, q_cpg).set("action", torch.zeros(3, 12))
    nxt = env.step(td)["next"]
    torch.testing.assert_close(nxt[K.JOINT_BASE], q_cpg)
    torch.testing.assert_close(nxt[K.FOOT_POS_DES_B], foot_positions(q_cpg), rtol=0, atol=1e-6)
    done = nxt["done"].clone()
    env.task.terminated[:] = ~env.task.terminated  # the task's arrays change in place next step
    assert torch.equal(nxt["done"], done)


def test_collected_falls_stay_terminated_after_the_partial_reset():
    """torchrl's collector resets fallen robots before storing the step: outputs must be copies."""
    from torchrl.collectors import Collector
    from torchrl.envs.utils import RandomPolicy

    env = Go1Env(num_envs=8, seed=0)
    collector = Collector(env, RandomPolicy(env.action_spec), frames_per_batch=8 * 150, total_frames=8 * 150)
    data = next(iter(collector))
    collector.shutdown()
    nxt = data["next"]
    assert nxt["done"].sum() > 5  # random actions of up to 10 x 0.25 rad: robots fall
    assert torch.equal(nxt["terminated"], nxt["done"])  # no time limit within 150 steps
    # the stored last step of an episode is that step, not the respawned robot
    assert (nxt[K.BASE_HEIGHT][nxt["done"][..., 0]] < 0.3).all()
