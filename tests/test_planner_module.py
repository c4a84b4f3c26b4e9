"""GaitPlanner TensorDictModule: keys, primer, partial resets in a Collector, shipped weights (SYNLOCO Sec. III)."""

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.collectors import Collector
from torchrl.data import Composite, Unbounded
from torchrl.envs import Compose, EnvBase, InitTracker, TransformedEnv
from torchrl.envs.utils import check_env_specs

from synloco.keys import CPG_SIGNAL, CPG_STATE, IS_INIT, Q_CPG
from synloco.modules import kinematics
from synloco.modules.checkpoint import DEFAULT_WEIGHTS, load_meta
from synloco.modules.cpg_config import CPGConfig
from synloco.modules.planner import GaitPlanner, load_default_planner
from synloco.motion.gait_stats import ADJACENT_PAIRS, DIAGONAL_PAIRS, height_correlations


class CountdownEnv(EnvBase):
    """N robots whose episodes end after fixed, different numbers of steps; observes the step count."""

    def __init__(self, lengths):
        super().__init__(batch_size=torch.Size([len(lengths)]))
        n = len(lengths)
        self.lengths = torch.tensor(lengths)
        self.count = torch.zeros(n, dtype=torch.long)
        self.observation_spec = Composite(steps=Unbounded((n, 1)), shape=(n,))
        self.action_spec = Unbounded((n, 12))
        self.reward_spec = Unbounded((n, 1))

    def _reset(self, tensordict):
        if tensordict is not None and "_reset" in tensordict.keys():
            self.count[tensordict["_reset"].reshape(self.batch_size)] = 0
        else:
            self.count.zero_()
        return TensorDict({"steps": self.count[:, None].float()}, self.batch_size)

    def _step(self, tensordict):
        self.count += 1
        done = (self.count >= self.lengths)[:, None]
        return TensorDict(
            {"steps": self.count[:, None].float(), "reward": torch.zeros(*self.batch_size, 1), "done": done, "terminated": done},
            self.batch_size,
        )

    def _set_seed(self, seed):
        return seed


def _env(planner, lengths):
    return TransformedEnv(CountdownEnv(lengths), Compose(InitTracker(), planner.make_tensordict_primer()))


def _states_from_phase0(planner, steps):
    o, out = planner.init_state.clone(), []
    with torch.no_grad():
        for _ in range(steps):
            out.append(o)
            o = planner.network.step(o)
    return torch.stack(out)


def test_primer_declares_cpg_state_and_env_specs_check():
    planner = GaitPlanner.from_config(CPGConfig())
    env = _env(planner, [3, 4])
    assert env.observation_spec[CPG_STATE].shape == (2, 2)
    check_env_specs(env)


def test_planner_restarts_at_phase_zero_per_env_under_partial_resets_in_a_collector():
    lengths = [5, 8, 13]
    planner = load_default_planner()
    policy = TensorDictSequential(planner, TensorDictModule(lambda q: q, in_keys=[Q_CPG], out_keys=["action"]))
    steps = 40
    collector = Collector(_env(planner, lengths), policy, frames_per_batch=len(lengths) * steps, total_frames=len(lengths) * steps)
    batch = next(iter(collector))
    collector.shutdown()

    expected = _states_from_phase0(planner, max(lengths))
    with torch.no_grad():
        expected_q = planner.network(expected)
    for i, length in enumerate(lengths):
        k = batch["steps"][i, :, 0].long()  # steps since this env's own reset
        assert (k == torch.arange(steps) % length).all()
        assert (batch[IS_INIT][i, :, 0] == (k == 0)).all()  # restarts only where that env was reset
        torch.testing.assert_close(batch[CPG_SIGNAL][i], expected[k], rtol=0, atol=0)
        # the same inputs through the network at another batch size: BLAS may round the last bit differently
        torch.testing.assert_close(batch[Q_CPG][i], expected_q[k], rtol=0, atol=2e-6)
        torch.testing.assert_close(batch["next", CPG_STATE][i, :-1][k[1:] != 0], batch[CPG_STATE][i, 1:][k[1:] != 0])


