"""Evaluation metrics on synthetic trajectories with known answers (SYNLOCO Sec. V, docs/paper_readings.md Sec. 7)."""

import math

import numpy as np
import pytest

from synloco.eval import metrics as m

DT = 0.02  # policy step [s]
TROT = (0.0, 0.5, 0.5, 0.0)  # phase offsets per leg FR, FL, RR, RL [cycles]
PACE = (0.0, 0.5, 0.0, 0.5)
BOUND = (0.0, 0.0, 0.5, 0.5)


def gait(offsets, freq=1.5, duty=0.6, steps=500, dt=DT) -> np.ndarray:
    """Contacts (T, 4): a foot is in stance for the first ``duty`` of its cycle."""
    phase = (np.arange(steps)[:, None] * dt * freq + np.asarray(offsets)) % 1.0
    return phase < duty


# ---- gait ---------------------------------------------------------------------
def test_trot_frequency_and_duty_factor():
    contacts = gait(TROT, freq=1.5, duty=0.6)
    assert m.gait_frequency(contacts, DT) == pytest.approx(1.5, rel=0.02)
    np.testing.assert_allclose(m.duty_factor(contacts), 0.6, atol=0.01)


def test_frequency_robust_to_contact_chatter():
    contacts = gait(TROT, freq=1.5, duty=0.6)
    rng = np.random.default_rng(0)
    noisy = contacts ^ (rng.random(contacts.shape) < 0.03)  # single-sample flips
    assert m.gait_frequency(noisy, DT) == pytest.approx(1.5, rel=0.02)


def test_debounce_removes_short_runs_only():
    contacts = np.zeros((40, 4), bool)
    contacts[10:12] = True  # 0.04 s blip: chatter
    contacts[20:30] = True  # 0.2 s stance: kept with its edges
    clean = m.debounce_contacts(contacts, DT, min_phase_s=0.04)
    expected = np.zeros_like(contacts)
    expected[20:30] = True
    np.testing.assert_array_equal(clean, expected)


def test_standing_still_has_no_frequency():
    contacts = np.ones((100, 4), bool)
    assert math.isnan(m.gait_frequency(contacts, DT))
    relations = m.phase_relations(contacts, DT)
    assert m.classify_gait(relations) == "other"


def test_pure_trot_phase_relations():
    relations = m.phase_relations(gait(TROT, duty=0.5), DT)
    assert relations.diagonal_agreement == 1.0
    assert relations.adjacent_agreement == 0.0
    assert relations.diagonal_correlation == pytest.approx(1.0)
    assert relations.adjacent_correlation == pytest.approx(-1.0, abs=0.02)
    for a, b in m.DIAGONAL_PAIRS:
        assert relations.pairs[f"{a}-{b}"].lag_cycles == pytest.approx(0.0, abs=0.05)
    for a, b in m.ADJACENT_PAIRS:
        assert abs(relations.pairs[f"{a}-{b}"].lag_cycles) == pytest.approx(0.5, abs=0.05)
    assert m.is_trot(relations)
    assert set(relations.as_dict()) >= {"FR-RL/agreement", "diagonal_agreement", "frequency_hz"}


def test_trot_with_long_stance_is_still_trot():
    relations = m.phase_relations(gait(TROT, duty=0.6), DT)
    assert relations.diagonal_agreement == 1.0
    assert relations.adjacent_agreement == pytest.approx(0.2, abs=0.02)
    assert m.is_trot(relations)


@pytest.mark.parametrize(("offsets", "name"), [(PACE, "pace"), (BOUND, "bound")])
def test_pace_and_bound_are_not_trot(offsets, name):
    relations = m.phase_relations(gait(offsets, duty=0.5), DT)
    assert relations.diagonal_agreement == 0.0
    assert not m.is_trot(relations)
    assert m.classify_gait(relations) == name


def test_contacts_from_heights():
    heights = np.array([[0.01, 0.05, 0.029, 0.031]])
    np.testing.assert_array_equal(m.contacts_from_heights(heights), [[True, False, True, False]])


# ---- feet -------------------------------------------------------------------------
def swing_heights(contacts, peak, stance_z=0.02):
    """Foot heights: ``stance_z`` in stance, a half sine of ``peak`` over each swing."""
    z = np.full(contacts.shape, stance_z)
    for leg in range(4):
        edges = np.flatnonzero(np.diff(np.concatenate(([1], contacts[:, leg], [1])).astype(int)))
        for a, b in zip(edges[::2], edges[1::2]):  # (lift-off, touchdown) of every swing
            n = b - a
            z[a:b, leg] += peak[leg] * np.sin(np.pi * (np.arange(n) + 1) / (n + 1))
    return z


