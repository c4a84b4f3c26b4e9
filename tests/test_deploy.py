"""The sim-to-sim loop: an exported controller in plain MuJoCo reproduces the env, runs a user's MJCF."""

import json
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from torchrl.envs.utils import step_mdp

from synloco import sim2sim as S
from synloco.evaluate import PROTOCOL_TASK, act
from synloco.export import save_exported
from synloco.policy_io import DEFAULT_POLICY, load_policy, make_eval_env

REPO = Path(__file__).resolve().parents[1]
POSE = [0.0, 0.9, -1.8] * 4  # the env's spawn pose without joint noise
# the evaluation protocols' task (no command resampling, time limit, slopes or heading commands) without
# noise, randomisation, spawn noise or pushes
QUIET_TASK = {**PROTOCOL_TASK, "noise": False, "randomize": False, "spawn_joint_noise": 0.0, "push_interval_s": 0.0}
WALK = S.parse_script({"duration_s": 4.0, "events": [{"t_s": 0.0, "command": [0.0, 0.0, 0.0]},
                                                     {"t_s": 1.0, "command": [0.5, 0.0, 0.3]}]})


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    """(the shipped policy, its exported controller file)."""
    pol = load_policy(None)
    return pol, save_exported(pol, tmp_path_factory.mktemp("deploy") / "policy.pt")


def env_qpos(pol, script: S.CommandScript) -> np.ndarray:
    """(T + 1, nq) states of the env driving ``pol`` through ``script`` on the fast preset."""
    env = make_eval_env(pol, 1, model={"contact": "fast"}, task=QUIET_TASK)
    base = env.base_env
    td = env.reset()
    states = [base.backend.qpos[0].copy()]
    for k in range(int(round(script.duration_s / base.control_dt))):
        base.set_commands(script.command_at(k * base.control_dt)[None], td)
        td = env.step(act(pol, td))
        states.append(base.backend.qpos[0].copy())
        td = step_mdp(td)
    return np.stack(states)


def deploy_run(policy_file, model: str, script: S.CommandScript = WALK, timestep=None) -> S.Trajectory:
    controller, meta = S.load_controller(policy_file)
    robot = S.Robot(S.build_scene(model, timestep), meta["joints"])
    robot.spawn(0.35, POSE)
    return S.run(controller, robot, script, meta["control_dt_s"])


def test_loop_reproduces_the_env_trajectory(shipped):
    pol, policy_file = shipped
    expected = env_qpos(pol, WALK)
    traj = deploy_run(policy_file, "fast")
    assert traj.qpos.shape == expected.shape == (201, 19)
    assert np.abs(expected[-1, 0:2] - expected[0, 0:2]).max() > 1.0  # it walked: the comparison means something
    np.testing.assert_allclose(traj.qpos, expected, atol=1e-5, rtol=0)


def test_user_mjcf_with_menagerie_names_runs_on_its_own_options(shipped, menagerie_go1):
    model = S.build_scene(str(menagerie_go1))
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and model.opt.impratio == 100.0
    assert model.opt.timestep == pytest.approx(0.002) and S.substeps(model, 0.02) == 10
    traj = deploy_run(shipped[1], str(menagerie_go1))
    r = traj.rollout.after(2.0)
    assert traj.fall_time_s is None and r.alive.all()
    assert 0.35 < r.lin_vel[..., 0].mean() < 0.65  # walks at about the 0.5 m/s commanded


def test_user_mjcf_missing_a_joint_name_is_named(tmp_path, menagerie_go1):
    bad = tmp_path / "go1.xml"
    bad.write_text(menagerie_go1.read_text().replace('name="FR_calf_joint"', 'name="FR_knee"'))
    with pytest.raises(ValueError, match=r"missing \['FR_calf_joint'\], unexpected \['FR_knee'\]"):
        S.build_scene(str(bad))


def test_unknown_model_names_the_presets():
    with pytest.raises(ValueError, match=r"'menagrie' is neither a contact preset \['fast', 'menagerie'\]"):
        S.build_scene("menagrie")


def test_a_training_checkpoint_is_refused_with_the_export_command():
    with pytest.raises(ValueError, match="python -m synloco.export checkpoint="):
        S.load_controller(DEFAULT_POLICY)