def test_planner_works_without_next_and_on_any_batch_shape():
    planner = load_default_planner()
    td = TensorDict({CPG_STATE: torch.zeros(4, 7, 2), IS_INIT: torch.ones(4, 7, 1, dtype=torch.bool)}, [4, 7])
    out = planner(td)
    assert out[Q_CPG].shape == (4, 7, 12)
    assert torch.equal(out[CPG_SIGNAL], planner.init_state.expand(4, 7, 2))
    torch.testing.assert_close(out["next", CPG_STATE], planner.network.step(out[CPG_SIGNAL]))


def test_missing_keys_name_the_transform_to_add():
    planner = GaitPlanner.from_config(CPGConfig())
    with pytest.raises(KeyError, match="InitTracker"):
        planner(TensorDict({CPG_STATE: torch.zeros(3, 2)}, [3]))
    with pytest.raises(KeyError, match="make_tensordict_primer"):
        planner(TensorDict({IS_INIT: torch.ones(3, 1, dtype=torch.bool)}, [3]))


def test_shipped_weights_load_frozen_and_stay_in_joint_ranges():
    meta = load_meta()
    assert max(meta["val_rmse_cm"].values()) < 1.5
    planner = load_default_planner()
    assert not any(p.requires_grad for p in planner.parameters())
    states = _states_from_phase0(planner, round(planner.network.steps_per_cycle))
    with torch.no_grad():
        q = planner.network(states)
    lower, upper = kinematics.joint_limits()
    assert ((q >= lower) & (q <= upper)).all()
    assert torch.load(DEFAULT_WEIGHTS, weights_only=True)["cpg"] == CPGConfig().to_dict()


def test_shipped_planner_keeps_the_trot():
    """Diagonal feet (FR+RL, FL+RR) rise together: their heights correlate more than adjacent feet's."""
    planner = load_default_planner()
    states = _states_from_phase0(planner, 10 * round(planner.network.steps_per_cycle))
    with torch.no_grad():
        heights = kinematics.foot_positions(planner.network(states))[..., 2]
    corr = height_correlations(heights)
    diagonal = [corr[f"{a}-{b}"] for a, b in DIAGONAL_PAIRS]
    adjacent = [corr[f"{a}-{b}"] for a, b in ADJACENT_PAIRS]
    assert min(diagonal) > 0.3 and min(diagonal) > max(adjacent)


def test_shipped_weights_transfer_to_another_frequency():
    """Motor weights are per phase: at the clip's 1.875 Hz the feet follow the same path."""
    base = load_default_planner().network
    fast = load_default_planner(CPGConfig(frequency_hz=1.875)).network
    phases = torch.linspace(0, 1, 200)
    with torch.no_grad():
        feet_base = kinematics.foot_positions(base(base.cycle_states(phases)))
        feet_fast = kinematics.foot_positions(fast(fast.cycle_states(phases)))
    assert fast.period_s == pytest.approx(1 / 1.875, rel=1e-4)
    assert (feet_fast - feet_base).norm(dim=-1).max() < 0.005  # [m]
    with pytest.raises(ValueError, match="num_rbf=20"):
        load_default_planner(CPGConfig(num_rbf=10))


def test_hip_mean_centres_each_hip_and_keeps_every_swing():
    """``set_hip_mean(0)``: hip means over the cycle 0, every joint's swing about its mean unchanged,
    and the feet stand where the Go1's do with the hips at zero (hip + thigh offset, 0.12675 m out)."""
    net = load_default_planner().network
    states = net.cycle_states(np.linspace(0.0, 1.0, 200, endpoint=False))
    with torch.no_grad():
        clone = net(states)
        net.set_hip_mean(0.0)
        wide = net(states)
    hips = slice(0, 12, 3)
    assert clone.mean(0)[hips].abs().min() > 0.1  # the clone's hips sit 0.15-0.30 rad inward
    torch.testing.assert_close(wide.mean(0)[hips], torch.zeros(4), atol=1e-6, rtol=0)
    torch.testing.assert_close(wide - wide.mean(0), clone - clone.mean(0), atol=1e-6, rtol=0)
    legs = torch.arange(12).reshape(4, 3)
    assert torch.equal(wide[:, legs[:, 1:].flatten()], clone[:, legs[:, 1:].flatten()])  # thigh, calf untouched
    feet_y = kinematics.foot_positions(wide)[..., 1].mean(0)
    natural = torch.tensor(kinematics.LEG_SIGN_Y) * (kinematics.HIP_Y + kinematics.THIGH_Y)
    torch.testing.assert_close(feet_y, natural, atol=4e-3, rtol=0)
    with torch.no_grad():
        net.set_hip_mean(None)
        assert torch.equal(net(states), clone)