def test_clearance_of_known_swing_peak():
    contacts = np.ones((60, 4), bool)
    contacts[10:29] = False  # 19 swing samples: the 10th sits on the sine's peak
    contacts[40:59] = False
    peaks = np.array([0.07, 0.07, 0.04, 0.04])
    clearance = m.foot_clearance(swing_heights(contacts, peaks), contacts)
    np.testing.assert_allclose(clearance, peaks, atol=1e-9)
    assert m.front_rear_mean(clearance) == pytest.approx((0.07, 0.04))


def test_clearance_accepts_positions_and_ignores_cut_swings():
    contacts = gait(TROT)
    z = swing_heights(contacts, np.full(4, 0.05))
    z[:3] = 1.0  # a swing cut by the window's start must not count
    pos = np.zeros((*z.shape, 3))
    pos[..., 2] = z
    contacts[:3] = False
    np.testing.assert_allclose(m.foot_clearance(pos, contacts), 0.05, atol=0.003)
    assert np.isnan(m.foot_clearance(z, np.ones_like(contacts))).all()


def test_planned_swing_contact_counts_the_ground_steps_where_the_plan_moves_forward():
    """A planned foot path that moves back for 6 samples and forward for 4 (per 10-sample cycle): a foot lifted
    exactly in the forward part scores 0; one that stays down scores 1; one lifted one sample late, 1 in 4
    (4 of the 15 forward samples the central difference sees in 40)."""
    t = np.arange(40)
    cycle = t % 10
    x = np.where(cycle < 6, -0.02 * cycle, -0.12 + 0.03 * (cycle - 5))  # back for samples 0-5, forward 6-9
    x = np.stack([x] * 4, axis=-1)
    forward = np.zeros((40, 4), bool)
    forward[1:-1] = x[2:] > x[:-2]
    contacts = ~forward
    contacts[:, 1] = True  # FL drags through its swing
    late = np.roll(forward[:, 2], 1)  # RR lifts a sample late, and stays up a sample into its stance
    contacts[:, 2] = ~late
    share = m.planned_swing_contact(contacts, x)
    inner = forward[1:-1, 2]
    expected_rr = (~late[1:-1])[inner].mean()
    np.testing.assert_allclose(share, [0.0, 1.0, expected_rr, 0.0])
    assert expected_rr == pytest.approx(4 / 15)  # down at the first of 4 forward samples; the last sample is left out
    positions = np.zeros((40, 4, 3))
    positions[..., 0] = x
    np.testing.assert_allclose(m.planned_swing_contact(contacts, positions), share)
    assert np.isnan(m.planned_swing_contact(contacts, np.full((40, 4), np.nan))).all()  # no planner
    with pytest.raises(ValueError, match="foot_des_x must have the contacts' shape"):
        m.planned_swing_contact(contacts, x[:, :3])


def test_step_length_of_known_stride():
    speed, freq = 0.6, 1.5  # m/s, Hz: stride = speed / freq = 0.4 m
    contacts = gait(TROT, freq=freq, duty=0.6)
    t = np.arange(contacts.shape[0]) * DT
    xy = np.zeros((*contacts.shape, 2))
    for leg in range(4):
        hold = speed * t[0]
        for k in range(contacts.shape[0]):
            if not contacts[k, leg]:  # swing: move with the trunk, land ahead
                hold = speed * t[k] + 0.1
            xy[k, leg, 0] = hold
    stride = m.step_length(xy, contacts)
    np.testing.assert_allclose(stride, speed / freq, rtol=0.03)
    np.testing.assert_allclose(m.stance_slip(xy, contacts), 0.0)


def test_stance_slip_of_sliding_foot():
    contacts = np.zeros((30, 4), bool)
    contacts[5:25] = True
    xy = np.zeros((30, 4, 2))
    xy[5:25, :, 1] = np.linspace(0.0, 0.05, 20)[:, None]
    np.testing.assert_allclose(m.stance_slip(xy, contacts), 0.05)


# ---- trunk ------------------------------------------------------------------------
def test_tracking_stats_of_known_signal():
    t = np.arange(1000) * DT
    v = 0.5 + 0.1 * np.sin(2 * np.pi * t)  # whole periods: mean 0.5, std 0.1 / sqrt 2
    stats = m.tracking_stats(np.stack([v, v], axis=1), 0.6)
    assert stats["mean"] == pytest.approx(0.5)
    assert stats["std"] == pytest.approx(0.1 / math.sqrt(2))
    assert stats["mae"] == pytest.approx(0.1)
    assert stats["rmse"] == pytest.approx(math.sqrt(0.01 + 0.005))
    with pytest.raises(ValueError, match="broadcast"):
        m.tracking_stats(v, np.zeros(3))


