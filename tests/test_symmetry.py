"""The left-right mirror maps (synloco.modules.symmetry) on real Go1 physics, and the mirror loss (train.symmetry_loss)."""

import math
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from torch import nn

import synloco.train as T
from conftest import TINY
from synloco import keys as K
from synloco.envs.batched import Go1Env
from synloco.envs.task import TaskConfig
from synloco.modules.policy import GaussianHead
from synloco.modules.symmetry import BLOCKS, action_mirror, input_mirror, observation_mirror

CONF = str(Path(__file__).resolve().parents[1] / "conf")


def _mirrored_pair(seed=1):
    """Two robots, the second the first's mirror image in the xz plane, with mirrored commands and last action."""
    env = Go1Env(num_envs=2, task=TaskConfig(noise=False, randomize=False, push_interval_s=0), seed=0)
    td = env.reset()
    t, b = env.task, env.task.backend
    rng = np.random.default_rng(seed)
    m = action_mirror().double().numpy()
    q, v = b.qpos[0].copy(), rng.normal(scale=0.3, size=b.qvel.shape[1])
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    q[0:3], q[3:7] = [0.1, 0.05, 0.28], [np.cos(0.05), *(np.sin(0.05) * axis)]  # tilted 0.1 rad
    q[7:19] = t.default_q + rng.normal(scale=0.1, size=12)
    qm, vm = q.copy(), v.copy()
    qm[1], qm[3:7], qm[7:19] = -q[1], q[3:7] * [1, -1, 1, -1], m @ q[7:19]  # y, orientation, joints
    vm[1], vm[3:6], vm[6:18] = -v[1], v[3:6] * [-1, 1, -1], m @ v[6:18]  # v_y, body angular velocity, joints
    b.qpos[:], b.qvel[:] = np.stack([q, qm]), np.stack([v, vm])
    t.commands[:] = [[0.5, 0.2, -0.3], [0.5, -0.2, 0.3]]
    a = rng.normal(scale=0.5, size=12)
    t.last_action[:] = np.stack([a, m @ a])
    b.forward(np.arange(2))
    t._compute_features()
    t.features[K.COMMANDS] = t.commands.copy()
    return env, td, rng, m


def test_a_mirrored_go1_sees_the_mirrored_observation_and_stays_mirrored_under_mirrored_actions():
    env, td, rng, m = _mirrored_pair()
    s = observation_mirror().double().numpy()
    obs = env.task.observation().astype(np.float64)
    assert obs[0, 33:37].tolist() != obs[1, 33:37].tolist()  # one foot off the floor: the contacts swap legs
    np.testing.assert_allclose(obs[1], s @ obs[0], atol=1e-6)  # the map is the state's own mirror image
    env._obs[...] = obs
    for _ in range(25):  # 0.5 s of physics: the Go1 model is mirror-symmetric (to its contact solver)
        a = rng.normal(scale=0.5, size=12)
        td = env.step(td.set("action", torch.tensor(np.stack([a, m @ a]), dtype=torch.float32)))["next"]
        o = td[K.OBSERVATION].double().numpy()
        assert np.abs(o[1] - s @ o[0]).max() < 0.05
    assert not td["done"].any()


@pytest.mark.parametrize("block", sorted(BLOCKS))
def test_every_mirror_is_a_signed_permutation_and_its_own_inverse(block):
    s = BLOCKS[block]()
    assert torch.equal(s @ s, torch.eye(len(s)))
    assert torch.equal(s.abs().sum(0), torch.ones(len(s))) and torch.equal(s.abs().sum(1), torch.ones(len(s)))


def test_the_mirror_of_an_input_follows_its_blocks_and_names_an_unknown_one():
    s = input_mirror([K.OBSERVATION, "oscillator", "q_cpg"])
    assert s.shape == (49 + 2 + 12, 49 + 2 + 12)
    assert torch.equal(s[49:51, 49:51], -torch.eye(2))  # o -> -o: half a cycle on
    x = torch.zeros(63)
    x[1], x[2], x[3] = 0.4, 0.7, 0.2  # v*_y, w*_z, w_x
    assert (x @ s.T)[1:4].tolist() == pytest.approx([-0.4, -0.7, -0.2])
    with pytest.raises(ValueError, match="valid blocks"):
        input_mirror([K.OBSERVATION, "base_lin_velocity"])


def test_symmetry_loss_by_hand_is_zero_for_an_equivariant_actor():
    torch.manual_seed(0)
    s, m = input_mirror([K.OBSERVATION]), action_mirror()
    w0 = torch.randn(12, 49)
    x = torch.randn(64, 49)

    def head(weight):
        net = nn.Linear(49, 12, bias=False)
        net.weight.data.copy_(weight)
        return GaussianHead(net, 12, 1.0)

    expected = ((x @ s.T @ w0.T - x @ w0.T @ m.T) ** 2).mean()
    assert float(T.symmetry_loss(head(w0), x, s, m).detach()) == pytest.approx(float(expected), rel=1e-5)
    equivariant = 0.5 * (w0 + m @ w0 @ s)  # W S = M W
    assert float(T.symmetry_loss(head(equivariant), x, s, m).detach()) < 1e-10


