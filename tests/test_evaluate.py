"""The evaluation protocols on a real (one-iteration) policy in real MuJoCo, quick durations."""

import json
import math
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf
import pytest
from hydra import compose, initialize_config_dir

import synloco.evaluate as E
from synloco.checkpoint import CheckpointError
from synloco.eval import metrics as M
from synloco.eval.metrics import PAPER_TRUNK_TABLE
from synloco.policy_io import DEFAULT_POLICY, load_policy

REPO = Path(__file__).resolve().parents[1]
CONF = str(REPO / "conf")


@pytest.fixture(scope="session")
def checkpoint(tiny_policy):
    """A one-iteration policy of the real trainer."""
    return tiny_policy("synloco")


def eval_cfg(*overrides):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        return compose("evaluate", overrides=["quick=true", *overrides])


def strict_json(path: Path):
    def reject(value):
        raise ValueError(f"non-standard JSON constant {value}")

    return json.loads(path.read_text(), parse_constant=reject)


def test_config_composes_with_the_paper_protocols():
    cfg = eval_cfg()
    assert list(cfg.protocols) == list(E.PROTOCOLS)
    assert list(cfg.speeds) == [0.25, 0.5, 0.75, 1.0]
    scenarios = E.robustness_scenarios(cfg)
    payload = scenarios["payload_11kg"]
    assert payload.vx == 0.8 and sum(p["mass"] for p in payload.model["payloads"]) == pytest.approx(11.0)
    assert scenarios["slope_up_10deg"].model["slope_deg"] == 10.0
    assert scenarios["slope_down_10deg"].model["slope_deg"] == -10.0
    assert scenarios["friction_0.3"].task == {"randomize": False}
    pushes = scenarios["training_pushes"]  # the fall rate: the training push, 20 s episodes
    assert (pushes.duration_s, pushes.task["push_interval_s"], pushes.task["push_max_vel"]) == (20.0, 15.0, 1.8)
    assert pushes.task["push_jitter_s"] == 1.0  # 15 +- 1 s: every gait phase (3 periods at 1.5 Hz)
    assert pushes.num_robots == 256  # a 5 % fall rate within 3-8.5 % (95 %)
    assert scenarios["training_pushes_phase_locked"].task["push_jitter_s"] == 0.0
    assert E.durations(cfg).fixed < E.durations(eval_cfg("quick=false")).fixed


@pytest.mark.parametrize("override, match", [("protocols=[ramp,walk]", "Unknown protocols"),
                                             ("num_robots=0", "num_robots"),
                                             ("quick_durations.discard=5.0", "discard"),
                                             ("robustness.nominal.duration_s=0.1", "nominal.duration_s"),
                                             ("robustness.pushes.num_robots=0", "pushes.num_robots"),
                                             ("scenarios=[training_push]", r"Unknown scenarios.*training_pushes")])
def test_bad_config_is_a_clear_error(override, match):
    with pytest.raises(ValueError, match=match):
        E.validate(eval_cfg(override))


def test_default_policy_is_the_shipped_one_or_a_clear_error(tmp_path):
    if DEFAULT_POLICY.is_file():
        pol = load_policy(None)
        assert pol.path == DEFAULT_POLICY and pol.cfg.name == "synloco" and pol.planner is not None
    else:
        with pytest.raises(CheckpointError, match="checkpoint=PATH"):
            E.evaluate(eval_cfg(f"out_dir={tmp_path}", "protocols=[ramp]"))
    with pytest.raises(CheckpointError, match="does not exist"):
        load_policy(tmp_path / "missing.pt")


def test_scenario_overrides_reach_the_simulator(checkpoint):
    pol = load_policy(checkpoint)
    cfg = eval_cfg()
    sc = E.robustness_scenarios(cfg)
    payload = E.make_protocol_env(pol, cfg, 1, model=sc["payload_11kg"].model).base_env
    assert payload.mj_model.body("payload0").mass[0] + payload.mj_model.body("payload1").mass[0] == \
        pytest.approx(11.0)
    slope = E.make_protocol_env(pol, cfg, 1, model=sc["slope_down_10deg"].model).base_env
    assert slope.model_cfg.ground == "slope" and slope.model_cfg.slope_deg == -10.0
    friction = E.make_protocol_env(pol, cfg, 2, model=sc["friction_0.3"].model, task=sc["friction_0.3"].task)
    friction.reset()
    geoms = friction.base_env.task.foot_geoms
    np.testing.assert_allclose(friction.base_env.mj_model.geom_friction[geoms, 0], 0.3)
    assert friction.base_env.task_cfg.randomize is False
    menagerie = E.make_protocol_env(pol, eval_cfg("contact=menagerie"), 1).base_env
    assert menagerie.model_cfg.contact == "menagerie"
    task = menagerie.task_cfg
    assert task.push_interval_s == 0.0 and task.spawn_yaw_range == 0.0 and task.termination == "non_foot"
    # the schema's own defaults too (evaluate() called from Python): every robot faces +x, up the slope
    plain = OmegaConf.structured(E.EvalConfig(checkpoint=str(checkpoint)))
    up = E.make_protocol_env(pol, plain, 4, model=sc["slope_up_10deg"].model)
    up.reset()
    np.testing.assert_allclose(up.base_env.task.heading(), 0.0, atol=1e-9)


