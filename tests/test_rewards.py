"""Reward terms (SYNLOCO Table I): hand-computed values, composition, registry, specs, configs."""

import doctest
import importlib
import math
import re
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate
from tensordict import TensorDict
from torchrl.collectors import Collector
from torchrl.envs import Compose, ExcludeTransform, StepCounter, TransformedEnv
from torchrl.envs.utils import check_env_specs

import synloco.rewards as R
from synloco import keys
from synloco.rewards import functional as F
from synloco.rewards.testing import KeyContractEnv

REPO = Path(__file__).resolve().parents[1]
REWARD_CONFIGS = sorted(p.stem for p in (REPO / "conf" / "reward").glob("*.yaml"))


def data(**values) -> TensorDict:
    """A one-robot TensorDict of the given keys (each value a list for a batch of 1)."""
    return TensorDict({k: torch.as_tensor([v]) for k, v in values.items()}, batch_size=[1])


def term_value(term: R.RewardTerm, td: TensorDict) -> float:
    out = term(td)[keys.REWARD_TERMS, term.name]
    assert out.shape == (1, 1) and out.dtype == torch.float32
    return out.item()


@pytest.fixture
def restore_registry():
    saved = dict(R.TERM_REGISTRY)
    yield
    R.TERM_REGISTRY.clear()
    R.TERM_REGISTRY.update(saved)


# ---- each term, by hand ----------------------------------------------------


def test_tracking_lin_vel():
    term = R.TrackingLinVel()
    # error (0.5, 0.0), v_z ignored: exp(-0.25 / 0.25)
    td = data(commands=[1.0, 0.0, 0.7], base_lin_vel=[0.5, 0.0, 0.3])
    assert term_value(term, td) == pytest.approx(math.exp(-1.0))
    # zero command, standing still: perfect tracking
    assert term_value(term, data(commands=[0.0] * 3, base_lin_vel=[0.0] * 3)) == pytest.approx(1.0)
    # error (0.3, 0.4), sigma 0.5: exp(-0.25 / 0.5)
    td = data(commands=[0.3, 0.4, 0.0], base_lin_vel=[0.0, 0.0, 0.0])
    assert term_value(R.TrackingLinVel(tracking_sigma=0.5), td) == pytest.approx(math.exp(-0.5))


def test_tracking_ang_vel():
    td = data(commands=[1.0, 1.0, 0.5], base_ang_vel=[3.0, -2.0, 0.0])  # roll/pitch ignored
    assert term_value(R.TrackingAngVel(), td) == pytest.approx(math.exp(-1.0))


def test_the_yaw_kernel_can_keep_its_own_sigma_when_the_linear_one_sharpens():
    """make_reward_transform hands tracking_sigma to both tracking terms and tracking_ang_sigma to the yaw
    term alone: with 0.1 and 0.25, a 0.5 m/s forward error scores exp(-2.5) and a 0.5 rad/s yaw error exp(-1)."""
    from synloco.rewards import make_reward_transform

    rewards = make_reward_transform({"tracking_lin_vel": 1.0, "tracking_ang_vel": 1.0}, tracking_sigma=0.1,
                                    tracking_ang_sigma=0.25)
    lin, ang = rewards.terms["tracking_lin_vel"], rewards.terms["tracking_ang_vel"]
    td = data(commands=[1.0, 0.0, 0.5], base_lin_vel=[0.5, 0.0, 0.0], base_ang_vel=[0.0, 0.0, 0.0])
    assert term_value(lin, td) == pytest.approx(math.exp(-2.5))
    assert term_value(ang, td) == pytest.approx(math.exp(-1.0))
    assert term_value(R.TrackingAngVel(tracking_sigma=0.1), td) == pytest.approx(math.exp(-2.5))
    with pytest.raises(ValueError, match="tracking_ang_sigma must be > 0"):
        R.TrackingAngVel(tracking_ang_sigma=0.0)


def test_lin_vel_z_and_ang_vel_xy():
    assert term_value(R.LinVelZ(), data(base_lin_vel=[1.0, 2.0, 3.0])) == pytest.approx(9.0)
    assert term_value(R.AngVelXY(), data(base_ang_vel=[1.0, 2.0, 3.0])) == pytest.approx(5.0)


def test_orientation():
    assert term_value(R.Orientation(), data(projected_gravity=[0.0, 0.0, -1.0])) == 0.0
    assert term_value(R.Orientation(), data(projected_gravity=[0.6, 0.0, -0.8])) == pytest.approx(0.36)


def test_base_height():
    term = R.BaseHeight(base_height_target=0.27)
    assert term_value(term, data(base_height=[0.27])) == pytest.approx(0.0, abs=1e-7)
    # 3 cm too high: 1 - exp(-9e-4 / 8.1e-4)
    expected = 1.0 - math.exp(-9e-4 / 8.1e-4)
    assert term_value(term, data(base_height=[0.30])) == pytest.approx(expected, rel=1e-5)
    assert term_value(term, data(base_height=[0.24])) == pytest.approx(expected, rel=1e-5)


def test_joint_acc_and_action_rate():
    assert term_value(R.JointAcc(), data(joint_acc=[10.0] * 12)) == pytest.approx(1200.0)
    td = data(last_action=[1.0] * 12, prev_action=[0.0] * 12)
    assert term_value(R.ActionRate(), td) == pytest.approx(12.0)
    td = data(last_action=[0.3] * 12, prev_action=[0.3] * 12)
    assert term_value(R.ActionRate(), td) == 0.0


def test_self_collision_counts():
    td = TensorDict({keys.FOOT_COLLISIONS: torch.tensor([[0], [1], [3]])}, batch_size=[3])
    out = R.SelfCollision()(td)[keys.REWARD_TERMS, "self_collision"]
    assert out.dtype == torch.float32
    assert out.squeeze(-1).tolist() == [0.0, 1.0, 3.0]