def rotation(pitch, roll):
    """R = Ry(pitch) Rx(roll) (yaw 0)."""
    cp, sp, cr, sr = np.cos(pitch), np.sin(pitch), np.cos(roll), np.sin(roll)
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return ry @ rx


def test_heading_change_integrates_the_yaw_rate_until_the_fall():
    dt = 0.02
    rate = np.zeros((100, 3))
    rate[:, 0] = 0.5  # turning at 0.5 rad/s for 2 s
    rate[:, 1] = -0.1  # drifting right
    rate[:, 2] = 1.0  # turning, but fallen after 10 samples
    valid = np.ones((100, 3), bool)
    valid[10:, 2] = False
    np.testing.assert_allclose(m.heading_change(rate, dt, valid), [1.0, -0.2, 0.2])
    np.testing.assert_allclose(m.heading_change(rate, dt)[2], 2.0)
    with pytest.raises(ValueError, match="shape"):
        m.heading_change(rate[:, 0], dt)
    with pytest.raises(ValueError, match="valid"):
        m.heading_change(rate, dt, valid[:5])


def test_pitch_roll_from_known_rotation():
    pitch, roll = np.radians(5.0), np.radians(-3.0)
    g_body = rotation(pitch, roll).T @ np.array([0.0, 0.0, -1.0])
    p, r = m.pitch_roll_from_gravity(g_body)
    assert (p, r) == pytest.approx((pitch, roll))
    assert g_body[0] > 0  # pitch > 0 is nose down: gravity points forward in the body frame
    # the same rotation as a quaternion (w, x, y, z): q = q_y(pitch) * q_x(roll)
    qy = np.array([np.cos(pitch / 2), 0, np.sin(pitch / 2), 0])
    qx = np.array([np.cos(roll / 2), np.sin(roll / 2), 0, 0])
    w1, x1, y1, z1 = qy
    w2, x2, y2, z2 = qx
    quat = [
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ]
    assert m.pitch_roll_from_quat(quat) == pytest.approx((pitch, roll))


def test_trunk_state_stats_in_degrees():
    stats = m.trunk_state_stats(
        vel_x=np.array([0.2, 0.3]), height=np.array([0.31, 0.33]), pitch=np.radians([1.0, 3.0]), roll=np.zeros(2)
    )
    assert set(stats) == set(m.TRUNK_TABLE_ROWS)
    assert stats["velocity_mean"] == pytest.approx(0.25)
    assert stats["height_std"] == pytest.approx(0.01)
    assert stats["pitch_mean"] == pytest.approx(2.0)
    assert stats["pitch_std"] == pytest.approx(1.0)
    assert math.isnan(m.trunk_state_stats(None, [0.3], [0.0], [0.0])["velocity_mean"])


def test_trunk_table_layout_matches_paper():
    assert m.TRUNK_TABLE_COLUMNS == ("varying", 0.25, 0.5, 0.75, 1.0)
    assert list(m.PAPER_TRUNK_TABLE) == list(m.TRUNK_TABLE_ROWS)
    assert all(len(v) == 5 for v in m.PAPER_TRUNK_TABLE.values())
    assert m.PAPER_TRUNK_TABLE["velocity_mean"][4] == 0.874
    assert m.PAPER_TRUNK_TABLE["pitch_std"][3] == 7.082
    stats = m.trunk_state_stats(np.full(3, 0.48), np.full(3, 0.3), np.zeros(3), np.zeros(3))
    table = m.trunk_state_table({"0.5": stats, "varying": m.trunk_state_stats(None, [0.3], [0.0], [0.0])})
    assert list(table) == list(m.TRUNK_TABLE_ROWS)
    assert table["velocity_mean"][2] == pytest.approx(0.48)
    assert math.isnan(table["velocity_mean"][0]) and math.isnan(table["height_mean"][1])
    with pytest.raises(ValueError, match="not one of"):
        m.trunk_state_table({0.3: stats})


# ---- protocol ------------------------------------------------------------------------
def test_survival_rate():
    terminated = np.zeros((10, 4), bool)
    terminated[3, 1] = terminated[7, 1] = terminated[9, 2] = True
    assert m.survival_rate(terminated) == 0.5


