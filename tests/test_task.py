"""Behaviour of the shared Go1 task logic, driven through the batched env."""

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from synloco import keys as K
from synloco.envs.batched import Go1Env
from synloco.envs.go1_model import ModelConfig
from synloco.envs.task import TaskConfig


def _run(env, actions):
    td = env.reset()
    out = []
    for a in actions:
        td["action"] = a
        td = env.step(td)
        out.append(td["next"].clone())
        td = td["next"]
    return torch.stack(out, 1)


@pytest.mark.parametrize("n", [1, 64])
def test_check_env_specs(n):
    check_env_specs(Go1Env(num_envs=n, seed=0))


def test_same_seed_same_trajectory_different_seed_differs():
    actions = [torch.randn(4, 12, generator=torch.Generator().manual_seed(i)) * 0.5 for i in range(40)]
    a = _run(Go1Env(num_envs=4, seed=7), actions)
    b = _run(Go1Env(num_envs=4, seed=7), actions)
    c = _run(Go1Env(num_envs=4, seed=8), actions)
    assert (a == b).all()
    assert not torch.equal(a["joint_pos"], c["joint_pos"])
    assert not torch.equal(a["commands"], c["commands"])


def test_commands_resample_every_10_s_within_ranges():
    task = TaskConfig(push_interval_s=0, vx_range=(0.2, 0.4), vy_range=(-0.1, 0.0), wz_range=(0.5, 1.0))
    env = Go1Env(num_envs=3, task=task, seed=1)
    td = _run(env, [torch.zeros(3, 12)] * 501)
    cmd = td["commands"]
    assert not td["done"].any()
    assert (cmd[:, :499] == cmd[:, :1]).all()  # steps 1..499 keep the reset's command
    assert (cmd[:, 499] != cmd[:, 498]).all()  # resampled at step 500 = 10 s
    for i, (lo, hi) in enumerate([(0.2, 0.4), (-0.1, 0.0), (0.5, 1.0)]):
        assert (cmd[..., i] >= lo).all() and (cmd[..., i] <= hi).all()


def test_pushes_fire_at_their_interval_with_bounded_magnitude():
    env = Go1Env(num_envs=8, task=TaskConfig(push_interval_s=0.1, push_max_vel=0.6, push_jitter_s=0.0), seed=2)
    td = env.reset()
    pushes = []
    for step in range(1, 16):
        before = env.task.last_push.copy()
        td = env.step(td.set("action", torch.zeros(8, 12)))["next"]
        fired = not np.array_equal(before, env.task.last_push)
        assert fired == (step % 5 == 0), step
        if fired:
            pushes.append(env.task.last_push.copy())
            # the trunk's heading at the push is recorded with it (the spawn yaw is uniform, so they differ)
            np.testing.assert_array_equal(env.task.last_push_heading, env.task.heading())
            assert np.ptp(env.task.last_push_heading) > 1.0
    pushes = np.concatenate(pushes)
    assert np.abs(pushes).max() <= 0.6 and np.abs(pushes).max() > 0.3
    env.task.set_push(interval_s=0.0)
    assert env.task.push_steps == 0


def test_push_age_counts_policy_periods_from_each_push():
    """push_age: PUSH_AGE_NONE until the episode's first push, then one policy period (0.02 s) at the step
    after it, growing by one each step until the next; restarted by a new episode, kept across a resume."""
    env = Go1Env(num_envs=4, task=TaskConfig(push_interval_s=0.1, push_max_vel=0.6, push_jitter_s=0.0,
                                             termination="trunk"), seed=2)
    td = env.reset()
    assert (td[K.PUSH_AGE] == K.PUSH_AGE_NONE).all()
    ages = []
    for _ in range(12):
        td = env.step(td.set("action", torch.zeros(4, 12)))["next"]
        assert not td["done"].any()
        ages.append(td[K.PUSH_AGE][0, 0].item())
    # pushes after steps 5 and 10: steps 1-5 read none, step 6 reads 0.02 s ... step 10 0.1 s, step 11 0.02 s
    expected = [K.PUSH_AGE_NONE] * 5 + [0.02, 0.04, 0.06, 0.08, 0.10, 0.02, 0.04]
    np.testing.assert_allclose(ages, expected, rtol=1e-5)
    assert (td[K.PUSH_AGE] == td[K.PUSH_AGE][0]).all()
    state = env.task.state_dict()
    del state["arrays"]["push_step"], state["features"][K.PUSH_AGE]  # a checkpoint from before push_age
    env.task.load_state_dict(state)
    assert (env.task.features[K.PUSH_AGE] == K.PUSH_AGE_NONE).all()
    env.task.reset(np.arange(4))
    assert (env.task.features[K.PUSH_AGE] == K.PUSH_AGE_NONE).all()