def air(air_time, first_contact, commands=(1.0, 0.0, 0.0)):
    return data(foot_air_time=air_time, foot_first_contact=first_contact, commands=list(commands))


def test_feet_air_time_at_touchdown():
    term = R.FeetAirTime()
    # first touchdown after a known 0.7 s swing: 0.7 - 0.5
    assert term_value(term, air([0.7, 0.0, 0.0, 0.0], [True, False, False, False])) == pytest.approx(0.2)
    # two touchdowns: (0.3 - 0.5) + (0.8 - 0.5); the airborne feet count nothing yet
    td = air([0.3, 0.8, 0.9, 0.0], [True, True, False, False])
    assert term_value(term, td) == pytest.approx(0.1)


def test_feet_air_time_no_touchdown_is_zero():
    assert term_value(R.FeetAirTime(), air([0.9] * 4, [False] * 4)) == 0.0


def test_feet_air_time_command_gate():
    touchdown = ([0.7, 0.0, 0.0, 0.0], [True, False, False, False])
    gated = R.FeetAirTime()  # legged_gym gate: ||v*_xy|| > 0.1 m/s
    assert term_value(gated, air(*touchdown, commands=(0.0, 0.0, 1.0))) == 0.0  # zero (turn-only) command
    assert term_value(gated, air(*touchdown, commands=(0.1, 0.0, 0.0))) == 0.0  # boundary: strict >
    assert term_value(gated, air(*touchdown, commands=(0.08, 0.08, 0.0))) == pytest.approx(0.2)
    ungated = R.FeetAirTime(air_time_min_command=None)  # the paper's formula literally
    assert keys.COMMANDS not in ungated.in_keys
    assert term_value(ungated, air(*touchdown, commands=(0.0, 0.0, 0.0))) == pytest.approx(0.2)


def test_foot_position():
    feet = [[0.2, -0.1, -0.3], [0.2, 0.1, -0.3], [-0.2, -0.1, -0.3], [-0.2, 0.1, -0.3]]
    assert term_value(R.FootPosition(), data(foot_pos_b=feet, foot_pos_des_b=feet)) == pytest.approx(4.0)
    desired = [list(p) for p in feet]
    desired[0][0] += math.sqrt(0.02)  # one foot off by sqrt(sigma) [m]
    td = data(foot_pos_b=feet, foot_pos_des_b=desired)
    assert term_value(R.FootPosition(), td) == pytest.approx(3.0 + math.exp(-1.0))


def test_foot_position_stride_scaled_by_command():
    hip_x = [0.1881, 0.1881, -0.1881, -0.1881]  # Go1 hip x [m]
    desired = [[hx + 0.1, 0.0, -0.25] for hx in hip_x]  # each foot 10 cm ahead of its hip
    term = R.FootPosition(foot_position_stride_speed=1.0)
    assert keys.COMMANDS in term.in_keys and keys.COMMANDS not in R.FootPosition().in_keys
    # at half the stride speed the target is 5 cm ahead of the hip; height and lateral kept
    halfway = [[hx + 0.05, 0.0, -0.25] for hx in hip_x]
    td = data(foot_pos_b=halfway, foot_pos_des_b=desired, commands=(0.5, 0.3, 0.2))
    assert term_value(term, td) == pytest.approx(4.0, abs=1e-5)
    assert term_value(R.FootPosition(), td) == pytest.approx(4 * math.exp(-0.05**2 / 0.02), abs=1e-5)
    # backward command: the stride mirrors about the hip
    mirrored = [[hx - 0.1, 0.0, -0.25] for hx in hip_x]
    td = data(foot_pos_b=mirrored, foot_pos_des_b=desired, commands=(-1.0, 0.0, 0.0))
    assert term_value(term, td) == pytest.approx(4.0, abs=1e-5)
    # zero command: every target on its hip's x
    td = data(foot_pos_b=[[hx, 0.0, -0.25] for hx in hip_x], foot_pos_des_b=desired, commands=(0.0, 0.0, 1.0))
    assert term_value(term, td) == pytest.approx(4.0, abs=1e-5)
    with pytest.raises(ValueError, match="foot_position_stride_speed"):
        R.FootPosition(foot_position_stride_speed=0.0)


def test_foot_position_twist_stride_by_hand():
    """Turning at w*_z = 1 rad/s on the spot: a foot at (x, y) strides as if the trunk moved at (-y, x)."""
    hip_x = [0.1881, 0.1881, -0.1881, -0.1881]
    side = [-0.127, 0.127, -0.127, 0.127]  # FR, FL, RR, RL lateral [m]
    desired = [[hx + 0.1, y, -0.25] for hx, y in zip(hip_x, side)]  # 10 cm ahead of the hip: stride s = 0.1
    twist = R.FootPosition(foot_position_stride_speed=1.0, foot_position_stride="twist")
    turning = [[hx + 0.1 * -y, y + 0.1 * hx, -0.25] for hx, y in zip(hip_x, side)]
    td = data(foot_pos_b=turning, foot_pos_des_b=desired, commands=(0.0, 0.0, 1.0))
    assert term_value(twist, td) == pytest.approx(4.0, abs=1e-5)
    # the right feet 1.27 cm ahead of their hips, the left ones behind; front feet 1.9 cm left, rear right
    assert turning[0][0] - hip_x[0] == pytest.approx(0.0127) and turning[1][0] - hip_x[1] == pytest.approx(-0.0127)
    assert turning[0][1] - side[0] == pytest.approx(0.01881) and turning[2][1] - side[2] == pytest.approx(-0.01881)
    # sideways at 0.5 m/s: every foot strides half its planned stride to the left, none forward
    sideways = [[hx, y + 0.05, -0.25] for hx, y in zip(hip_x, side)]
    td = data(foot_pos_b=sideways, foot_pos_des_b=desired, commands=(0.0, 0.5, 0.0))
    assert term_value(twist, td) == pytest.approx(4.0, abs=1e-5)
    # straight ahead it is the forward stride
    forward = R.FootPosition(foot_position_stride_speed=1.0)
    td = data(foot_pos_b=turning, foot_pos_des_b=desired, commands=(0.7, 0.0, 0.0))
    assert term_value(twist, td) == pytest.approx(term_value(forward, td), abs=1e-6)
    with pytest.raises(ValueError, match="foot_position_stride='turn'.*'forward', 'twist'"):
        R.FootPosition(foot_position_stride_speed=1.0, foot_position_stride="turn")


