"""The project's MjSpec Go1 against MuJoCo Menagerie's go1.xml, and its options."""

import mujoco
import numpy as np
import pytest

from synloco.envs.go1_model import ModelConfig, PayloadConfig, build_scene, load_user_spec
from synloco.keys import JOINT_NAMES, LEG_NAMES


@pytest.fixture(scope="module")
def ours():
    return build_scene(ModelConfig(contact="menagerie"))


@pytest.fixture(scope="module")
def menagerie(menagerie_go1):
    return load_user_spec(menagerie_go1).compile()


def _ids(model, objtype, names):
    return [mujoco.mj_name2id(model, objtype, n) for n in names]


BODIES = ["trunk"] + [f"{leg}_{p}" for leg in LEG_NAMES for p in ("hip", "thigh", "calf")]


def test_bodies_match_menagerie(ours, menagerie):
    a, b = _ids(ours, mujoco.mjtObj.mjOBJ_BODY, BODIES), _ids(menagerie, mujoco.mjtObj.mjOBJ_BODY, BODIES)
    for field in ("body_mass", "body_inertia", "body_ipos", "body_pos", "body_quat"):
        np.testing.assert_allclose(getattr(ours, field)[a], getattr(menagerie, field)[b], atol=1e-6, err_msg=field)
    # principal frames: compare the inertia tensors (a quaternion and its negative agree)
    for i, j in zip(a, b):
        ra, rb = np.zeros(9), np.zeros(9)
        mujoco.mju_quat2Mat(ra, ours.body_iquat[i])
        mujoco.mju_quat2Mat(rb, menagerie.body_iquat[j])
        ia = ra.reshape(3, 3) @ np.diag(ours.body_inertia[i]) @ ra.reshape(3, 3).T
        ib = rb.reshape(3, 3) @ np.diag(menagerie.body_inertia[j]) @ rb.reshape(3, 3).T
        np.testing.assert_allclose(ia, ib, atol=1e-9)
    assert ours.body_mass[1:].sum() == pytest.approx(12.743448, abs=1e-6)


def test_joints_match_menagerie(ours, menagerie):
    a, b = _ids(ours, mujoco.mjtObj.mjOBJ_JOINT, JOINT_NAMES), _ids(menagerie, mujoco.mjtObj.mjOBJ_JOINT, JOINT_NAMES)
    np.testing.assert_allclose(ours.jnt_axis[a], menagerie.jnt_axis[b], atol=1e-6)
    np.testing.assert_allclose(ours.jnt_range[a], menagerie.jnt_range[b], atol=1e-6)
    da, db = ours.jnt_dofadr[a], menagerie.jnt_dofadr[b]
    for field in ("dof_damping", "dof_armature", "dof_frictionloss"):
        np.testing.assert_allclose(getattr(ours, field)[da], getattr(menagerie, field)[db], atol=1e-6, err_msg=field)


def test_foot_positions_match_menagerie(ours, menagerie):
    rng = np.random.default_rng(0)
    da, db = mujoco.MjData(ours), mujoco.MjData(menagerie)
    ja = [ours.jnt_qposadr[i] for i in _ids(ours, mujoco.mjtObj.mjOBJ_JOINT, JOINT_NAMES)]
    jb = [menagerie.jnt_qposadr[i] for i in _ids(menagerie, mujoco.mjtObj.mjOBJ_JOINT, JOINT_NAMES)]
    lo, hi = ours.jnt_range[1:, 0], ours.jnt_range[1:, 1]
    sa, sb = _ids(ours, mujoco.mjtObj.mjOBJ_SITE, LEG_NAMES), _ids(menagerie, mujoco.mjtObj.mjOBJ_SITE, LEG_NAMES)
    for _ in range(100):
        q = rng.uniform(lo, hi)
        root = np.concatenate([rng.normal(size=3), rng.normal(size=4)])
        root[3:] /= np.linalg.norm(root[3:])
        for m, d, j in ((ours, da, ja), (menagerie, db, jb)):
            d.qpos[:7] = root
            d.qpos[j] = q
            mujoco.mj_kinematics(m, d)
        np.testing.assert_allclose(da.site_xpos[sa], db.site_xpos[sb], atol=1e-6)


def test_actuators_are_the_papers_pd(ours):
    assert ours.nu == 12 and ours.opt.timestep == 0.005
    np.testing.assert_allclose(ours.actuator_gainprm[:, 0], 75.0)  # Kp [N m / rad]
    np.testing.assert_allclose(ours.actuator_biasprm[:, 1:3], np.tile([-75.0, -1.5], (12, 1)))  # -Kp, -Kd
    np.testing.assert_allclose(np.abs(ours.actuator_forcerange[:, 1]), [23.7, 23.7, 35.55] * 4)


