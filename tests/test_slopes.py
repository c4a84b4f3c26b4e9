"""Slopes per robot: the ``tilted`` floor (a plane on a mocap body) and the task's draw of each episode's tilt."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from synloco import keys as K
from synloco.envs.batched import Go1Env
from synloco.envs.go1_model import ModelConfig, build_scene, tilt_quat
from synloco.envs.task import TaskConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from slope_contacts import creep_speed, stand_height  # noqa: E402

TILTED = ModelConfig(ground="tilted")
STILL = dict(randomize=False, spawn_yaw_range=0.0, spawn_joint_noise=0.0, push_interval_s=0.0)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    return r @ v


@pytest.mark.parametrize("slope, uphill", [(10.0, 0.0), (10.0, 2.0), (25.0, -1.0)])
def test_tilt_quat_rises_by_the_slope_towards_uphill(slope, uphill):
    q = tilt_quat(np.float64(slope), np.float64(uphill))
    assert math.isclose(np.linalg.norm(q), 1.0)
    normal = _rotate(q, np.array([0.0, 0.0, 1.0]))
    u = np.array([math.cos(uphill), math.sin(uphill)])
    for xy in ([1.0, 0.0], [0.3, -2.0], list(u)):
        height = math.tan(math.radians(slope)) * (u @ np.array(xy))
        assert abs(normal @ np.array([*xy, height])) < 1e-12  # the point lies on the plane
    assert math.isclose(math.degrees(math.acos(normal[2])), slope)


def test_the_slope_ground_is_the_tilt_along_x():
    model = build_scene(ModelConfig(ground="slope", slope_deg=10.0))
    np.testing.assert_allclose(model.geom("floor").quat, tilt_quat(np.float64(10.0), np.float64(0.0)))


def test_a_robot_stands_on_its_own_slope():
    """Physics: 10 deg under every robot, each rising towards its own direction (Menagerie's contacts,
    which hold a standing robot on it). In the default pose all four feet hold, the trunk tilts with the
    floor (gravity in the body frame points downhill), and its height above the floor below it is the
    level stand's 0.257 m / cos 10 deg."""
    n = 6
    env = Go1Env(num_envs=n, model=ModelConfig(ground="tilted", contact="menagerie"),
                 task=TaskConfig(slope_prob=1.0, slope_deg_range=(10.0, 10.0), **STILL), seed=0)
    td = env.reset()
    for _ in range(150):
        td = env.step(td.set("action", torch.zeros(n, 12)))["next"]
    assert not td["done"].any()
    grad = env.task.ground_grad
    np.testing.assert_allclose(np.linalg.norm(grad, axis=1), math.tan(math.radians(10.0)))
    uphill = grad / np.linalg.norm(grad, axis=1, keepdims=True)
    assert len({round(float(a), 3) for a in np.arctan2(uphill[:, 1], uphill[:, 0])}) == n
    assert td[K.FOOT_CONTACT].all()
    assert td[K.BASE_LIN_VEL].abs().max() < 0.005
    up = -td[K.PROJECTED_GRAVITY].numpy()[:, :2]  # gravity in the body frame points downhill
    tilt = np.degrees(np.arcsin(np.linalg.norm(up, axis=1)))
    assert ((tilt > 9.5) & (tilt < 12.0)).all(), tilt  # the legs under the downhill load give a little
    assert ((up / np.linalg.norm(up, axis=1, keepdims=True) * uphill).sum(1) > 0.99).all()
    np.testing.assert_allclose(td[K.BASE_HEIGHT][:, 0], 0.257 / math.cos(math.radians(10.0)), atol=0.008)


def test_slope_prob_sets_the_share_of_tilted_floors_and_the_rest_stay_level():
    n = 200
    env = Go1Env(num_envs=n, model=TILTED, task=TaskConfig(slope_prob=0.5, slope_deg_range=(2.0, 8.0), **STILL),
                 seed=1)
    env.reset()
    slope = np.degrees(np.arctan(np.linalg.norm(env.task.ground_grad, axis=1)))
    tilted = slope > 0
    assert 0.4 < tilted.mean() < 0.6
    assert (slope[tilted] >= 2.0 - 1e-9).all() and (slope[tilted] <= 8.0 + 1e-9).all()
    quat = env.task.backend.mocap_quat[:, env.task.floor_mocap]
    np.testing.assert_array_equal(quat[~tilted], [[1.0, 0.0, 0.0, 0.0]] * int((~tilted).sum()))