def test_foot_position_stride_feedback_plans_the_stride_for_the_trunks_speed_by_hand():
    """Commanded 0.5 m/s, moving at 1.0 m/s (pushed): at feedback 1 the target stride is 1.0 m/s's, at 0.5
    it is 0.75 m/s's, at 0 the command's; the lateral and yaw errors move the targets the same way."""
    hip_x = [0.1881, 0.1881, -0.1881, -0.1881]
    side = [-0.127, 0.127, -0.127, 0.127]
    desired = [[hx + 0.1, y, -0.25] for hx, y in zip(hip_x, side)]  # planned stride s = 0.1 at 1 m/s

    def at(speed):  # the feet where a stride planned for (speed, 0, 0) puts them
        return [[hx + 0.1 * speed, y, -0.25] for hx, y in zip(hip_x, side)]

    def term(feedback):
        return R.FootPosition(foot_position_stride_speed=1.0, foot_position_stride="twist",
                              foot_position_stride_feedback=feedback)

    for feedback, speed in [(1.0, 1.0), (0.5, 0.75), (0.0, 0.5)]:
        td = data(foot_pos_b=at(speed), foot_pos_des_b=desired, commands=(0.5, 0.0, 0.0),
                  base_lin_vel=(1.0, 0.0, 0.0), base_ang_vel=(0.0, 0.0, 0.0))
        assert term_value(term(feedback), td) == pytest.approx(4.0, abs=1e-5), feedback
    # a foot 5 cm off the command's target scores exp(-0.05^2 / sigma) of it at feedback 1
    td = data(foot_pos_b=at(0.5), foot_pos_des_b=desired, commands=(0.5, 0.0, 0.0),
              base_lin_vel=(1.0, 0.0, 0.0), base_ang_vel=(0.0, 0.0, 0.0))
    assert term_value(term(1.0), td) == pytest.approx(4 * math.exp(-0.05**2 / 0.02), abs=1e-5)
    # measured twist (0, 0, 1 rad/s) against a zero command at feedback 1: the turning targets
    turning = [[hx + 0.1 * -y, y + 0.1 * hx, -0.25] for hx, y in zip(hip_x, side)]
    td = data(foot_pos_b=turning, foot_pos_des_b=desired, commands=(0.0, 0.0, 0.0),
              base_lin_vel=(0.0, 0.0, 0.0), base_ang_vel=(0.3, -0.2, 1.0))  # roll and pitch rates unread
    assert term_value(term(1.0), td) == pytest.approx(4.0, abs=1e-5)
    assert set(term(1.0).in_keys) >= {"base_lin_vel", "base_ang_vel", "commands"}
    assert "base_lin_vel" not in term(0.0).in_keys
    with pytest.raises(ValueError, match=r"foot_position_stride_feedback must be in \[0, 1\], got 1.5"):
        term(1.5)
    with pytest.raises(ValueError, match="needs foot_position_stride_speed"):
        R.FootPosition(foot_position_stride_feedback=0.5)


def test_foot_position_floor_raises_the_targets_under_the_floor_to_it():
    """A foot standing on the floor under a target 4 cm deeper scores 1 with the floor, exp(-0.04^2/sigma) without."""
    floor = -0.247
    feet = [[0.2, -0.13, floor], [0.2, 0.13, floor], [-0.2, -0.13, floor], [-0.2, 0.13, -0.20]]
    desired = [[0.2, -0.13, floor - 0.04], [0.2, 0.13, floor], [-0.2, -0.13, floor - 0.01], [-0.2, 0.13, -0.20]]
    td = data(foot_pos_b=feet, foot_pos_des_b=desired)
    assert term_value(R.FootPosition(foot_position_sigma=0.002, foot_position_floor=floor), td) == pytest.approx(4.0)
    assert term_value(R.FootPosition(foot_position_sigma=0.002), td) == pytest.approx(
        2.0 + math.exp(-0.04**2 / 0.002) + math.exp(-0.01**2 / 0.002))
    # a target above the floor is kept: the swinging foot 5 cm under its target scores exp(-0.05^2/sigma)
    swinging = [list(p) for p in feet]
    swinging[3][2] = -0.25
    td = data(foot_pos_b=swinging, foot_pos_des_b=desired)
    assert term_value(R.FootPosition(foot_position_sigma=0.002, foot_position_floor=floor), td) == pytest.approx(
        3.0 + math.exp(-0.05**2 / 0.002))
    # the stride is scaled first, the floor then: heights are all it moves
    hip_x = [0.1881, 0.1881, -0.1881, -0.1881]
    ahead = [[hx + 0.1, 0.0, floor - 0.03] for hx in hip_x]
    halfway = [[hx + 0.05, 0.0, floor] for hx in hip_x]
    term = R.FootPosition(foot_position_stride_speed=1.0, foot_position_floor=floor)
    assert term_value(term, data(foot_pos_b=halfway, foot_pos_des_b=ahead, commands=(0.5, 0.0, 0.0))) == pytest.approx(
        4.0, abs=1e-5)
    with pytest.raises(ValueError, match="foot_position_floor.*negative; got 0.247"):
        R.FootPosition(foot_position_floor=0.247)


