"""planner.phase_rate: a 13th action sets the planner's rate (an extension, not in the paper)."""

import math

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tensordict import TensorDict

import synloco.evaluate as E
from synloco import keys as K
from synloco.config import register_configs, validate
from synloco.envs.batched import Go1Env
from synloco.eval import metrics as M
from synloco.modules.checkpoint import load_network
from synloco.modules.planner import PhaseAdvance
from synloco.modules.symmetry import action_mirror

from conftest import REPO


def _advance(net, rate, o, u):
    td = TensorDict({K.CPG_SIGNAL: o, "action": torch.cat([torch.zeros(len(u), 12), u[:, None]], 1)}, [len(u)])
    return PhaseAdvance(net, rate)(td).get(("next", K.CPG_STATE))


def test_the_rate_action_turns_the_planner_by_its_share_of_a_nominal_update():
    """u = 0 is the planner's own update bit for bit; u = +-1 turns it by (1 +- rate) nominal updates,
    and beyond +-1 the action is clipped; the radius is the update's."""
    net = load_network()
    o = net.cycle_states(np.array([0.1, 0.1, 0.1, 0.1, 0.1]))
    u = torch.tensor([0.0, 1.0, -1.0, 3.0, 0.5])
    nxt = _advance(net, 0.5, o, u)
    torch.testing.assert_close(nxt[0], net.step(o[:1])[0], rtol=0, atol=0)
    per_update = 1.0 / net.steps_per_cycle  # of a cycle, on the nearly circular cycle
    turned = (M.planner_phase(nxt.numpy()) - M.planner_phase(o.numpy())) % 1.0
    np.testing.assert_allclose(turned / per_update, [1.0, 1.5, 0.5, 1.5, 1.25], atol=0.02)
    torch.testing.assert_close(nxt.norm(dim=-1), net.step(o).norm(dim=-1))
    with pytest.raises(ValueError, match=r"phase_rate must lie in \(0, 1\)"):
        PhaseAdvance(net, 1.0)


def test_a_held_rate_action_changes_the_gait_frequency():
    """Held at +1 with rate 0.4, one cycle takes T / 1.4 updates."""
    net = load_network()
    o = net.init_state.reshape(1, 2)
    phase, steps = 0.0, 0
    while phase < 1.0:
        nxt = _advance(net, 0.4, o, torch.ones(1))
        phase += float((M.planner_phase(nxt.numpy()) - M.planner_phase(o.numpy()))[0] % 1.0)
        o, steps = nxt, steps + 1
    assert steps == pytest.approx(net.steps_per_cycle / 1.4, abs=1.0)


def test_the_env_declares_the_extra_action_and_steps_as_without_it():
    a, b = Go1Env(num_envs=2, seed=3), Go1Env(num_envs=2, seed=3, extra_actions=1)
    assert a.action_spec.shape[-1] == 12 and b.action_spec.shape[-1] == 13
    ta, tb = a.reset(), b.reset()
    act = torch.randn(2, 12) * 0.3
    ta.set("action", act)
    tb.set("action", torch.cat([act, torch.full((2, 1), 0.7)], 1))
    torch.testing.assert_close(a.step(ta)["next", "observation"], b.step(tb)["next", "observation"], rtol=0, atol=0)
    tb = b.reset()
    tb.set("action", act)
    with pytest.raises(ValueError, match="action has 12 entries; this env takes 13"):
        b.step(tb)


def test_the_mirror_keeps_the_rate_entry():
    m = action_mirror(13)
    torch.testing.assert_close(m @ m, torch.eye(13))
    assert m[12, 12] == 1.0 and m[12, :12].abs().sum() == 0 and m[:12, 12].abs().sum() == 0
    with pytest.raises(ValueError, match="12 joint offsets first"):
        action_mirror(11)


def _train_cfg(*overrides):
    register_configs()
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base=None):
        return compose("config", overrides=list(overrides))