def test_a_level_tilted_floor_is_the_flat_ground():
    """slope_prob = 0 on the mocap floor: the same physics as the flat ground, and no extra random draws."""
    actions = [torch.randn(4, 12, generator=torch.Generator().manual_seed(i)) * 0.5 for i in range(60)]
    runs = []
    for model in (ModelConfig(ground="flat"), TILTED):
        env = Go1Env(num_envs=4, model=model, seed=3)
        td, out = env.reset(), []
        for a in actions:
            td = env.step(td.set("action", a))["next"]
            out.append(td.clone())
        runs.append(torch.stack(out, 1))
    assert torch.equal(runs[0]["commands"], runs[1]["commands"])
    assert torch.equal(runs[0]["joint_pos"], runs[1]["joint_pos"])
    assert torch.equal(runs[0][K.BASE_HEIGHT], runs[1][K.BASE_HEIGHT])


def test_slopes_resume_exactly():
    task = TaskConfig(slope_prob=0.7, episode_length_s=0.4)  # episodes of 20 steps: floors drawn again
    a = Go1Env(num_envs=5, model=TILTED, task=task, seed=4)
    td = a.reset()
    actions = [torch.randn(5, 12, generator=torch.Generator().manual_seed(i)) * 0.3 for i in range(60)]
    for act in actions[:30]:
        td = a.step_and_maybe_reset(td.set("action", act))[1]
    b = Go1Env(num_envs=5, model=TILTED, task=task, seed=99)
    b.set_sim_state(a.get_sim_state())
    tb = td.clone()
    for act in actions[30:]:
        td = a.step_and_maybe_reset(td.set("action", act))[1]
        tb = b.step_and_maybe_reset(tb.set("action", act))[1]
    assert torch.equal(td["joint_pos"], tb["joint_pos"])
    np.testing.assert_array_equal(a.task.ground_grad, b.task.ground_grad)


def test_slopes_need_the_tilted_ground():
    with pytest.raises(ValueError, match=r"slope_prob=0.5 .*ground 'tilted'.*got ground='flat'"):
        Go1Env(num_envs=1, task=TaskConfig(slope_prob=0.5), seed=0)
    for bad in (dict(slope_prob=1.5), dict(slope_deg_range=(5.0, 2.0)), dict(slope_deg_range=(0.0, 60.0))):
        with pytest.raises(ValueError, match="slope_"):
            TaskConfig(**bad).validate()


def test_the_dm_control_task_tilts_its_floor_as_the_batch_does():
    from synloco.envs.dm_task import make_dm_env

    env = make_dm_env(task=TaskConfig(slope_prob=1.0, slope_deg_range=(10.0, 10.0)), model=TILTED)
    env.reset()
    grad = env.task._go1(env.physics).ground_grad[0]
    expected = tilt_quat(np.degrees(np.arctan(np.linalg.norm(grad))), np.arctan2(grad[1], grad[0]))
    np.testing.assert_allclose(env.physics.data.mocap_quat[0], expected, atol=1e-12)


def test_a_tilted_floor_is_the_slope_ground_and_menagerie_contacts_hold_on_it():
    """benchmarks/slope_contacts.py: a robot holding its default pose on 10 deg drifts downhill alike on the
    mocap floor and on the slope ground; Menagerie's contacts hold it."""
    assert creep_speed("fast, tilted ground") == pytest.approx(creep_speed("fast"), abs=1e-4)
    assert abs(creep_speed("menagerie")) < 0.005
    assert abs(creep_speed("fast, impratio 100")) < 0.02  # env.model.impratio over the fast preset's 1


def test_impratio_stiffens_the_feet_on_the_pyramidal_cone_only():
    """The feet's normal compliance: on the flat floor the trunk stands as high under fast as under Menagerie's
    contacts; impratio 100 on the pyramidal cone lifts it by about 1 cm (the feet sink 6 mm, not 16), on the
    elliptic cone it does not (benchmarks/slope_contacts.py)."""
    menagerie = stand_height("menagerie")
    assert stand_height("fast") == pytest.approx(menagerie, abs=0.002)
    assert stand_height("fast, impratio 100") - stand_height("fast") == pytest.approx(0.0094, abs=0.002)
    assert stand_height("fast, impratio 100, elliptic cone") == pytest.approx(menagerie, abs=0.002)


def test_impratio_overrides_the_contact_preset():
    assert build_scene(ModelConfig()).opt.impratio == 1.0
    assert build_scene(ModelConfig(impratio=100.0)).opt.impratio == 100.0
    assert build_scene(ModelConfig(contact="menagerie")).opt.impratio == 100.0
    with pytest.raises(ValueError, match="impratio"):
        build_scene(ModelConfig(impratio=0.0))


def test_noslip_iterations_hold_the_feet_without_stiffening_them():
    assert build_scene(ModelConfig(noslip_iterations=2)).opt.noslip_iterations == 2
    assert abs(creep_speed("fast, 2 no-slip iterations")) < 0.001
    assert stand_height("fast, 2 no-slip iterations") == pytest.approx(stand_height("menagerie"), abs=0.004)
    for bad in (-1, 1.5, 101):
        with pytest.raises(ValueError, match=r"noslip_iterations=.* outside its valid range \[0, 100\] \(whole"):
            build_scene(ModelConfig(noslip_iterations=bad))