def test_wilson_interval_by_hand():
    # none of 64: [0, (z^2/n) / (1 + z^2/n)] = [0, 0.060025 / 1.060025]; all of 64 its mirror
    assert m.wilson_interval(0, 64) == (0.0, pytest.approx(0.060025 / 1.060025))
    lo, hi = m.wilson_interval(64, 64)
    assert (lo, hi) == (pytest.approx(1 - 0.060025 / 1.060025), 1.0)
    # half of 100: centre 0.5, half width 1.96 sqrt(0.0025 + 3.8416 / 40000) / 1.038416
    half = 1.96 * math.sqrt(0.0025 + 3.8416 / 40000) / 1.038416
    assert m.wilson_interval(50, 100) == (pytest.approx(0.5 - half), pytest.approx(0.5 + half))
    for bad in ((5, 0), (-1, 10), (11, 10)):
        with pytest.raises(ValueError, match="0 <= successes <= n"):
            m.wilson_interval(*bad)


def test_ramp_command_profile():
    t = np.array([-1.0, 0.0, 1.0, 2.0, 2.5, 3.0, 3.5])
    np.testing.assert_allclose(m.ramp_command(t, ramp_s=2.0, hold_s=1.0, v_max=1.0), [0, 0, 0.5, 1, 1, 1, 0])


def test_mean_std_over_repeats():
    mean, std = m.mean_std_over_repeats([[0.0, 1.0], [2.0, 1.0]])
    np.testing.assert_allclose(mean, [1.0, 1.0])
    np.testing.assert_allclose(std, [1.0, 0.0])


@pytest.mark.parametrize(
    "call",
    [
        lambda: m.gait_frequency(np.ones((10, 3), bool), DT),
        lambda: m.duty_factor(np.ones((10, 4))),
        lambda: m.foot_clearance(np.zeros((9, 4)), np.ones((10, 4), bool)),
        lambda: m.step_length(np.zeros((10, 4)), np.ones((10, 4), bool)),
        lambda: m.pitch_roll_from_gravity(np.zeros((5, 2))),
        lambda: m.mean_std_over_repeats(np.zeros(5)),
        lambda: m.survival_rate(np.zeros((5, 2))),
        lambda: m.ramp_command([0.0], ramp_s=0.0),
    ],
)
def test_bad_inputs_raise_value_error(call):
    with pytest.raises(ValueError):
        call()


def test_falls_by_push_bins_by_hand():
    dv = np.array([[0.3, 0.4], [1.0, 0.0], [0.6, 0.8], [-1.2, 1.6], [0.0, -0.1]])  # sizes 0.5 1 1 2 0.1
    fell = np.array([False, True, False, True, False])
    out = m.falls_by_push(dv, fell)
    assert [b["robots"] for b in out] == [2, 2, 0, 1]
    assert [b["fall_rate"] for b in out][:2] == [0.0, 0.5] and out[3]["fall_rate"] == 1.0
    assert math.isnan(out[2]["fall_rate"])
    with pytest.raises(ValueError, match="push_dv must be"):
        m.falls_by_push(dv[:, :1], fell)


def test_falls_by_push_direction_in_the_trunk_frame_by_hand():
    # robots 0-3 face +y (heading 90 deg): +y is ahead, -x their left, +x their right
    dv = np.array([[0.0, 1.0], [-1.0, 0.2], [1.0, -0.3], [0.1, -1.0], [1.0, 0.1], [-0.5, -1.2]])
    heading = np.array([np.pi / 2] * 4 + [0.0, np.pi])  # robot 5 faces -x: -y is its left
    fell = np.array([False, True, True, False, True, True])
    out = m.falls_by_push_direction(dv, heading, fell)
    assert [b["direction"] for b in out] == ["forward", "left", "backward", "right"]
    assert [b["robots"] for b in out] == [2, 2, 1, 1]
    assert [b["fall_rate"] for b in out] == [0.5, 1.0, 0.0, 1.0]
    with pytest.raises(ValueError, match="heading and fell"):
        m.falls_by_push_direction(dv, heading[:2], fell)


def test_planner_phase_turns_clockwise_from_angle_zero():
    quarter_turns = np.array([[1.0, 0.0], [0.0, -1.0], [-1.0, 0.0], [0.0, 1.0]]) * 0.2
    np.testing.assert_allclose(m.planner_phase(quarter_turns), [0.0, 0.25, 0.5, 0.75], atol=1e-12)
    with pytest.raises(ValueError, match="state must be"):
        m.planner_phase(np.zeros(3))