def test_foot_position_width_sets_the_lateral_targets():
    narrow = [[0.2, -0.09, -0.27], [0.2, 0.08, -0.27], [-0.2, -0.05, -0.27], [-0.2, 0.07, -0.27]]  # planner-like
    wide = [[0.2, -0.125, -0.27], [0.2, 0.125, -0.27], [-0.2, -0.125, -0.27], [-0.2, 0.125, -0.27]]
    term = R.FootPosition(foot_position_sigma=0.002, foot_position_width=0.25)
    # feet on the +-0.125 m lines score 4 whatever the planner's lateral targets; x and z still count
    assert term_value(term, data(foot_pos_b=wide, foot_pos_des_b=narrow)) == pytest.approx(4.0, abs=1e-5)
    lower = [[x, y, z - 0.02] for x, y, z in wide]
    assert term_value(term, data(foot_pos_b=lower, foot_pos_des_b=narrow)) == pytest.approx(
        4 * math.exp(-0.02**2 / 0.002), abs=1e-5)
    # feet where the planner puts them: each off by its distance to the line
    off = [0.125 - abs(p[1]) for p in narrow]
    assert term_value(term, data(foot_pos_b=narrow, foot_pos_des_b=narrow)) == pytest.approx(
        sum(math.exp(-d**2 / 0.002) for d in off), abs=1e-5)
    assert term_value(R.FootPosition(foot_position_sigma=0.002), data(foot_pos_b=narrow, foot_pos_des_b=narrow)) == (
        pytest.approx(4.0))
    with pytest.raises(ValueError, match="foot_position_width"):
        R.FootPosition(foot_position_width=-0.1)


def test_foot_position_lateral_scale_weighs_the_sideways_error():
    planned = [[0.2, -0.125, -0.27], [0.2, 0.125, -0.27], [-0.2, -0.125, -0.27], [-0.2, 0.125, -0.27]]
    stepped = [[x, y + 0.06, z] for x, y, z in planned]  # every foot 6 cm to the left
    td = data(foot_pos_b=stepped, foot_pos_des_b=planned)
    paper = R.FootPosition(foot_position_sigma=0.002)
    assert term_value(paper, td) == pytest.approx(4 * math.exp(-0.06**2 / 0.002), abs=1e-5)
    quarter = R.FootPosition(foot_position_sigma=0.002, foot_position_lateral_scale=0.25)
    assert term_value(quarter, td) == pytest.approx(4 * math.exp(-0.25 * 0.06**2 / 0.002), abs=1e-5)
    free = R.FootPosition(foot_position_sigma=0.002, foot_position_lateral_scale=0.0)
    assert term_value(free, td) == pytest.approx(4.0, abs=1e-6)
    # forward and vertical errors count in full whatever the lateral weight
    ahead = [[x + 0.03, y + 0.06, z - 0.02] for x, y, z in planned]
    assert term_value(free, data(foot_pos_b=ahead, foot_pos_des_b=planned)) == pytest.approx(
        4 * math.exp(-(0.03**2 + 0.02**2) / 0.002), abs=1e-5)
    for bad in (-0.1, 1.5):
        with pytest.raises(ValueError, match="foot_position_lateral_scale"):
            R.FootPosition(foot_position_lateral_scale=bad)


def test_swing_contact_counts_the_feet_down_in_their_planned_swing():
    swing_z = [-0.22, -0.22, -0.24, -0.24]
    planned = [[0.2, -0.1, -0.20], [0.2, 0.1, -0.25], [-0.2, -0.1, -0.23], [-0.2, 0.1, -0.26]]  # FR, RR in swing
    term = R.SwingContact(swing_z=swing_z)
    go = [0.5, 0.0, 0.0]
    # FR and RR planned high: each counts only while it touches the ground
    for contact, expected in (([True] * 4, 2.0), ([False, True, True, True], 1.0), ([False, True, False, True], 0.0),
                              ([True, False, False, False], 1.0)):
        assert term_value(term, data(foot_contact=contact, foot_pos_des_b=planned, commands=go)) == expected
    # gated like the air-time term: 0 for a robot told to stand, counted again without the gate
    still = data(foot_contact=[True] * 4, foot_pos_des_b=planned, commands=[0.05, 0.0, 0.3])
    assert term_value(term, still) == 0.0
    assert term_value(R.SwingContact(swing_z=swing_z, air_time_min_command=None), still) == 2.0
    # weight -0.5 at dt 0.02: two feet dragged cost 0.02 per step
    td = data(foot_contact=[True] * 4, foot_pos_des_b=planned, commands=go)
    td = td.set((keys.REWARD_TERMS, "swing_contact"), term(td)[keys.REWARD_TERMS, "swing_contact"])
    torch.testing.assert_close(R.WeightedRewardSum({"swing_contact": -0.5}, dt=0.02)(td)["reward"],
                               torch.tensor([[-0.02]]))
    with pytest.raises(ValueError, match="swing_z must be 4 body-frame heights"):
        R.SwingContact()


def test_push_grace_zeroes_the_planner_terms_after_a_push():
    """push_grace_s: for that long after a push the foot-position and swing-contact terms are 0, then their
    full value again; a robot not pushed yet (PUSH_AGE_NONE) keeps it."""
    planned = [[0.2, -0.125, -0.27], [0.2, 0.125, -0.27], [-0.2, -0.125, -0.27], [-0.2, 0.125, -0.27]]
    stepped = [[x, y + 0.06, z] for x, y, z in planned]
    full = 4 * math.exp(-0.06**2 / 0.002)
    foot = R.FootPosition(foot_position_sigma=0.002, push_grace_s=0.5)
    assert keys.PUSH_AGE in foot.in_keys and keys.PUSH_AGE not in R.FootPosition().in_keys
    for age, expected in ((0.02, 0.0), (0.48, 0.0), (0.5, full), (keys.PUSH_AGE_NONE, full)):
        td = data(foot_pos_b=stepped, foot_pos_des_b=planned, push_age=[age])
        assert term_value(foot, td) == pytest.approx(expected, abs=1e-5), age
    swing = R.SwingContact(swing_z=[-0.22, -0.22, -0.24, -0.24], push_grace_s=1.0)
    high = [[0.2, -0.1, -0.20], [0.2, 0.1, -0.25], [-0.2, -0.1, -0.23], [-0.2, 0.1, -0.26]]
    for age, expected in ((0.3, 0.0), (1.2, 2.0)):
        td = data(foot_contact=[True] * 4, foot_pos_des_b=high, commands=[0.5, 0.0, 0.0], push_age=[age])
        assert term_value(swing, td) == expected
    with pytest.raises(ValueError, match="push_grace_s"):
        R.FootPosition(push_grace_s=-1.0)