@pytest.mark.parametrize("overrides, match", [
    (["planner.phase_rate=1.0"], r"phase_rate must lie in \[0, 1\)"),
    (["planner.phase_rate=-0.1"], r"phase_rate must lie in \[0, 1\)"),
    (["planner=none", "planner.phase_rate=0.5"], "needs the planner"),
])
def test_bad_rates_are_refused(overrides, match):
    with pytest.raises(ValueError, match=match):
        validate(_train_cfg(*overrides))


def test_a_run_with_the_rate_action_trains_evaluates_and_is_refused_by_the_export(tiny_policy, tmp_path):
    from synloco.export import DeployablePolicy
    from synloco.policy_io import load_policy, make_eval_env

    pol = load_policy(tiny_policy("synloco", "planner.phase_rate=0.5"))
    assert pol.planner.phase_rate == 0.5
    env = make_eval_env(pol, 3)
    td = E.act(pol, env.reset())
    assert td["action"].shape == (3, 13)
    expected = _advance(pol.planner.network, 0.5, td[K.CPG_SIGNAL], td["action"][:, -1])
    torch.testing.assert_close(td["next", K.CPG_STATE], expected)
    out = env.step(td)
    torch.testing.assert_close(out["next", K.CPG_STATE], expected)  # the env carries the policy's next state
    m = E.evaluate(OmegaConf.merge(_eval_cfg(), {"checkpoint": tiny_policy("synloco", "planner.phase_rate=0.5"),
                                                   "out_dir": str(tmp_path)}))["metrics"]
    assert set(m["fixed"]) == {"0.25", "0.5", "0.75", "1"}
    with pytest.raises(ValueError, match=r"sets its planner's rate \(planner.phase_rate=0.5\)"):
        DeployablePolicy.from_loaded(pol)
    assert not math.isnan(m["fixed"]["0.5"]["tracking"]["mean"])
    # the mirror loss and the mirrored batch take the 13th entry along
    mirrored = load_policy(tiny_policy("synloco", "planner.phase_rate=0.5", "algo.symmetry_coef=1.0",
                                       "algo.augment_symmetry=true"))
    assert mirrored.iteration == 1


def _eval_cfg():
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base=None):
        return compose("evaluate", overrides=["quick=true", "protocols=[fixed]", "num_robots=2", "plots=false"])


def test_a_warm_start_appends_the_rate_action_to_a_trained_actor(tiny_policy):
    """init_from a 12-action checkpoint: the actor's first 12 means are the checkpoint's, the rate's is 0
    (the planner's own rate) and its std the config's initial one; a wider hidden layer is refused."""
    import synloco.train as T
    from synloco.checkpoint import CheckpointError, load_networks, read_checkpoint
    from synloco.config import policy_config
    from synloco.modules.policy import make_actor_critic

    from conftest import TINY

    src = tiny_policy("synloco")

    def build(*overrides):
        cfg = _train_cfg("+experiment=synloco", *TINY, f"init_from={src}", *overrides)
        planner = T.make_planner(cfg)
        env = T.make_env(cfg, planner, num_envs=2)
        _, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
        return cfg, env, actor, T.ClipPPOLoss(actor, critic)

    cfg, env, actor, loss = build("planner.phase_rate=0.3")
    padded = T.init_networks(cfg, loss, True)
    assert sorted(k.rsplit(".", 1)[-1] for k in padded) == ["bias", "log_std", "weight"]
    _, _, old_actor, old_loss = build()
    load_networks(read_checkpoint(src), old_loss, src)
    td = env.reset()
    new, old = actor(td.clone()), old_actor(td.clone())
    torch.testing.assert_close(new["loc"][:, :12], old["loc"])
    assert (new["loc"][:, 12] == 0).all()
    torch.testing.assert_close(new["scale"][:, 12], torch.full((2,), float(cfg.policy.init_noise_std)))
    cfg, _, _, loss = build("planner.phase_rate=0.3", "policy.actor_hidden=[600,256,128]")
    with pytest.raises(CheckpointError, match="append actions to the actor's output"):
        T.init_networks(cfg, loss, True)