def test_hip_mean_comes_from_the_config_not_the_checkpoint():
    """The offset is a non-persistent buffer: loading a clone's state dict keeps it, and the state dict
    (what checkpoints carry) has the same keys with and without it."""
    import synloco.train as T
    from omegaconf import OmegaConf

    clone = load_default_planner().network
    cfg = OmegaConf.create({"planner": {"enabled": True, "weights": None, "init": "cloned", "hip_mean": 0.0},
                            "cpg": CPGConfig().to_dict()})
    wide = T.make_planner(cfg).network
    assert set(wide.state_dict()) == set(clone.state_dict())
    wide.load_state_dict(clone.state_dict())
    torch.testing.assert_close(wide.cycle_mean()[0::3], torch.zeros(4), atol=1e-6, rtol=0)
    del cfg.planner["hip_mean"]  # a config saved before the key: the clone's stance
    torch.testing.assert_close(T.make_planner(cfg).network.cycle_mean(), clone.cycle_mean(), atol=0, rtol=0)


def test_stance_width_moves_the_feet_out_and_keeps_their_path():
    """``set_stance_width(w)``: the feet stand within 5 mm of +-w/2 on average, within 3 mm of the clone's
    mean height and fore-aft place, and swing as high; the hips' means land where ``set_hip_mean(0)``
    puts them at the Go1's own width."""
    net = load_default_planner().network
    states = net.cycle_states(np.linspace(0.0, 1.0, 200, endpoint=False))
    with torch.no_grad():
        clone = kinematics.foot_positions(net(states))
        for width in (0.2535, 0.22):
            net.set_stance_width(width)
            feet = kinematics.foot_positions(net(states))
            sign = torch.tensor(kinematics.LEG_SIGN_Y)
            torch.testing.assert_close(feet[..., 1].mean(0), sign * width / 2, atol=5e-3, rtol=0)
            torch.testing.assert_close(feet[..., [0, 2]].mean(0), clone[..., [0, 2]].mean(0), atol=3e-3, rtol=0)
            lift, lift_clone = (f[..., 2].max(0).values - f[..., 2].min(0).values for f in (feet, clone))
            torch.testing.assert_close(lift, lift_clone, atol=1e-2, rtol=0)
        net.set_stance_width(0.2535)
        hips = net.cycle_mean()[0::3]
        net.set_hip_mean(0.0)
        torch.testing.assert_close(hips, net.cycle_mean()[0::3], atol=0.01, rtol=0)


def _compose(*overrides: str):
    """The training config with ``overrides``, composed by Hydra from the repository's conf/."""
    from pathlib import Path

    from hydra import compose, initialize_config_dir

    from synloco.config import register_configs

    register_configs()
    with initialize_config_dir(config_dir=str(Path(__file__).resolve().parents[1] / "conf"), version_base=None):
        return compose("config", overrides=list(overrides))


def test_stance_width_and_hip_mean_together_are_refused():
    from synloco.config import validate

    cfg = _compose("planner.hip_mean=0.0", "planner.stance_width=0.2535")
    with pytest.raises(ValueError, match="planner.hip_mean=0.0 and planner.stance_width=0.2535"):
        validate(cfg)


def test_mirror_matrix_swaps_the_sides_and_flips_the_hips():
    m = kinematics.mirror_matrix()
    torch.testing.assert_close(m @ m, torch.eye(12), atol=0, rtol=0)
    q = torch.arange(12, dtype=torch.float32) + 1.0  # FR (1, 2, 3), FL (4, 5, 6), RR (7, 8, 9), RL (10, 11, 12)
    expected = torch.tensor([-4.0, 5, 6, -1, 2, 3, -10, 11, 12, -7, 8, 9])
    torch.testing.assert_close(m @ q, expected, atol=0, rtol=0)
    # the mirrored pose's feet are the mirror images of the pose's: same x and z, y negated, sides swapped
    pose = torch.tensor([0.1, 0.8, -1.6, -0.3, 1.0, -1.9, 0.2, 1.1, -1.7, 0.05, 0.7, -1.5])
    feet, mirrored = kinematics.foot_positions(pose[None])[0], kinematics.foot_positions((m @ pose)[None])[0]
    flip = torch.tensor([1.0, -1.0, 1.0])
    torch.testing.assert_close(mirrored, feet[list(kinematics.MIRROR_LEGS)] * flip, atol=1e-6, rtol=0)