def test_feet_clearance_by_hand():
    """|h - 0.08| sqrt(|v_xy|): a planted foot is free, a foot swept 2 cm over the floor at 0.25 m/s pays
    0.06 x 0.5; only the world-horizontal part of its velocity counts."""
    heights = torch.tensor([[0.02, 0.0, 0.08, 0.03]])
    speeds = torch.tensor([[0.25, 0.0, 4.0, 1.0]])
    torch.testing.assert_close(F.feet_clearance(heights, speeds, 0.08), torch.tensor([[0.06 * 0.5 + 0.05 * 1.0]]))
    # a trunk pitched 90 deg nose down: the body x axis points at the ground, so a body-x velocity is vertical
    down = torch.tensor([[1.0, 0.0, 0.0]])  # gravity along body +x
    vel = torch.tensor([[[2.0, 0.0, 0.0], [0.0, 3.0, 4.0]]])
    torch.testing.assert_close(F.horizontal_speed(vel, down), torch.tensor([[0.0, 5.0]]))
    # level trunk at 0.27 m: a foot centre 0.247 m below it stands on the floor (sole height 0)
    feet = torch.tensor([[[0.19, -0.13, -0.247], [0.19, 0.13, -0.147]]])
    level = torch.tensor([[0.0, 0.0, -1.0]])
    torch.testing.assert_close(F.foot_heights(feet, level, torch.tensor([[0.27]]), 0.023),
                               torch.tensor([[0.0, 0.1]]))
    # a foot at p on a trunk turning at w moves at v + w x p in the world
    w = torch.tensor([[0.0, 0.0, 1.0]])
    moving = F.foot_world_velocity(feet, torch.zeros(1, 2, 3), torch.tensor([[0.5, 0.0, 0.0]]), w)
    torch.testing.assert_close(moving, torch.tensor([[[0.5 + 0.13, 0.19, 0.0], [0.5 - 0.13, 0.19, 0.0]]]))
    with pytest.raises(ValueError, match="clearance_height"):
        R.FeetClearance(clearance_height=0.0)


def test_feet_clearance_reads_the_feet_mujoco_simulates():
    """The term's foot heights and world-horizontal speeds, from the env's keys, against MuJoCo's own site
    positions and velocities (mj_objectVelocity) of a Go1 walking on random actions."""
    import mujoco
    import numpy as np

    from synloco.envs.batched import Go1Env
    from synloco.envs.go1_model import FOOT_RADIUS
    from synloco.envs.task import TaskConfig
    from synloco.modules.kinematics import foot_velocities

    env = Go1Env(num_envs=3, task=TaskConfig(randomize=False), seed=3)
    td = env.reset()
    gen = torch.Generator().manual_seed(0)
    for _ in range(25):
        td = env.step(td.set("action", 0.5 * torch.randn(3, 12, generator=gen)))["next"]
    sim = mujoco.MjData(env.mj_model)
    heights, speeds = [], []
    for i in range(3):
        sim.qpos[:], sim.qvel[:] = env.backend.qpos[i], env.backend.qvel[i]
        mujoco.mj_forward(env.mj_model, sim)
        v6 = np.zeros(6)
        row_speed = []
        for site in env.task.foot_sites:
            mujoco.mj_objectVelocity(env.mj_model, sim, mujoco.mjtObj.mjOBJ_SITE, site, v6, 0)
            row_speed.append(np.linalg.norm(v6[3:5]))  # world frame: (angular, linear)
        heights.append(sim.site_xpos[env.task.foot_sites, 2] - FOOT_RADIUS)
        speeds.append(row_speed)
    relative = foot_velocities(td[keys.JOINT_POS].double(), td[keys.JOINT_VEL].double()).float()
    vel = F.foot_world_velocity(td[keys.FOOT_POS_B], relative, td[keys.BASE_LIN_VEL], td[keys.BASE_ANG_VEL])
    got_speed = F.horizontal_speed(vel, td[keys.PROJECTED_GRAVITY])
    got_height = F.foot_heights(td[keys.FOOT_POS_B], td[keys.PROJECTED_GRAVITY], td[keys.BASE_HEIGHT], FOOT_RADIUS)
    assert float(torch.tensor(np.array(speeds)).max()) > 0.1  # the feet move
    torch.testing.assert_close(got_speed, torch.tensor(np.array(speeds), dtype=torch.float32), atol=1e-3, rtol=1e-3)
    torch.testing.assert_close(got_height, torch.tensor(np.array(heights), dtype=torch.float32), atol=1e-5, rtol=0)
    expected = F.feet_clearance(got_height, got_speed, 0.08)
    torch.testing.assert_close(R.FeetClearance()(td)[keys.REWARD_TERMS, "feet_clearance"], expected)