def test_a_named_contact_preset_drops_the_training_runs_solver_options(checkpoint):
    import dataclasses

    pol = load_policy(checkpoint)
    cfg = pol.cfg.copy()
    cfg.env.model.impratio = 100.0
    cfg.env.model.noslip_iterations = 2
    pol = dataclasses.replace(pol, cfg=cfg)
    as_trained = E.make_protocol_env(pol, eval_cfg(), 1).base_env
    assert as_trained.mj_model.opt.impratio == 100.0 and as_trained.mj_model.opt.noslip_iterations == 2
    assert E._solver_options(pol, eval_cfg()) == {"impratio": 100.0, "noslip_iterations": 2}
    assert E._solver_note(E._solver_options(pol, eval_cfg())) == (
        " with impratio 100, noslip_iterations 2 (the training run's)")
    fast = E.make_protocol_env(pol, eval_cfg("contact=fast"), 1).base_env
    assert fast.mj_model.opt.impratio == 1.0 and fast.mj_model.opt.noslip_iterations == 0
    assert E._solver_options(pol, eval_cfg("contact=fast")) == {}
    scenario = E.robustness_scenarios(eval_cfg())["menagerie_contact"]
    menagerie = E.make_protocol_env(pol, eval_cfg(), 1, model=scenario.model).base_env
    assert menagerie.model_cfg.contact == "menagerie" and menagerie.model_cfg.impratio is None
    assert menagerie.mj_model.opt.noslip_iterations == 0
    kept = E.make_protocol_env(pol, eval_cfg("contact=fast"), 1, model={"impratio": 30.0}).base_env
    assert kept.mj_model.opt.impratio == 30.0


def test_rollout_records_truth_and_stops_counting_after_a_fall(checkpoint):
    pol = load_policy(checkpoint)
    cfg = eval_cfg()
    env = E.make_protocol_env(pol, cfg, 3)
    cmd = np.array([[0.25, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.0, 0.5]])
    r = E.run_rollout(pol, env, lambda k: cmd, steps=40, settle_steps=5)
    assert r.alive.shape == (40, 3) and r.foot_w.shape == (40, 3, 4, 3) and r.dt == pytest.approx(0.02)
    np.testing.assert_allclose(r.commands[:, :, :], np.broadcast_to(cmd, (40, 3, 3)), atol=1e-6)
    assert (r.alive[1:] <= r.alive[:-1]).all()  # once fallen, never counted again
    np.testing.assert_array_equal(r.survived, r.alive[-1])
    foot_z = r.foot_w[..., 2][r.alive]
    assert foot_z.min() > -0.01  # world feet above the flat ground (a sphere of 2.3 cm)
    assert np.isfinite(r.pitch).all() and np.isfinite(r.height).all()
    stats = E.trunk_stats(r)
    if r.alive.any():
        assert stats["height_mean"] == pytest.approx(r.height[r.alive].mean())
    later = r.after(0.2)
    assert later.alive.shape[0] == 30 and later.t[0] == pytest.approx(0.22)