def _train(*overrides):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        cfg = compose("config", overrides=[o for o in TINY if not o.startswith(("algo.iterations", "algo.epochs"))]
                      + ["algo.iterations=3", "algo.epochs=4", *overrides])
    return T.train(cfg)["history"]


def test_the_mirror_loss_makes_the_actor_more_symmetric(tmp_path):
    free = _train(f"run_dir={tmp_path / 'free'}")
    mirrored = _train(f"run_dir={tmp_path / 'mirrored'}", "algo.symmetry_coef=100.0")
    assert all(h["train/asymmetry"] > 0 for h in free)
    assert mirrored[-1]["train/asymmetry"] < 0.5 * free[-1]["train/asymmetry"]


def test_a_negative_symmetry_coef_is_refused(tmp_path):
    with pytest.raises(ValueError, match="algo.symmetry_coef must be >= 0"):
        _train(f"run_dir={tmp_path}", "algo.symmetry_coef=-1")


def test_a_mirrored_batch_gives_the_networks_the_mirror_of_their_inputs():
    from synloco.config import policy_config
    from synloco.modules.policy import CRITIC_INPUT, POLICY_INPUT, input_layout, make_actor_critic
    from synloco.modules.symmetry import mirror_batch

    with initialize_config_dir(config_dir=CONF, version_base=None):
        cfg = compose("config", overrides=[*TINY, "planner.symmetric=true", "policy.critic_privileged=[base_lin_vel]"])
    torch.manual_seed(0)
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner, num_envs=2)
    policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
    with torch.no_grad():
        flat = env.rollout(6, policy).reshape(-1)  # its first frames start the planner (is_init)
        assert flat[K.IS_INIT].any() and not flat[K.IS_INIT].all()
        mirrored = mirror_batch(flat, planner.init_state)
        orig, mirr = critic(actor(flat.clone())), critic(actor(mirrored.clone()))
    layout = input_layout(policy_config(cfg.policy), True)
    for key, blocks in ((POLICY_INPUT, layout["actor"]), (CRITIC_INPUT, layout["critic"])):
        expected = orig[key] @ input_mirror(blocks).T
        q_cpg = slice(49 + 2, 49 + 2 + 12)  # the symmetric planner's q(-o) = M q(o) to its RBF centres' pairing
        torch.testing.assert_close(mirr[key][:, q_cpg], expected[:, q_cpg], atol=1e-3, rtol=0)
        expected[:, q_cpg] = mirr[key][:, q_cpg]
        torch.testing.assert_close(mirr[key], expected, atol=1e-6, rtol=1e-6)  # the rest exactly
    m = action_mirror()
    assert torch.equal(mirrored["action"], flat["action"] @ m.T)
    assert torch.equal(mirrored["scale"], flat["scale"] @ m.abs().T)
    twice = mirror_batch(mirrored, planner.init_state)
    for key in (K.OBSERVATION, "base_lin_vel", "action", "loc", "scale"):
        assert torch.equal(twice[key], flat[key]), key
    for key in ("advantage", "value_target", "reward"):  # what the frame earned stays
        if key in flat.keys():
            assert torch.equal(mirrored[key], flat[key])


def test_symmetry_augmentation_trains_and_evens_out_the_actor(tmp_path):
    free = _train(f"run_dir={tmp_path / 'free'}")
    augmented = _train(f"run_dir={tmp_path / 'augmented'}", "algo.augment_symmetry=true")
    assert all(math.isfinite(h["train/loss_objective"]) for h in augmented)
    assert augmented[-1]["train/asymmetry"] < 0.25 * free[-1]["train/asymmetry"]  # 0.004 against 0.098


def test_the_mirror_target_is_the_ppo_losss_own_mean():
    """ppo_update hands the mirror loss the PPO loss's own mean (one actor pass fewer per mini-batch): on a
    collected mini-batch it is the actor head's mean on that mini-batch's POLICY_INPUT bit for bit, so the
    mirror loss is the one computed from scratch."""
    from synloco.config import policy_config
    from synloco.modules.policy import POLICY_INPUT, input_layout, make_actor_critic

    with initialize_config_dir(config_dir=CONF, version_base=None):
        cfg = compose("config", overrides=[*TINY, "planner.symmetric=true"])
    torch.manual_seed(0)
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner, num_envs=4)
    policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
    with torch.no_grad():
        data = env.rollout(8, policy)
        T.make_gae(critic, cfg.algo)(data)
    flat = data.exclude("next").reshape(-1)
    mb = flat[torch.randperm(flat.numel())[:16]]
    losses = T.make_loss(actor, critic, cfg.algo)(mb)
    head = next(m for m in actor.modules() if isinstance(m, GaussianHead))
    x = mb[POLICY_INPUT]
    with torch.no_grad():
        assert torch.equal(losses["loc"], head(x)[0])
    s, m = input_mirror(input_layout(policy_config(cfg.policy), True)["actor"]), action_mirror()
    reused = T.symmetry_loss(head, x, s, m, loc=losses["loc"])
    assert reused.requires_grad and torch.equal(reused, T.symmetry_loss(head, x, s, m))