def test_swing_heights_of_the_planner_split_each_foot_path_in_half():
    """make_env's default thresholds: each foot's mid height, and the clone's feet spend part of the cycle above it."""
    import numpy as np

    from synloco.modules.kinematics import foot_positions
    from synloco.modules.planner import load_default_planner

    net = load_default_planner().network
    z_mid = torch.tensor(net.swing_heights())
    with torch.no_grad():
        z = foot_positions(net(net.cycle_states(np.linspace(0, 1, 400, endpoint=False))))[..., 2]
    torch.testing.assert_close(z_mid, (z.min(0).values + z.max(0).values) / 2, atol=2e-3, rtol=0)
    above = (z > z_mid).float().mean(0)
    assert ((above > 0.15) & (above < 0.6)).all(), above  # a swing, not the whole cycle


def test_stride_speed_config_matches_the_cloned_planner():
    """The planner's planted feet sweep back at the speed the stride option is documented with."""
    from synloco.modules.kinematics import foot_positions
    from synloco.modules.planner import load_default_planner

    net = load_default_planner().network
    phases = torch.linspace(0, 1, 401)[:-1]
    with torch.no_grad():
        x = foot_positions(net(net.cycle_states(phases)))[..., 0]  # (400, 4)
    vx = (torch.roll(x, -1, 0) - torch.roll(x, 1, 0)) / (2 * net.period_s / 400)
    stance_speed = -vx[vx < 0].mean().item()
    assert stance_speed == pytest.approx(0.93, abs=0.03)


#: the parameters a term cannot do without (the others have defaults)
REQUIRED = {"swing_contact": {"swing_z": [-0.226, -0.217, -0.244, -0.231]}}


def make_term(name: str):
    return R.get_term_class(name)(**REQUIRED.get(name, {}))


def test_terms_keep_leading_batch_dims():
    td = KeyContractEnv(batch_size=[6]).reset().reshape(2, 3)
    for name in R.TERM_REGISTRY:
        assert make_term(name)(td)[keys.REWARD_TERMS, name].shape == (2, 3, 1), name


def test_wrong_input_shape_is_an_error_naming_the_term():
    td = TensorDict({keys.BASE_HEIGHT: torch.full((5,), 0.27)}, batch_size=[5])  # (N,) not (N, 1)
    with pytest.raises(ValueError, match="base_height.*expected \\(5, 1\\)"):
        R.BaseHeight()(td)


@pytest.mark.parametrize(
    "make",
    [
        lambda: R.TrackingLinVel(tracking_sigma=0.0),
        lambda: R.BaseHeight(base_height_target="0.27"),
        lambda: R.FootPosition(foot_position_sigma=None),
    ],
)
def test_bad_term_parameters(make):
    with pytest.raises((TypeError, ValueError), match="reward term"):
        make()


# ---- on a TorchRL env ------------------------------------------------------


@pytest.mark.parametrize("name", sorted(R.TERM_REGISTRY))
def test_each_term_alone_passes_check_env_specs(name):
    env = TransformedEnv(KeyContractEnv(batch_size=[3]), make_term(name))
    check_env_specs(env)
    td = env.rollout(2)
    for value in (td[keys.REWARD_TERMS, name], td["next", keys.REWARD_TERMS, name]):
        assert value.shape == (3, 2, 1) and value.dtype == torch.float32


def test_full_stack_passes_check_env_specs_and_collector_keeps_terms():
    env = TransformedEnv(
        KeyContractEnv(batch_size=[4]), Compose(StepCounter(), R.make_reward_transform(R.PAPER_WEIGHTS))
    )
    check_env_specs(env)
    collector = Collector(env, policy=None, frames_per_batch=8, total_frames=8)
    try:
        batch = next(iter(collector))
    finally:
        collector.shutdown()
    assert set(batch["next", keys.REWARD_TERMS].keys()) == set(R.PAPER_WEIGHTS)
    assert set(R.reward_term_means(batch)) == {f"reward/{n}" for n in R.PAPER_WEIGHTS}


def recompute(name: str, next_td: TensorDict, params: dict) -> torch.Tensor:
    """The term from the plain function and the env's inputs, independently of the transforms."""
    g = next_td.get
    sigma = params["tracking_sigma"]
    return {
        "tracking_lin_vel": lambda: F.tracking_lin_vel(g("commands"), g("base_lin_vel"), sigma),
        "tracking_ang_vel": lambda: F.tracking_ang_vel(g("commands"), g("base_ang_vel"), sigma),
        "lin_vel_z": lambda: F.lin_vel_z(g("base_lin_vel")),
        "ang_vel_xy": lambda: F.ang_vel_xy(g("base_ang_vel")),
        "orientation": lambda: F.orientation(g("projected_gravity")),
        "base_height": lambda: F.base_height(g("base_height"), params["base_height_target"]),
        "joint_acc": lambda: F.joint_acc(g("joint_acc")),
        "action_rate": lambda: F.action_rate(g("last_action"), g("prev_action")),
        "self_collision": lambda: F.self_collision(g("foot_collisions")),
        "feet_air_time": lambda: F.feet_air_time(
            g("foot_air_time"), g("foot_first_contact"), g("commands"), params["air_time_target"]
        ),
        "foot_position": lambda: F.foot_position(g("foot_pos_b"), g("foot_pos_des_b")),
    }[name]()


def test_composed_reward_is_weighted_sum_times_dt():
    params = {"tracking_sigma": 0.4, "base_height_target": 0.28, "air_time_target": 0.3}
    weights = dict(R.PAPER_WEIGHTS, foot_position=0.0)  # weight 0: logged, not added
    dt = 0.005 * 4
    env = TransformedEnv(KeyContractEnv(batch_size=[5]), R.make_reward_transform(weights, dt=dt, **params))
    nxt = env.rollout(4)["next"]
    logged = nxt[keys.REWARD_TERMS]
    for name in weights:
        torch.testing.assert_close(logged[name], recompute(name, nxt, params), msg=name)
    expected = dt * sum(w * logged[name] for name, w in weights.items() if name != "foot_position")
    torch.testing.assert_close(nxt["reward"], expected)
    assert nxt["reward"].shape == (5, 4, 1)