def test_quick_ramp_and_fixed_write_report_tables_and_json(checkpoint, tmp_path):
    cfg = eval_cfg(f"checkpoint={checkpoint}", f"out_dir={tmp_path}", "protocols=[ramp,fixed]",
                   "num_robots=1", "repeats=2")
    result = E.evaluate(cfg)
    m = strict_json(tmp_path / "metrics.json")
    assert m == result["metrics"]
    assert m["ramp"]["repeats"] == 2 and 0.0 <= m["ramp"]["survival_rate"] <= 1.0
    assert set(m["fixed"]) == {"0.25", "0.5", "0.75", "1"}
    for res in m["fixed"].values():
        assert set(res) >= {"survival_rate", "trunk", "tracking", "gait"}
    table = m["trunk_table"]
    assert table["columns"] == ["varying", "0.25", "0.5", "0.75", "1.0"]
    assert table["paper"]["velocity_mean"][1] == PAPER_TRUNK_TABLE["velocity_mean"][1]
    assert table["ours"]["velocity_mean"][0] is None  # the paper reports none under a varying command
    md = (tmp_path / "trunk_states.md").read_text()
    assert "(0.233)" in md and "(0.317)" in md
    assert (tmp_path / "trunk_states.csv").read_text().startswith("trunk_state,varying_ours,varying_paper")
    report = Path(result["report"]).read_text()
    for title in ("Setup", "Trunk states", "Velocity tracking", "Gait and feet"):
        assert f"## {title}" in report
    for link in [ln.split("](")[1].rstrip(")\n") for ln in report.splitlines() if ln.startswith("![")]:
        assert (tmp_path / link).is_file()
    assert any(line.startswith("report:") for line in E.summary_lines(result))


@pytest.mark.slow
def test_every_protocol_quick(checkpoint, tmp_path):
    cfg = eval_cfg(f"checkpoint={checkpoint}", f"out_dir={tmp_path}", "num_robots=2")
    m = E.evaluate(cfg)["metrics"]
    assert set(E.PROTOCOLS) <= set(m)
    expected = set(cfg.robustness) | {f"friction_{mu:g}" for mu in cfg.friction_sweep}
    assert set(m["robustness"]) == expected
    for res in m["robustness"].values():
        assert 0.0 <= res["survival_rate"] <= 1.0
        assert res["tracking_error"] is None or math.isfinite(res["tracking_error"])
    assert set(m["joystick"]) >= {"survival_rate", "vx", "vy", "wz"}
    assert "## Robustness" in (tmp_path / "report.md").read_text()


def test_joystick_commands_drive_all_three_channels_within_their_ranges():
    t = np.linspace(0.0, 91.0, 9101)
    c = E.joystick_command(t, E.Joystick())
    assert c[0].tolist() == [0.0, 0.0, 0.0]
    assert c[:, 0].min() >= 0.0 and c[:, 0].max() == pytest.approx(1.0, abs=1e-3)
    assert c[:, 1].min() == pytest.approx(-0.5, abs=1e-3) and c[:, 1].max() == pytest.approx(0.5, abs=1e-3)
    assert c[:, 2].min() == pytest.approx(-1.0, abs=1e-3) and c[:, 2].max() == pytest.approx(1.0, abs=1e-3)
    # at t = 13/4 s: v*_y at its maximum, v*_x = (1 - cos(2 pi 3.25 / 10)) / 2, w*_z = sin(2 pi 3.25 / 7)
    assert E.joystick_command([3.25], E.Joystick())[0] == pytest.approx(
        [0.5 * (1 - np.cos(0.65 * np.pi)), 0.5, np.sin(6.5 * np.pi / 7)])
    assert not E.joystick_command(t, E.Joystick(vy_max=0.0))[:, 1].any()  # the paper's: forward and yaw


@pytest.mark.parametrize("vy_max, panels", [(0.5, 3), (0.0, 2)])
def test_the_joystick_plot_has_a_panel_per_driven_channel(tmp_path, vy_max, panels):
    """v_x, v_y and w_z against their commands; v_y only where the protocol drives it (the paper's
    joystick drives v*_x and w*_z)."""
    import matplotlib.image

    T, N, dt = 50, 2, 0.02
    t = dt * np.arange(1, T + 1)
    commands = np.repeat(E.joystick_command(t, E.Joystick(vy_max=vy_max))[:, None], N, axis=1)
    z = lambda *s: np.zeros((T, N, *s))
    r = E.Rollout(dt=dt, commands=commands, lin_vel=commands * 0.9, ang_vel=commands * 0.9, height=z(),
                  pitch=z(), roll=z(), contact=z(4).astype(bool), foot_w=z(4, 3), foot_b=z(4, 3),
                  foot_des_b=z(4, 3), specific_power=z(), phase=z(), alive=np.ones((T, N), bool),
                  survived=np.ones(N, bool))
    png = matplotlib.image.imread(E.plot_joystick(r, tmp_path / "joystick.png"))
    assert png.shape[0] == round(2.5 * panels * E.P.DPI)  # 2.5 inches a panel


def test_user_outputs_default_to_the_ignored_outputs_folder():
    assert E.default_out_dir(Path("runs/r1/checkpoint_last.pt")) == Path("outputs/eval/r1__checkpoint_last")
    assert E.default_out_dir(Path("synloco/assets/policy_synloco.pt")) == Path("outputs/eval/policy_synloco")
    assert "outputs/" in (REPO / ".gitignore").read_text().split()  # ignored by git


