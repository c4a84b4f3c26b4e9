"""The contact mix: a share of the episodes under another contact preset, drawn per robot at each reset."""

import mujoco
import numpy as np
import pytest
import torch

from synloco.envs.batched import Go1Env
from synloco.envs.go1_model import CONTACT_PRESETS, ModelConfig
from synloco.envs.task import TaskConfig

STILL = dict(randomize=False, spawn_yaw_range=0.0, spawn_joint_noise=0.0, push_interval_s=0.0, noise=False)
N = 8


def _qpos_after_steps(env: Go1Env, steps: int = 60) -> np.ndarray:
    """Every robot's qpos after the same seeded actions (large enough to lift and stamp the feet)."""
    td = env.reset()
    actions = torch.as_tensor(np.random.default_rng(1).normal(0.0, 1.0, (steps, env.task.n, 12)), dtype=torch.float32)
    for a in actions:
        td = env.step(td.set("action", a))["next"]
    return env.backend.qpos.copy()


def test_a_robot_under_the_mix_steps_bit_for_bit_as_in_a_model_built_with_its_preset():
    """Physics: the presets differ in the friction cone, impratio and the feet's condim only, and the mix
    sets just those per robot: a mixed robot's trajectory is the Menagerie model's to the last bit, the
    others' the fast model's, and the two presets' trajectories differ."""
    mixed = Go1Env(num_envs=N, task=TaskConfig(mix_contact_prob=0.5, **STILL), seed=0)
    q_mix = _qpos_after_steps(mixed)
    on = mixed.task.mixed_contact
    assert on.any() and not on.all()
    q_fast = _qpos_after_steps(Go1Env(num_envs=N, task=TaskConfig(**STILL), seed=0))
    q_men = _qpos_after_steps(Go1Env(num_envs=N, model=ModelConfig(contact="menagerie"), task=TaskConfig(**STILL),
                                     seed=0))
    assert np.abs(q_fast - q_men).max() > 1e-3  # the presets walk apart, so the equalities below can fail
    np.testing.assert_array_equal(q_mix[on], q_men[on])
    np.testing.assert_array_equal(q_mix[~on], q_fast[~on])


def test_each_reset_draws_the_preset_and_turning_the_mix_off_brings_every_robot_back():
    env = Go1Env(num_envs=400, task=TaskConfig(mix_contact_prob=0.3, **STILL), seed=3)
    env.reset()
    task, batch = env.task, env.backend.batch
    share = task.mixed_contact.mean()
    assert abs(share - 0.3) < 4 * np.sqrt(0.3 * 0.7 / 400)  # binomial, 4 standard deviations
    cone, impratio, condim = (batch.expanded(f) for f in ("opt.cone", "opt.impratio", "geom_condim"))
    men, fast = CONTACT_PRESETS["menagerie"], CONTACT_PRESETS["fast"]
    on = task.mixed_contact
    assert (cone[on] == int(men["cone"])).all() and (cone[~on] == int(fast["cone"])).all()
    np.testing.assert_array_equal(impratio[on], men["impratio"])
    np.testing.assert_array_equal(condim[np.ix_(on, task.foot_geoms)], men["foot_condim"])
    np.testing.assert_array_equal(condim[np.ix_(~on, task.foot_geoms)], fast["foot_condim"])
    feet = np.zeros(env.backend.model.ngeom, bool)
    feet[task.foot_geoms] = True
    np.testing.assert_array_equal(condim[:, ~feet], env.backend.model.geom_condim[~feet][None].repeat(400, 0))

    task.cfg.mix_contact_prob = 0.0
    task.reset(np.arange(200))  # only these start new episodes
    assert not task.mixed_contact[:200].any() and (task.mixed_contact[200:] == on[200:]).all()
    cone = batch.expanded("opt.cone")
    assert (cone[:200] == int(fast["cone"])).all()


def test_without_the_mix_nothing_is_expanded():
    """A run without it shares the model's contact fields across its robots."""
    env = Go1Env(num_envs=N, task=TaskConfig(), seed=0)
    env.reset()
    assert all(env.backend.batch.expanded(f) is None for f in ("opt.cone", "opt.impratio", "geom_condim"))
    assert not env.task.mixed_contact.any()


def test_resume_keeps_each_robots_preset():
    env = Go1Env(num_envs=N, task=TaskConfig(mix_contact_prob=0.5, **STILL), seed=0)
    _qpos_after_steps(env, steps=5)
    state = env.get_sim_state()
    fresh = Go1Env(num_envs=N, task=TaskConfig(**STILL), seed=7)  # its own robots all on the fast contacts
    fresh.reset()
    fresh.set_sim_state(state)
    np.testing.assert_array_equal(fresh.task.mixed_contact, env.task.mixed_contact)
    for field in ("opt.cone", "opt.impratio", "geom_condim"):
        np.testing.assert_array_equal(fresh.backend.batch.expanded(field), env.backend.batch.expanded(field))
    a = torch.full((N, 12), 0.5)
    for e in (env, fresh):
        for _ in range(10):
            e.step(e._outputs().set("action", a))
    np.testing.assert_array_equal(fresh.backend.qpos, env.backend.qpos)


def test_an_unknown_preset_or_share_is_an_error_naming_the_choices():
    with pytest.raises(ValueError, match=r"mix_contact 'menagarie'.*\['menagerie', 'fast'\]"):
        TaskConfig(mix_contact="menagarie").validate()
    with pytest.raises(ValueError, match="mix_contact_prob"):
        TaskConfig(mix_contact_prob=1.5).validate()


def test_the_dm_control_task_sets_the_preset_on_its_physics():
    from synloco.envs.dm_task import make_dm_env

    env = make_dm_env(task=TaskConfig(mix_contact_prob=1.0, **STILL), seed=0)
    env.reset()
    model, go1 = env.physics.model, env.task.task
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and model.opt.impratio == 100.0
    assert (model.geom_condim[go1.foot_geoms] == 6).all() and go1.mixed_contact.all()