def test_pd_holds_the_motor_limits_and_joint_range():
    robot = S.Robot(S.build_scene("fast"), [f"{leg}_{k}_joint" for leg in ("FR", "FL", "RR", "RL")
                                             for k in ("hip", "thigh", "calf")])
    robot.spawn(0.35, POSE)
    robot.step(np.array([5.0, 5.0, -5.0] * 4), 1)  # beyond every joint's range, far from the pose
    tau = robot.data.qfrc_applied[robot.dadr]
    np.testing.assert_allclose(np.abs(tau), [23.7, 23.7, 35.55] * 4)
    assert np.sign(tau).tolist() == [1.0, 1.0, -1.0] * 4
    assert robot.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_ACTUATION  # the MJCF's actuators off


def test_readings_are_in_the_trunk_frame():
    robot = S.Robot(S.build_scene("fast"), [f"{leg}_{k}_joint" for leg in ("FR", "FL", "RR", "RL")
                                             for k in ("hip", "thigh", "calf")])
    robot.spawn(0.35, POSE)
    d = robot.data
    d.qpos[3:7] = [np.cos(0.2), 0.0, np.sin(0.2), 0.0]  # pitched 0.4 rad nose down
    d.qvel[3:6] = [0.1, -0.2, 0.3]  # body-frame angular velocity of the free joint
    mujoco.mj_forward(robot.model, d)
    r = robot.readings()
    np.testing.assert_allclose(r["gravity"], [np.sin(0.4), 0.0, -np.cos(0.4)], atol=1e-12)
    np.testing.assert_allclose(r["ang_vel"], [0.1, -0.2, 0.3], atol=1e-12)
    assert not r["foot_contact"].any()  # spawned in the air
    d.qpos[2:7] = [0.2, 1.0, 0.0, 0.0, 0.0]  # level, feet through the floor
    mujoco.mj_forward(robot.model, d)
    assert robot.readings()["foot_contact"].all()


def test_script_pushes_the_trunk(shipped):
    script = S.parse_script({"duration_s": 2.0, "events": [{"t_s": 0.0, "command": [0.0, 0.0, 0.0]},
                                                           {"t_s": 1.5, "push": [0.0, 1.0]}]})
    r = deploy_run(shipped[1], "fast", script).rollout
    k = int(round(1.5 / r.dt))  # sample k is recorded after step k, before its push
    assert r.lin_vel[k + 1, 0, 1] - r.lin_vel[k, 0, 1] > 0.7  # body y is world y: spawned facing +x


@pytest.mark.parametrize("events,match", [
    ([{"t_s": 0.0, "command": [0.5, 0.0]}], "command must have 3 numbers"),
    ([{"t_s": 0.0, "kick": [1.0, 0.0]}], r"must have t_s and one of \['command', 'push'\]"),
    ([{"t_s": 5.0, "push": [1.0, 0.0]}], r"outside \[0, duration_s=4.0\)"),
    ([{"t_s": 1.0, "command": [0.5, 0, 0]}, {"t_s": 0.5, "command": [0, 0, 0]}], "must increase"),
])
def test_bad_scripts_name_the_event(events, match):
    with pytest.raises(ValueError, match=match):
        S.parse_script({"duration_s": 4.0, "events": events})


def test_cli_writes_the_evaluation_metrics(shipped, tmp_path):
    script = tmp_path / "walk.yaml"
    script.write_text("duration_s: 4.0\nevents:\n  - {t_s: 0.0, command: [0.0, 0.0, 0.0]}\n"
                      "  - {t_s: 1.0, command: [0.5, 0.0, 0.0]}\n")
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "synloco.deploy", f"policy={shipped[1]}", "model=menagerie",
                           f"script={script}", f"out_dir={out}", "video=false", f"hydra.run.dir={tmp_path / 'h'}"],
                          cwd=REPO, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    m = json.loads((out / "metrics.json").read_text())
    walk = m["segments"][1]
    assert m["fall_time_s"] is None and m["survival_rate"] == 1.0 and m["substeps"] == 4
    assert set(walk["tracking"]) == {"vx", "vy", "wz"} and walk["samples_s"] == pytest.approx(2.0)
    assert walk["gait"]["gait"] == "trot" and 0.4 < walk["tracking"]["vx"]["mean"] < 0.6
    assert {"height_mean", "pitch_std", "roll_std"} <= set(walk["trunk"])
    assert "| 1-4 | 0.5, 0, 0 | 0 |" in (out / "report.md").read_text()