def test_a_new_evaluation_removes_the_files_of_the_one_before(tmp_path):
    """A rerun with fewer protocols must not leave the earlier run's plots beside its report; files the
    evaluation did not write stay, and a folder that never held an evaluation is left alone."""
    written = ["eval_config.yaml", "report.md", "metrics.json", "trunk_states.md", "trunk_states.csv",
               "velocity_tracking.png", "foot_xz_0.25.png", "contact_pattern_0.5.png", "foot_path_3d_RL_0.5.png",
               "joystick.png"]
    kept = ["notes.md", "play.gif", "figure.png"]
    for name in written + kept:
        (tmp_path / name).write_text("x")
    assert sorted(p.name for p in E.clear_previous(tmp_path)) == sorted(written)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(kept)
    (tmp_path / "foot_xz_1.png").write_text("x")  # no eval_config.yaml: not an evaluation's folder
    assert E.clear_previous(tmp_path) == [] and (tmp_path / "foot_xz_1.png").is_file()


def test_a_single_push_run_reports_falls_by_push_size(checkpoint, tmp_path, capsys):
    """Where every robot is pushed once (the training_pushes scenario), the report breaks falls down by
    the push's size, from the task's own record of each push."""
    d = E.durations(eval_cfg())
    steps = round((d.settle + d.robustness) / 0.02)
    interval = (steps // 2 + 5) * 0.02  # one push inside the run (within +-3 steps), none after it
    cfg = eval_cfg(f"checkpoint={checkpoint}", f"out_dir={tmp_path}", "protocols=[robustness]", "num_robots=6",
                   f"robustness.pushes.task.push_interval_s={interval}", "robustness.pushes.task.push_max_vel=1.8",
                   "+robustness.pushes.task.push_jitter_s=0.06",
                   "scenarios=[nominal,pushes]")
    m = E.evaluate(cfg)["metrics"]["robustness"]
    assert set(m) == {"nominal", "pushes"}  # only the scenarios asked for
    bins = m["pushes"]["falls_by_push"]
    assert [(b["lo"], b["hi"]) for b in bins] == [(0.0, 0.6), (0.6, 1.2), (1.2, 1.8), (1.8, 2.6)]
    assert sum(b["robots"] for b in bins) == 6
    falls = sum(b["robots"] * b["fall_rate"] for b in bins if b["robots"])
    assert falls == pytest.approx(6 * (1.0 - m["pushes"]["survival_rate"]))
    lo, hi = m["pushes"]["survival_ci95"]  # the 95 % interval over the 6 robots holds the rate
    assert 0.0 <= lo <= m["pushes"]["survival_rate"] <= hi <= 1.0 and hi - lo > 0.2
    directions = m["pushes"]["falls_by_push_direction"]
    assert [d["direction"] for d in directions] == ["forward", "left", "backward", "right"]
    assert sum(d["robots"] for d in directions) == 6
    assert sum(d["robots"] * d["fall_rate"] for d in directions if d["robots"]) == pytest.approx(falls)
    phases = m["pushes"]["falls_by_push_phase"]  # quarters of the gait cycle at each robot's push
    assert [(b["lo"], b["hi"]) for b in phases] == [(0.0, 0.25), (0.25, 0.5), (0.5, 0.75), (0.75, 1.0)]
    assert sum(b["robots"] for b in phases) == 6
    assert sum(b["robots"] * b["fall_rate"] for b in phases if b["robots"]) == pytest.approx(falls)
    timing = m["pushes"]["push_to_fall_s"]
    assert timing["falls"] == round(falls)
    if timing["falls"]:  # every fall comes after the push, within the run
        assert 0.0 < timing["median"] <= timing["max"] <= d.settle + d.robustness - interval + 0.06
    assert "falls_by_push" not in m["nominal"] and "falls_by_push_phase" not in m["nominal"]  # no push there
    report = (tmp_path / "report.md").read_text()
    assert "push size" in report and "push towards" in report and "planner phase at the push" in report
    assert "push to fall" in report
    # what each scenario achieved, not survival alone: speed, its fraction of the command, heading change
    for res in m.values():
        assert res["speed_ratio"] == pytest.approx(res["mean_velocity"] / res["vx_command"])
        assert 0.0 <= res["heading_change_deg"] <= res["heading_change_max_deg"]
    assert "v_x / v*_x" in report and "heading change (deg)" in report
    out = capsys.readouterr().out  # one line per protocol as it finishes, with every scenario's values
    assert "[1/1] robustness" in out and "pushes: survival" in out and "heading change" in out


def test_shipped_policy_trots_and_follows_forward_commands():
    """The default policy, 4 robots each at 0.25 and 0.75 m/s for 8 s after 1 s of settling (the last 6 s
    measured): every robot trots at about 1.5 Hz with its rear feet lifted > 2.5 cm, and it walks a little
    faster than commanded, most at the slowest command. The full report is results/shipped_policy/full/
    (8 robots, 10 s: +21 % at 0.25 m/s, +8 % at 0.75 m/s; here +21 % and +10 %)."""
    pol = load_policy(None)
    speeds = np.repeat([0.25, 0.75], 4)
    cmd = np.stack([speeds, np.zeros(8), np.zeros(8)], axis=1)
    env = E.make_protocol_env(pol, eval_cfg(), num_envs=8)
    r = E.run_rollout(pol, env, lambda k: cmd, steps=400, settle_steps=50).after(2.0)
    assert r.survived.all()
    for i, v in enumerate(speeds):
        g = E.robot_gait(r, i)
        assert g["gait"] == "trot" and g["frequency_hz"] == pytest.approx(1.5, abs=0.05), (v, g["gait"])
        assert g["clearance_rear_m"] > 0.025
    ratio = {v: r.lin_vel[:, speeds == v, 0].mean() / v for v in (0.25, 0.75)}
    assert 1.0 < ratio[0.75] < 1.15 and ratio[0.75] < ratio[0.25] < 1.3, ratio
    # the trot's joint power barely grows with speed (1.5 Hz at both), so each metre costs less at 0.75 m/s
    # (shipped policy: 2.0-2.5 at 0.25 m/s, 1.5-1.6 at 0.75 m/s)
    cot = M.cost_of_transport(r.specific_power, np.hypot(r.lin_vel[..., 0], r.lin_vel[..., 1]), r.alive)
    assert cot[speeds == 0.75].max() < cot[speeds == 0.25].min() and 0.5 < cot.min() and cot.max() < 5.0


def test_yaw_drift_by_hand():
    T_, N = 4, 3
    z = np.zeros((T_, N))
    ang = np.zeros((T_, N, 3))
    ang[:, 0, 2] = [0.1, 0.1, 0.1, 0.1]     # a steady turn left: 0.1
    ang[:, 1, 2] = [-0.2, 0.2, -0.2, 0.2]   # wobbles, no net turn: 0
    ang[:, 2, 2] = [-0.3, -0.3, 5.0, 5.0]   # turns right, then falls: only its alive samples, 0.3
    alive = np.ones((T_, N), bool)
    alive[2:, 2] = False
    r = E.Rollout(dt=0.02, commands=np.zeros((T_, N, 3)), lin_vel=np.zeros((T_, N, 3)), ang_vel=ang, height=z,
                  pitch=z, roll=z, contact=np.zeros((T_, N, 4), bool), foot_w=np.zeros((T_, N, 4, 3)),
                  foot_b=np.zeros((T_, N, 4, 3)), foot_des_b=np.zeros((T_, N, 4, 3)), specific_power=z, phase=z,
                  alive=alive,
                  survived=alive[-1])
    assert E.yaw_drift(r) == pytest.approx((0.1 + 0.0 + 0.3) / 3)
    assert math.isnan(E.yaw_drift(r.select([2]).after(0.06)))  # nothing alive after its fall


def test_the_joystick_yaw_splits_into_turning_gain_and_the_trots_wobble():
    """The shipped policy driven by the joystick for 8 s (2 robots): the cycle is its 1.5 Hz trot's (33 steps
    of 0.02 s), it turns slower than commanded (gain below 1), and its trot yaws the trunk about that
    cycle's mean at every step, so the instantaneous error exceeds the cycle-averaged one."""
    pol = load_policy(None)
    js = E.Joystick()
    env = E.make_protocol_env(pol, eval_cfg(), num_envs=2)
    r = E.run_rollout(pol, env, lambda k: np.tile(E.joystick_command([k * 0.02], js), (2, 1)), steps=400,
                      settle_steps=50)
    c = E.yaw_cycle_tracking(r)
    assert c["cycle_s"] == pytest.approx(0.66)
    assert 0.1 < c["gain"] < 1.0 and c["wobble_std"] > 0.05
    assert c["cycle_mae"] < E.channel_tracking(r, 2)["mae"]