def test_push_jitter_shifts_each_episode_by_one_draw():
    """With push_jitter_s each robot's pushes come every interval from the episode start, shifted by one
    draw in [-jitter, +jitter] per episode: different robots at different steps (so at different gait
    phases, the planner restarting at phase 0), the same robot exactly one interval apart."""
    n, interval, jitter = 32, 0.2, 0.06  # 10 steps, +-3 steps
    env = Go1Env(num_envs=n, task=TaskConfig(push_interval_s=interval, push_max_vel=0.6, push_jitter_s=jitter,
                                             termination="trunk"), seed=3)
    td = env.reset()
    fired_at = [[] for _ in range(n)]
    for step in range(1, 24):
        before = env.task.last_push.copy()
        td = env.step(td.set("action", torch.zeros(n, 12)))["next"]
        assert not td["done"].any()  # the test reads push steps from the episode start
        for i in np.flatnonzero((before != env.task.last_push).any(1)):
            fired_at[i].append(step)
    firsts = np.array([f[0] for f in fired_at])
    assert ((firsts >= 7) & (firsts <= 13)).all() and len(set(firsts)) >= 5
    assert all(f[1] - f[0] == 10 for f in fired_at)
    assert (firsts == 10 + env.task.push_offset).all()
    with pytest.raises(ValueError, match="push_jitter_s"):
        TaskConfig(push_jitter_s=-1.0).validate()


def test_a_state_saved_before_push_jitter_loads_with_no_shift():
    env = Go1Env(num_envs=4, task=TaskConfig(push_jitter_s=1.0), seed=0)
    env.reset()
    state = env.task.state_dict()
    del state["arrays"]["push_offset"]  # as in a checkpoint written before push_jitter_s
    env.task.load_state_dict(state)
    assert (env.task.push_offset == 0).all()


def test_noise_stays_within_bounds():
    cfg = TaskConfig()
    env = Go1Env(num_envs=16, task=cfg, seed=3)
    env.reset()
    task = env.task
    for _ in range(10):
        env.rand_step()
        noisy = task.observation()
        clean = TaskConfig(noise=False)
        task.cfg = clean
        exact = task.observation()
        task.cfg = cfg
        d = np.abs(noisy - exact)
        assert (d[:, 0:3] == 0).all()  # commands are not noisy
        assert d[:, 3:6].max() <= cfg.noise_ang_vel * cfg.scale_ang + 1e-12
        assert d[:, 6:9].max() <= cfg.noise_gravity + 1e-12
        assert d[:, 9:21].max() <= cfg.noise_joint_pos + 1e-12
        assert d[:, 21:33].max() <= cfg.noise_joint_vel * cfg.scale_joint_vel + 1e-12
        assert (d[:, 33:] == 0).all()  # contacts and last action are exact
    assert d[:, 3:33].max() > 0


def test_trunk_ground_contact_terminates():
    env = Go1Env(num_envs=2, seed=0)
    env.reset()
    env.backend.qpos[1, 2] = 0.06  # trunk lying on the floor
    env.backend.qpos[1, 3:7] = [0, 1, 0, 0]  # upside down
    env.backend.forward(np.array([1]))
    td = env.step(TensorDict({"action": torch.zeros(2, 12)}, batch_size=[2]))  # not a random action: it
    assert td["next", "terminated"][:, 0].tolist() == [False, True]  # can swing a leg that lifts the trunk
    assert not td["next", "truncated"].any()


def test_time_limit_truncates_not_terminates():
    env = Go1Env(num_envs=2, task=TaskConfig(episode_length_s=0.2), seed=0)
    td = _run(env, [torch.zeros(2, 12)] * 10)
    assert not td["truncated"][:, :9].any() and td["truncated"][:, 9].all()
    assert not td["terminated"].any()


def test_reward_inputs_are_physical_when_standing():
    env = Go1Env(num_envs=2, task=TaskConfig(randomize=False, spawn_yaw_range=0, spawn_joint_noise=0), seed=0)
    td = _run(env, [torch.zeros(2, 12)] * 150)[:, -1]
    assert td[K.FOOT_CONTACT].all()
    np.testing.assert_allclose(td[K.BASE_HEIGHT], 0.257, atol=0.005)
    np.testing.assert_allclose(td[K.PROJECTED_GRAVITY], [[0, 0, -1]] * 2, atol=1e-2)
    np.testing.assert_allclose(td[K.BASE_LIN_VEL], 0, atol=1e-2)
    # feet below the hips in the body frame, left feet at +y
    assert (td[K.FOOT_POS_B][..., 2] < -0.2).all()
    assert (td[K.FOOT_POS_B][:, [1, 3], 1] > 0).all() and (td[K.FOOT_POS_B][:, [0, 2], 1] < 0).all()
    assert (td[K.FOOT_COLLISIONS] == 0).all()