def test_planner_phase_of_the_shipped_planner_grows_with_time_from_zero():
    """The planner's phase-0 state reads phase 0, and a quarter of its measured period later about 0.25:
    the oscillator turns clockwise at a nearly steady rate."""
    import torch

    from synloco.modules.checkpoint import load_network

    net = load_network()
    o = net.init_state.to(torch.float64).reshape(1, 2)
    quarter = round(net.steps_per_cycle / 4)
    assert m.planner_phase(o.numpy())[0] == pytest.approx(0.0, abs=0.5 / net.steps_per_cycle)
    for _ in range(quarter):
        o = net.step(o)
    assert m.planner_phase(o.numpy())[0] == pytest.approx(quarter / net.steps_per_cycle, abs=0.02)


def test_falls_by_push_phase_by_hand():
    phase = np.array([0.1, 0.2, 0.3, 0.6, 0.6, 0.99])
    fell = np.array([True, False, False, True, True, False])
    out = m.falls_by_push_phase(phase, fell)
    assert [(b["lo"], b["hi"]) for b in out] == [(0.0, 0.25), (0.25, 0.5), (0.5, 0.75), (0.75, 1.0)]
    assert [b["robots"] for b in out] == [2, 1, 2, 1]
    assert [b["fall_rate"] for b in out] == [0.5, 0.0, 1.0, 0.0]
    with pytest.raises(ValueError, match="phase and fell"):
        m.falls_by_push_phase(phase, fell[:2])


def test_push_to_fall_by_hand():
    alive = np.ones((6, 3), bool)
    alive[4:, 0] = False  # pushed at sample 1, down from sample 4: 3 samples = 0.06 s
    alive[1:, 2] = False  # down at sample 1, before its push at sample 3: -0.04 s
    out = m.push_to_fall_s(alive, np.array([1, 2, 3]), 0.02)
    np.testing.assert_allclose(out[[0, 2]], [0.06, -0.04])
    assert math.isnan(out[1])  # robot 1 never fell
    with pytest.raises(ValueError, match="push_row"):
        m.push_to_fall_s(alive, np.array([1, 2]), 0.02)


def test_cost_of_transport_by_hand():
    # robot 0: P/(mg) 0.5 then 1.5 m/s at 1 m/s -> 1.0; robot 1: its second sample invalid -> 0.2 / 0.5
    power = np.array([[0.5, 0.2], [1.5, 9.0]])
    speed = np.array([[1.0, 0.5], [1.0, 0.1]])
    alive = np.array([[True, True], [True, False]])
    np.testing.assert_allclose(m.cost_of_transport(power, speed, alive), [1.0, 0.4])
    assert np.isnan(m.cost_of_transport(power, speed, np.zeros((2, 2), bool))).all()
    with pytest.raises(ValueError, match=r"\(T, N\)"):
        m.cost_of_transport(power[0], speed[0])


def test_cycle_tracking_separates_the_turning_gain_from_the_gaits_wobble():
    """w = 0.5 w* + 0.02 + 0.3 sin(2 pi t / 25 steps) on a ramp command: one 25-step cycle averages the
    sine out exactly, so the line is the gain and offset, and the wobble is the sine (std 0.3 / sqrt 2)."""
    from synloco.eval.metrics import cycle_tracking

    t = np.arange(524)[:, None]  # 500 windows: 20 whole cycles of centres
    command = np.linspace(-1.0, 1.0, 524)[:, None] * np.ones((1, 3))
    velocity = 0.5 * command + 0.02 + 0.3 * np.sin(2 * np.pi * t / 25)
    out = cycle_tracking(velocity, command, window=25)
    assert out["gain"] == pytest.approx(0.5, abs=1e-9) and out["offset"] == pytest.approx(0.02, abs=1e-9)
    # the averaged error |0.5 c + 0.02 - c| = |0.02 - 0.5 c| over the averaged ramp
    ca = np.convolve(command[:, 0], np.ones(25) / 25, "valid")
    assert out["cycle_mae"] == pytest.approx(np.abs(0.02 - 0.5 * ca).mean(), abs=1e-9)
    assert out["wobble_std"] == pytest.approx(0.3 / np.sqrt(2), rel=1e-9)
    # windows that hold an invalid sample are left out; none valid gives nan
    valid = np.ones_like(velocity, bool)
    valid[:, 1:] = False
    assert cycle_tracking(velocity, command, 25, valid)["gain"] == pytest.approx(0.5, abs=1e-9)
    assert np.isnan(cycle_tracking(velocity, command, 25, np.zeros_like(valid))["gain"])
    with pytest.raises(ValueError, match="window must be at least 1"):
        cycle_tracking(velocity, command, 0)
