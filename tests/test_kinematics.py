"""Go1 forward / inverse kinematics in torch vs MuJoCo (SYNLOCO Sec. III-B)."""

import importlib.util
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest
import torch

from synloco.keys import JOINT_NAMES, LEG_NAMES
from synloco.modules import kinematics
from synloco.motion.data import data_dir

MENAGERIE_XML = data_dir() / "unitree_go1" / "go1.xml"


def _menagerie_without_meshes() -> mujoco.MjModel:
    """Menagerie's go1.xml with the (absent, visual-only) mesh assets and mesh geoms removed."""
    root = ET.parse(MENAGERIE_XML).getroot()
    for asset in root.iter("asset"):
        for mesh in asset.findall("mesh"):
            asset.remove(mesh)
    for parent in root.iter():
        for geom in parent.findall("geom"):
            if geom.get("class") == "visual" or geom.get("mesh"):
                parent.remove(geom)
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


def _random_joints(n: int, seed: int = 0) -> torch.Tensor:
    lower, upper = kinematics.joint_limits(torch.float64)
    u = torch.rand(n, 12, generator=torch.Generator().manual_seed(seed), dtype=torch.float64)
    return lower + u * (upper - lower)


def _mujoco_feet_in_trunk(model: mujoco.MjModel, joints: np.ndarray, seed: int = 1) -> np.ndarray:
    """Foot sites in the trunk frame after mj_kinematics, with the trunk at a random pose."""
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(model)
    free = next(j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE)
    trunk = model.jnt_bodyid[free]
    adr = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)] for name in JOINT_NAMES]
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, leg) for leg in LEG_NAMES]
    out = np.empty((len(joints), 4, 3))
    for k, q in enumerate(joints):
        quat = rng.normal(size=4)
        data.qpos[model.jnt_qposadr[free]:model.jnt_qposadr[free] + 7] = np.concatenate((rng.normal(size=3), quat / np.linalg.norm(quat)))
        data.qpos[adr] = q
        mujoco.mj_kinematics(model, data)
        rot = data.xmat[trunk].reshape(3, 3)
        out[k] = (data.site_xpos[sites] - data.xpos[trunk]) @ rot
    return out


@pytest.mark.skipif(not MENAGERIE_XML.is_file(), reason=f"reference model {MENAGERIE_XML} absent (set SYNLOCO_DATA)")
def test_forward_kinematics_matches_menagerie_mujoco():
    joints = _random_joints(100)
    expected = _mujoco_feet_in_trunk(_menagerie_without_meshes(), joints.numpy())
    np.testing.assert_allclose(kinematics.foot_positions(joints).numpy(), expected, rtol=0, atol=1e-6)


def _project_model():
    if importlib.util.find_spec("synloco.envs.go1_model") is None:
        pytest.skip("synloco.envs.go1_model not available")
    from synloco.envs.go1_model import build_scene

    return build_scene()


def test_forward_kinematics_matches_project_go1_model():
    joints = _random_joints(100, seed=2)
    expected = _mujoco_feet_in_trunk(_project_model(), joints.numpy())
    np.testing.assert_allclose(kinematics.foot_positions(joints).numpy(), expected, rtol=0, atol=1e-6)
    # the numpy path (the env's per-step foot-end target) against the same MuJoCo sites
    np.testing.assert_allclose(kinematics.foot_positions(joints.double().numpy()), expected, rtol=0, atol=1e-6)


def test_home_pose_feet():
    feet = kinematics.foot_positions(torch.tensor(kinematics.HOME_POSE, dtype=torch.float64))
    height = -2 * 0.213 * np.cos(0.9)  # thigh at 0.9, calf at 0.9 - 1.8 = -0.9 from vertical
    np.testing.assert_allclose(feet[:, 2], height, atol=1e-12)
    np.testing.assert_allclose(feet[:, 0], [0.1881, 0.1881, -0.1881, -0.1881], atol=1e-12)
    np.testing.assert_allclose(feet[:, 1], [-0.12675, 0.12675, -0.12675, 0.12675], atol=1e-12)


def test_inverse_kinematics_round_trip():
    lower, upper = kinematics.joint_limits(torch.float64)
    u = torch.rand(500, 12, generator=torch.Generator().manual_seed(3), dtype=torch.float64)
    box = torch.tensor([0.6, 1.2, 0.7] * 4, dtype=torch.float64)
    centre = torch.tensor([0.0, 0.8, -1.6] * 4, dtype=torch.float64)
    joints = centre + (2 * u - 1) * box  # standing-like poses, foot below the thigh joint
    assert ((joints > lower) & (joints < upper)).all()
    recovered = kinematics.inverse_kinematics(kinematics.foot_positions(joints))
    torch.testing.assert_close(recovered, joints, rtol=0, atol=1e-9)
    with pytest.raises(ValueError, match="out of the leg's reach"):
        kinematics.inverse_kinematics(torch.tensor([[0.19, -0.13, -0.5]] * 4))


def test_forward_kinematics_is_differentiable_and_batched():
    joints = _random_joints(3, seed=4).reshape(3, 1, 12).requires_grad_(True)
    assert kinematics.foot_positions(joints).shape == (3, 1, 4, 3)
    assert torch.autograd.gradcheck(kinematics.foot_positions, (joints,))


def test_leg_odometry_recovers_the_trunk_motion_of_planted_feet():
    """Feet fixed in the world while the trunk translates at v and yaws at w: each stance foot's
    -(J qd + w x p) is v; feet in the air are ignored, and with none down the estimate is 0."""
    import math

    from synloco.modules.kinematics import HOME_POSE, foot_positions, inverse_kinematics, leg_odometry

    torch.set_default_dtype(torch.float64)
    try:
        p0 = foot_positions(torch.tensor(HOME_POSE))
        v, wz, h = torch.tensor([0.6, -0.2, 0.1]), 0.5, 1.0e-5

        def feet(t):  # world-fixed feet seen from a trunk at v t, yawed by wz t
            c, s = math.cos(wz * t), math.sin(wz * t)
            rot_t = torch.tensor([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])  # R(wz t)^T
            return (p0 - v * t) @ rot_t.T  # trunk motion expressed at t = 0

        q = inverse_kinematics(feet(0.0))
        qd = (inverse_kinematics(feet(h)) - inverse_kinematics(feet(-h))) / (2 * h)
        w = torch.tensor([0.0, 0.0, wz])
        all_down = torch.ones(4, dtype=torch.bool)
        torch.testing.assert_close(leg_odometry(q, qd, w, all_down), v, atol=1e-6, rtol=0)
        np.testing.assert_allclose(leg_odometry(q.numpy(), qd.numpy(), w.numpy(), all_down.numpy()), v.numpy(),
                                   atol=1e-6)
        swinging = qd.clone()
        swinging[3:6] += torch.tensor([0.3, 5.0, -4.0])  # FL swings freely
        two_down = torch.tensor([True, False, True, False])
        torch.testing.assert_close(leg_odometry(q, swinging, w, two_down), v, atol=1e-6, rtol=0)
        assert leg_odometry(q, swinging, w, torch.zeros(4, dtype=torch.bool)).abs().max() == 0
    finally:
        torch.set_default_dtype(torch.float32)