def test_zero_weight_term_is_required_but_never_added():
    weighted_sum = R.WeightedRewardSum({"orientation": -5.0, "joint_acc": 0.0}, dt=0.02)
    td = TensorDict(
        {(keys.REWARD_TERMS, "orientation"): torch.tensor([[0.1]]),
         (keys.REWARD_TERMS, "joint_acc"): torch.tensor([[float("inf")]])},
        batch_size=[1],
    )
    assert weighted_sum(td)["reward"].item() == pytest.approx(-0.01)
    with pytest.raises(R.MissingRewardInputError, match="joint_acc"):
        weighted_sum(td.exclude((keys.REWARD_TERMS, "joint_acc")))


def test_termination_is_one_at_a_fall_and_costs_its_weight_times_dt():
    td = TensorDict({"terminated": torch.tensor([[True], [False]])}, batch_size=[2])
    term = R.Termination()(td)[keys.REWARD_TERMS, "termination"]
    torch.testing.assert_close(term, torch.tensor([[1.0], [0.0]]))
    total = R.WeightedRewardSum({"termination": -200.0}, dt=0.02)(td.set((keys.REWARD_TERMS, "termination"), term))
    torch.testing.assert_close(total["reward"], torch.tensor([[-4.0], [0.0]]))
    with pytest.raises(R.MissingRewardInputError, match="'terminated'"):
        R.Termination()(TensorDict({}, batch_size=[2]))


def test_only_positive_clips_the_weighted_sum_at_zero():
    def reward(track, **kw):
        td = TensorDict({(keys.REWARD_TERMS, "orientation"): torch.tensor([[0.1], [0.1]]),
                         (keys.REWARD_TERMS, "tracking_lin_vel"): torch.tensor([[track], [0.8]])},
                        batch_size=[2])
        return R.WeightedRewardSum({"orientation": -5.0, "tracking_lin_vel": 1.0}, dt=0.02, **kw)(td)["reward"]

    # row 0: -5 * 0.1 + 0.3 = -0.2 (clipped to 0); row 1: -0.5 + 0.8 = 0.3, times dt 0.02
    torch.testing.assert_close(reward(0.3), torch.tensor([[-0.004], [0.006]]))
    torch.testing.assert_close(reward(0.3, only_positive=True), torch.tensor([[0.0], [0.006]]))
    with pytest.raises(TypeError, match="only_positive must be true or false, got 'yes'"):
        R.WeightedRewardSum({"orientation": -5.0}, only_positive="yes")


def test_only_positive_reaches_the_composer_and_survives_clone():
    composer = R.make_reward_transform(R.PAPER_WEIGHTS, only_positive=True)
    assert composer.only_positive and composer.clone().only_positive
    assert not R.make_reward_transform(R.PAPER_WEIGHTS).only_positive
    env = TransformedEnv(KeyContractEnv(batch_size=[64], seed=3), composer)
    env.set_seed(3)
    nxt = env.rollout(4, break_when_any_done=False)["next"]
    unclipped = 0.02 * sum(w * nxt[keys.REWARD_TERMS, n] for n, w in R.PAPER_WEIGHTS.items())
    assert (unclipped < 0).any() and (unclipped > 0).any()  # the data has both signs
    torch.testing.assert_close(nxt["reward"], unclipped.clamp_min(0.0))


def test_a_term_does_not_depend_on_the_others():
    def rollout(weights):
        env = TransformedEnv(KeyContractEnv(batch_size=[3], seed=7), R.make_reward_transform(weights))
        env.set_seed(7)
        return env.rollout(3, break_when_any_done=False)["next", keys.REWARD_TERMS]

    alone = rollout({"feet_air_time": 1.5})
    together = rollout(R.PAPER_WEIGHTS)
    torch.testing.assert_close(alone["feet_air_time"], together["feet_air_time"])


def test_composer_clone_attaches_elsewhere():
    composer = R.make_reward_transform({"orientation": -5.0, "lin_vel_z": -2.0}, dt=0.01)
    TransformedEnv(KeyContractEnv(batch_size=[2]), composer)
    twin = composer.clone()
    assert isinstance(twin, R.RewardComposer) and twin.weights == composer.weights and twin.dt == 0.01
    check_env_specs(TransformedEnv(KeyContractEnv(batch_size=[2]), twin))


# ---- validation --------------------------------------------------------------


def test_unknown_term_names_it_and_suggests():
    with pytest.raises(ValueError) as err:
        R.make_reward_transform({"tracking_lin_vl": 1.0})
    message = str(err.value)
    assert "'tracking_lin_vl'" in message and "Did you mean 'tracking_lin_vel'" in message
    assert all(name in message for name in R.TERM_REGISTRY)  # the valid choices


def test_unknown_parameter_names_it_and_suggests():
    with pytest.raises(ValueError, match="'base_height_targt'.*Did you mean 'base_height_target'"):
        R.make_reward_transform({"base_height": -1.0}, base_height_targt=0.27)


def test_parameter_of_an_unselected_term_is_ignored():
    composer = R.make_reward_transform({"orientation": -5.0}, foot_position_sigma=0.05)
    assert list(composer.terms) == ["orientation"]


@pytest.mark.parametrize("weight", ["1.0", None, True, [1.0]])
def test_non_numeric_weight_names_term_and_value(weight):
    with pytest.raises(TypeError, match=f"'lin_vel_z'.*weight.*{re.escape(repr(weight))}"):
        R.make_reward_transform({"tracking_lin_vel": 1.0, "lin_vel_z": weight})


@pytest.mark.parametrize(
    "kwargs, error",
    [
        ({"terms": {"orientation": float("nan")}}, ValueError),
        ({"terms": {}}, ValueError),
        ({"terms": ["orientation"]}, TypeError),
        ({"terms": {"orientation": -5.0}, "dt": 0.0}, ValueError),
        ({"terms": {"orientation": -5.0}, "dt": "0.02"}, TypeError),
    ],
)
def test_other_invalid_compositions(kwargs, error):
    with pytest.raises(error):
        R.make_reward_transform(**kwargs)