def test_air_time_counts_the_swing_at_touchdown():
    """Spawned 9 cm in the air: the first touchdown reports the fall's air time."""
    env = Go1Env(num_envs=1, task=TaskConfig(randomize=False, spawn_joint_noise=0, spawn_height=0.35), seed=0)
    td = _run(env, [torch.zeros(1, 12)] * 40)[0]
    first = td[K.FOOT_FIRST_CONTACT]
    step = int(torch.nonzero(first.any(-1))[0])
    dt = env.control_dt
    air = td[K.FOOT_AIR_TIME][step][first[step]]
    np.testing.assert_allclose(air, dt * step, atol=1e-6)  # airborne on steps 1..step-1 + reset
    assert (td[K.FOOT_AIR_TIME][:step] > 0).all()


def test_leg_odometry_sees_a_push_through_the_planted_feet():
    """A standing robot pushed sideways: its planted feet are dragged through the legs, so the
    leg-odometry estimate (noisy joint readings, gyro, contacts) jumps with the true trunk velocity."""
    cfg = TaskConfig(push_interval_s=1.0, push_max_vel=1.0, push_jitter_s=0.0, friction_range=(1.25, 1.25),
                     trunk_mass_range=(0.0, 0.0), vx_range=(0.0, 0.0), vy_range=(0.0, 0.0), wz_range=(0.0, 0.0))
    env = Go1Env(num_envs=16, task=cfg, seed=3)
    td = env.reset()
    est, true = [], []
    for _ in range(52):  # the push fires at the end of step 50 and shows in step 51's output
        td = env.step(td.set("action", torch.zeros(16, 12)))["next"]
        est.append(td[K.LEG_VELOCITY].clone())
        true.append(td[K.BASE_LIN_VEL].clone())
    assert (td[K.FOOT_CONTACT].sum(-1) >= 3).all()  # still standing on its feet
    standing = torch.stack(true[40:50])
    assert standing.abs().max() < 0.05 and (torch.stack(est[40:50]) - standing).abs().mean() < 0.05
    dv = torch.as_tensor(env.task.last_push, dtype=torch.float32)
    assert dv.abs().max() > 0.5
    e, t = est[51][:, :2].flatten(), true[51][:, :2].flatten()
    slope, corr = float((e * t).sum() / (t * t).sum()), float(torch.corrcoef(torch.stack([e, t]))[0, 1])
    # the planted feet also slide a little under the push, so it sees about 2/3 of it (0.65 measured)
    assert corr > 0.98 and 0.5 < slope < 1.05, (corr, slope)
    ratio = true[51][:, :2].norm(dim=-1) / dv.norm(dim=-1)  # the push is world-frame, the spawn yaw random
    assert (ratio > 0.7).all() and (ratio < 1.0).all(), ratio  # a little absorbed by the feet within a step


def _yaw(quat):
    """Heading from the rotation matrix's first column (not the task's formula)."""
    w, x, y, z = np.moveaxis(np.asarray(quat, float), -1, 0)
    return np.arctan2(2 * (w * z + x * y), w * w + x * x - y * y - z * z)


def test_heading_commands_steer_towards_the_target_heading():
    """heading_prob: w*_z = clip(gain * wrapped (target - heading)) every step for the robots that hold a heading;
    the others keep their drawn w*_z. Computed here from the trunk quaternion by hand."""
    task = TaskConfig(push_interval_s=0, randomize=False, heading_prob=0.5, heading_gain=0.8,
                      wz_range=(-0.6, 0.6))
    env = Go1Env(num_envs=16, task=task, seed=3)
    env.reset()
    t = env.task
    held = t.heading_mode.copy()
    assert 0 < held.sum() < 16
    drawn = t.commands[~held, 2].copy()
    for _ in range(5):
        td = env.step(TensorDict({"action": torch.zeros(16, 12)}, batch_size=[16]))["next"]
        error = t.heading_target - _yaw(env.backend.qpos[:, 3:7])
        error = (error + np.pi) % (2 * np.pi) - np.pi
        expected = np.clip(0.8 * error, -0.6, 0.6)
        np.testing.assert_allclose(td["commands"][held, 2].numpy(), expected[held], atol=1e-6)
        np.testing.assert_allclose(td["commands"][~held, 2].numpy(), drawn, atol=1e-6)
    assert (np.abs(expected[held]) == 0.6).any() and (np.abs(expected[held]) < 0.6).any()
    t.cfg.heading_prob = 0.0  # turned off (a recipe phase may): the next draws keep their own w*_z
    t.reset(np.arange(16))
    assert not t.heading_mode.any()
    with pytest.raises(ValueError, match="heading_prob"):
        TaskConfig(heading_prob=1.5).validate()