def test_symmetrise_makes_each_side_the_other_half_a_cycle_later():
    """-o is the state half a period on (the oscillator is odd in o), and after symmetrise() the left
    legs play the right legs' mirror image there; the clone's are 0.05-0.11 rad off. Twice changes nothing."""
    net = load_default_planner().network
    phases = np.linspace(0.0, 0.5, 100, endpoint=False)
    states = net.cycle_states(phases)
    torch.testing.assert_close(net.cycle_states(phases + 0.5), -states, atol=1e-4, rtol=0)
    m = kinematics.mirror_matrix()
    with torch.no_grad():
        clone_gap = (net(-states) - net(states) @ m.T).abs().max().item()
        net.symmetrise()
        weights = net.motor.weight.clone()
        torch.testing.assert_close(net(-states), net(states) @ m.T, atol=1e-3, rtol=0)
        net.symmetrise()
    assert clone_gap > 0.05
    torch.testing.assert_close(net.motor.weight, weights, atol=1e-7, rtol=0)
    mean = net.cycle_mean()
    torch.testing.assert_close(mean[[3, 9]], -mean[[0, 6]], atol=1e-3, rtol=0)  # hips: opposite
    torch.testing.assert_close(mean[[4, 5, 10, 11]], mean[[1, 2, 7, 8]], atol=1e-3, rtol=0)  # thigh, calf: equal


def test_symmetric_planner_comes_from_the_config_and_needs_paired_centres():
    import synloco.train as T
    from omegaconf import OmegaConf

    clone = load_default_planner().network
    cfg = OmegaConf.create({"planner": {"enabled": True, "weights": None, "init": "cloned", "symmetric": False,
                                        "stance_width": 0.2535}, "cpg": CPGConfig().to_dict()})
    torch.testing.assert_close(T.make_planner(cfg).network.motor.weight, clone.motor.weight, atol=0, rtol=0)
    cfg.planner.symmetric = True
    net = T.make_planner(cfg).network
    clone.symmetrise()
    torch.testing.assert_close(net.motor.weight, clone.motor.weight, atol=0, rtol=0)
    feet = kinematics.foot_positions(net.cycle_joints())  # the stance offset is taken from the symmetric pose
    torch.testing.assert_close(feet[:, 1, 1].mean(), -feet[:, 0, 1].mean(), atol=1e-3, rtol=0)
    odd = GaitPlanner.from_config(CPGConfig(num_rbf=21)).network
    with pytest.raises(ValueError, match="planner.symmetric.*num_rbf=21"):
        odd.symmetrise()


@pytest.fixture(scope="module")
def gait_planner():
    """recipe=synloco's gait-phase planner (symmetric, stance width 0.2535) and its feet over one cycle,
    (200, 4, 3) body frame [m]."""
    import synloco.train as T

    cfg = _compose("recipe=synloco", "planner.stance_width=0.2535")
    net = T.make_planner(cfg).network
    return cfg, net, kinematics.foot_positions(net.cycle_joints())


def _sweeps_back(feet: torch.Tensor) -> torch.Tensor:
    """(phases, 4) bool: the planned foot moves back relative to the trunk (its stance), central difference."""
    return (feet[:, :, 0].roll(-1, 0) - feet[:, :, 0].roll(1, 0)) < 0