def test_missing_input_key_is_an_error_at_attachment():
    env = TransformedEnv(KeyContractEnv(batch_size=[2]), ExcludeTransform(keys.FOOT_POS_DES_B))
    with pytest.raises(R.MissingRewardInputError) as err:
        env.append_transform(R.make_reward_transform(R.PAPER_WEIGHTS))
    message = str(err.value)
    assert "'foot_position'" in message and "'foot_pos_des_b'" in message  # term and key
    assert "'foot_pos_b'" in message and "'commands'" in message  # what the env provides


def test_missing_input_key_when_attached_in_a_compose_or_to_a_transformed_env():
    base = KeyContractEnv(batch_size=[2])
    with pytest.raises(R.MissingRewardInputError, match="'base_height'"):
        TransformedEnv(base, Compose(ExcludeTransform(keys.BASE_HEIGHT), R.BaseHeight()))
    with pytest.raises(R.MissingRewardInputError, match="'base_height'"):  # the composer checks its terms
        TransformedEnv(base, Compose(ExcludeTransform(keys.BASE_HEIGHT), R.make_reward_transform(R.PAPER_WEIGHTS)))
    without_commands = TransformedEnv(base, ExcludeTransform(keys.COMMANDS))
    with pytest.raises(R.MissingRewardInputError, match="reads 'commands'"):
        TransformedEnv(without_commands, R.TrackingAngVel(), auto_unwrap=False)


def test_replaced_terms_compute_with_their_new_parameters_on_the_attached_env():
    env = TransformedEnv(KeyContractEnv(batch_size=[2]), R.make_reward_transform(R.PAPER_WEIGHTS))
    composer = env.transform
    td = env.reset()
    before = composer(td.clone())[keys.REWARD_TERMS, "tracking_lin_vel"]
    composer.replace_term(R.TrackingLinVel(tracking_sigma=0.05), R.BaseHeight())
    assert composer.terms["tracking_lin_vel"].sigma == 0.05 and list(composer.terms) == list(R.PAPER_WEIGHTS)
    after = composer(td.clone())[keys.REWARD_TERMS, "tracking_lin_vel"]
    # exp(-e / sigma): the same error under a 5x smaller sigma gives the 5th power of the kernel
    assert (before < 0.99).all()
    torch.testing.assert_close(after, before**5)
    check_env_specs(env)
    with pytest.raises(ValueError, match="no term .termination. to replace"):
        composer.replace_term(R.TrackingLinVel(), R.Termination())
    assert composer.terms["tracking_lin_vel"].sigma == 0.05  # nothing replaced


def test_missing_input_key_in_data():
    with pytest.raises(R.MissingRewardInputError, match="'action_rate'.*'prev_action'"):
        R.ActionRate()(data(last_action=[0.0] * 12))


def test_register_term_and_use_it(restore_registry):
    @R.register_term
    class JointVelSq(R.RewardTerm):
        name = "joint_vel_sq"

        def __init__(self, *, joint_vel_scale: float = 1.0):
            super().__init__(reads=[keys.JOINT_VEL])
            self.scale = joint_vel_scale

        def compute(self, joint_vel):
            return self.scale * torch.sum(joint_vel**2, dim=-1, keepdim=True)

    composer = R.make_reward_transform({"joint_vel_sq": -1e-4, "orientation": -5.0}, joint_vel_scale=2.0)
    assert composer.terms["joint_vel_sq"].scale == 2.0
    check_env_specs(TransformedEnv(KeyContractEnv(batch_size=[2]), composer))


def test_register_term_rejects_bad_classes(restore_registry):
    class Twin(R.RewardTerm):
        name = "orientation"

    class Nameless(R.RewardTerm):
        pass

    with pytest.raises(ValueError, match="already registered"):
        R.register_term(Twin)
    with pytest.raises(ValueError, match="name"):
        R.register_term(Nameless)
    with pytest.raises(TypeError):
        R.register_term(dict)


# ---- configs -----------------------------------------------------------------


def compose_reward(name: str, *overrides: str):
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base="1.3"):
        return compose(overrides=[f"+reward={name}", *overrides]).reward


def test_synloco_config_holds_the_paper_weights():
    cfg = compose_reward("synloco")
    assert dict(cfg.terms) == R.PAPER_WEIGHTS
    assert cfg.dt == R.POLICY_DT


@pytest.mark.parametrize("name", REWARD_CONFIGS)
def test_every_reward_config_instantiates_and_passes_check_env_specs(name):
    composer = instantiate(compose_reward(name))
    assert isinstance(composer, R.RewardComposer) and set(composer.terms) == set(R.PAPER_WEIGHTS)
    check_env_specs(TransformedEnv(KeyContractEnv(batch_size=[2]), composer))


def test_variants_turn_one_weight_off():
    no_foot_position = instantiate(compose_reward("no_foot_position")).weights
    assert no_foot_position == dict(R.PAPER_WEIGHTS, foot_position=0.0)
    no_air_time = instantiate(compose_reward("no_air_time")).weights
    assert no_air_time == dict(R.PAPER_WEIGHTS, feet_air_time=0.0)


def test_air_time_gate_off_from_the_command_line():
    composer = instantiate(compose_reward("synloco", "reward.air_time_min_command=null"))
    assert keys.COMMANDS not in composer.terms["feet_air_time"].in_keys


# ---- docs ----------------------------------------------------------------------


@pytest.mark.parametrize("module", ["", ".functional", ".terms", ".compose", ".registry", ".testing"])
def test_docstring_examples_run(module, restore_registry):
    result = doctest.testmod(importlib.import_module("synloco.rewards" + module))
    assert result.attempted > 0 and result.failed == 0