def _stand(model, seconds):
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, 0)
    heights, upright = [], []
    for _ in range(int(seconds / model.opt.timestep)):
        mujoco.mj_step(model, d)
        heights.append(d.qpos[2])
        upright.append(1 - 2 * (d.qpos[4] ** 2 + d.qpos[5] ** 2))  # trunk z-axis . world z
    return np.array(heights), np.array(upright)


@pytest.mark.parametrize("contact", ["fast", "menagerie"])
def test_robot_stands_under_pd_hold(contact):
    """Settles within 2 s and stays upright for 10 s (Menagerie: about 0.257 m)."""
    model = build_scene(ModelConfig(contact=contact))
    h, up = _stand(model, 12.0)
    settled = h[int(2.0 / 0.005):]
    assert abs(settled.mean() - 0.257) < 0.005, settled.mean()
    assert settled.max() - settled.min() < 0.003
    assert up.min() > 0.99


def test_contact_presets():
    fast, men = build_scene(ModelConfig(contact="fast")), build_scene(ModelConfig(contact="menagerie"))
    foot = fast.geom("FR").id
    assert fast.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL and fast.opt.impratio == 1 and fast.geom_condim[foot] == 3
    assert men.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and men.opt.impratio == 100 and men.geom_condim[foot] == 6


def test_mass_friction_payload_and_grounds():
    base = build_scene(ModelConfig())
    cfg = ModelConfig(added_trunk_mass=0.7, foot_friction=1.1,
                      payloads=(PayloadConfig(4.5, (0, 0, -0.07)), PayloadConfig(6.5, (0, 0, 0.07))))
    m = build_scene(cfg)
    assert m.body("trunk").mass[0] == pytest.approx(5.204 + 0.7)
    assert m.body_subtreemass[1] == pytest.approx(base.body_subtreemass[1] + 0.7 + 11.0)
    assert m.geom_friction[m.geom("RL").id, 0] == pytest.approx(1.1)
    slope = build_scene(ModelConfig(ground="slope", slope_deg=10.0))
    d = mujoco.MjData(slope)
    mujoco.mj_forward(slope, d)
    normal = d.geom_xmat[slope.geom("floor").id].reshape(3, 3)[:, 2]
    assert np.degrees(np.arccos(normal[2])) == pytest.approx(10.0, abs=1e-6)
    assert normal[0] < 0  # the plane rises along +x
    soft = build_scene(ModelConfig(ground="soft"))
    np.testing.assert_allclose(soft.geom_solref[soft.geom("floor").id], [0.05, 0.6])


@pytest.mark.parametrize("pos", [(0.0, 0.0, -0.07), (0.0, 0.0, 0.07), (0.07, 0.0, 0.05), (-0.1, 0.03, 0.0)])
def test_payload_centre_of_mass_is_at_its_stated_offset(pos):
    m = build_scene(ModelConfig(payloads=(PayloadConfig(4.5, pos),)))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qpos[3:7] = [np.cos(0.3), 0.0, np.sin(0.3), 0.0]  # trunk pitched: the offset is in the trunk frame
    mujoco.mj_forward(m, d)
    trunk, payload = m.body("trunk").id, m.body("payload0").id
    offset = d.xmat[trunk].reshape(3, 3).T @ (d.xipos[payload] - d.xpos[trunk])
    np.testing.assert_allclose(offset, pos, atol=1e-9)


@pytest.mark.parametrize("field,value,valid", [
    ("contact", "elliptic", "fast"), ("ground", "stairs", "slope")])
def test_bad_options_name_value_and_choices(field, value, valid):
    with pytest.raises(ValueError, match=rf"{value!r}.*{valid}"):
        build_scene(ModelConfig(**{field: value}))


def test_user_mjcf_with_wrong_joint_name(tmp_path, menagerie_go1):
    bad = tmp_path / "go1_bad.xml"
    bad.write_text(menagerie_go1.read_text().replace('name="FR_hip_joint"', 'name="FR_abduction"')
                   .replace('joint="FR_hip_joint"', 'joint="FR_abduction"'))
    with pytest.raises(ValueError, match=r"FR_hip_joint.*FR_abduction|FR_abduction.*FR_hip_joint"):
        build_scene(ModelConfig(mjcf_path=str(bad)))


def test_user_mjcf_builds_the_same_scene(menagerie_go1):
    user = build_scene(ModelConfig(mjcf_path=str(menagerie_go1)))
    assert user.nu == 12 and user.opt.timestep == 0.005
    np.testing.assert_allclose(user.actuator_gainprm[:, 0], 75.0)
    h, up = _stand(user, 3.0)
    assert abs(h[-200:].mean() - 0.257) < 0.005