def test_the_planned_stance_feet_stand_on_the_floor_at_0_307_m(gait_planner):
    """The planner of recipe=synloco's gait phase (symmetric, stance width 0.2535) puts its lowest feet on flat
    ground with the trunk at 0.307 m, front and rear on average within 2 mm, the rear 1.4 cm deeper (a trunk
    pitched about 2 deg nose down); the Go1's home pose stands 2 cm lower (results/recipe/stance_height/)."""
    from synloco.envs.go1_model import FOOT_RADIUS

    lowest = gait_planner[2][..., 2].min(0).values
    heights = FOOT_RADIUS - lowest  # the trunk height at which each foot's lowest point touches the floor
    assert abs(heights.mean().item() - 0.307) < 2e-3
    pitch = np.degrees(np.arctan((heights[2:].mean() - heights[:2].mean()).item() / (2 * kinematics.HIP_X)))
    assert 1.5 < pitch < 2.5
    home = kinematics.foot_positions(torch.tensor(kinematics.HOME_POSE)[None])[0, :, 2]
    assert heights.min().item() - (FOOT_RADIUS - home.max().item()) > 0.01  # the home pose: 0.288 m


def test_the_planned_stance_dips_3_to_4_cm_under_the_floor_of_the_0_27_m_trunk(gait_planner):
    """recipe=synloco's gait-phase planner: where a foot sweeps back (its stance), its median height lies
    0.3-1.1 cm under a foot on flat ground below the 0.27 m trunk (reward.base_height_target), the front's 5 mm,
    the rear's 1 cm; its lowest points lie 2.5-4.5 cm under it (the foot-position term's ``foot_position_floor``)."""
    from synloco.envs.go1_model import FOOT_RADIUS

    cfg, _, feet = gait_planner
    floor = -(cfg.reward.base_height_target - FOOT_RADIUS)
    assert floor == pytest.approx(-0.247)
    back = _sweeps_back(feet)
    for leg in range(4):
        stance_z = feet[back[:, leg], leg, 2]
        assert 0.003 < floor - stance_z.median().item() < 0.011
        assert 0.025 < floor - stance_z.min().item() < 0.045


def test_the_swing_contact_heights_flag_a_third_of_the_front_cycle_and_half_of_the_rear(gait_planner):
    """recipe=synloco's gait-phase planner: its mid heights (CPGNetwork.swing_heights) put a front foot's plan above
    the threshold for 33 % of the cycle and a rear foot's for 47 %, 30 % of the rear's backward sweep included."""
    _, net, feet = gait_planner
    above = feet[..., 2] > torch.tensor(net.swing_heights())
    back = _sweeps_back(feet)
    share = above.float().mean(0)
    torch.testing.assert_close(share, torch.tensor([0.33, 0.33, 0.47, 0.47]), atol=0.011, rtol=0)
    rear_push_off = torch.stack([above[back[:, leg], leg].float().mean() for leg in (2, 3)])
    torch.testing.assert_close(rear_push_off, torch.tensor([0.30, 0.30]), atol=0.011, rtol=0)


def test_the_floored_feet_move_forward_on_the_floor_next_to_their_stance(gait_planner):
    """recipe=synloco's gait-phase planner, its targets floored at -0.247 m (reward.foot_position_floor): a rear
    foot's plan moves forward for half the cycle and a front one's for 40 %, but the clone's paths are arcs lowest
    under the body centre: the first 26 % of a front foot's forward sweep and the last 36 % of a rear one's lie
    under the floor. The floored target moves forward on the floor there, 5 cm after a front foot's stance and 8 cm
    before a rear one's."""
    cfg, _, feet = gait_planner
    floor = cfg.reward.foot_position_floor
    assert floor == pytest.approx(-0.247)
    forward = ~_sweeps_back(feet)
    on_floor = feet[..., 2] <= floor
    torch.testing.assert_close(forward.float().mean(0), torch.tensor([0.40, 0.40, 0.50, 0.50]), atol=0.011, rtol=0)
    share = torch.stack([on_floor[forward[:, leg], leg].float().mean() for leg in range(4)])
    torch.testing.assert_close(share, torch.tensor([0.26, 0.26, 0.36, 0.36]), atol=0.011, rtol=0)
    reach = [feet[forward[:, leg] & on_floor[:, leg], leg, 0] for leg in range(4)]
    torch.testing.assert_close(torch.stack([x.max() - x.min() for x in reach]), torch.tensor([0.05, 0.05, 0.082, 0.082]),
                               atol=0.005, rtol=0)
