"""policy.obs_history: the networks also read the observations before the current one (an extension)."""

import pytest
import torch
from hydra import compose, initialize_config_dir

from synloco import keys as K
from synloco.envs.batched import Go1Env
from synloco.envs.task import OBS_DIM
from synloco.modules.policy import GaussianHead, PolicyConfig
from synloco.modules.symmetry import history_mirror, input_mirror, observation_mirror

from conftest import HISTORY, REPO, TINY

H = 3


def _frames(td) -> torch.Tensor:
    return td.get(K.OBSERVATION_HISTORY).reshape(-1, H, OBS_DIM)


def test_the_history_holds_the_observations_before_this_one_oldest_first():
    env = Go1Env(num_envs=3, seed=2, obs_history=H)
    td = env.reset()
    assert env.observation_spec[K.OBSERVATION_HISTORY].shape == (3, H * OBS_DIM)
    seen = [td.get(K.OBSERVATION)]
    for frame in range(H):  # an episode's start: its first observation in every slot
        torch.testing.assert_close(_frames(td)[:, frame], seen[0], rtol=0, atol=0)
    for k in range(1, 6):
        td.set("action", torch.randn(3, 12) * 0.3)
        td = env.step(td)["next"]
        seen.append(td.get(K.OBSERVATION))
        past = [seen[max(0, k - H + j)] for j in range(H)]  # steps k-3, k-2, k-1; the first one before them
        torch.testing.assert_close(_frames(td), torch.stack(past, 1), rtol=0, atol=0)
    # a partial reset refills only the reset robot's history, with its new first observation
    td = env.reset(td.clone().set("_reset", torch.tensor([[True], [False], [False]])))
    first = td.get(K.OBSERVATION)[0]
    td = env.step(td.set("action", torch.randn(3, 12) * 0.3))["next"]
    torch.testing.assert_close(_frames(td)[0], first.expand(H, -1), rtol=0, atol=0)
    torch.testing.assert_close(_frames(td)[1:], torch.stack(seen[-H:], 1)[1:], rtol=0, atol=0)


def test_commands_imposed_at_an_episode_start_are_in_every_frame_and_later_only_in_the_new_one():
    """At a reset each frame is the first observation, which ``set_commands`` rewrites (the actor never saw
    the drawn commands); after a step the frames are the past and keep the commands the actor saw."""
    env = Go1Env(num_envs=2, seed=5, obs_history=H)
    td = env.reset()
    env.set_commands([[0.5, 0.0, 0.0], [1.0, 0.2, -0.5]], td)
    obs = td.get(K.OBSERVATION)
    torch.testing.assert_close(_frames(td), obs[:, None].expand(-1, H, -1), rtol=0, atol=0)
    assert obs[1, :3].tolist() == pytest.approx([2.0, 0.4, -0.125])  # scale_lin_cmd 2, scale_ang 0.25
    td = env.step(td.set("action", torch.zeros(2, 12)))["next"]
    seen = td.get(K.OBSERVATION)[:, :3].clone()
    env.set_commands([[0.0, 0.0, 1.0]] * 2, td)
    torch.testing.assert_close(td.get(K.OBSERVATION)[:, :3], torch.tensor([[0.0, 0.0, 0.25]] * 2))
    torch.testing.assert_close(_frames(td)[:, -1], obs, rtol=0, atol=0)  # the frame before: as it was seen
    torch.testing.assert_close(seen, obs[:, :3], rtol=0, atol=0)


def test_the_saved_state_carries_the_history_and_a_mismatch_is_refused():
    a, b = Go1Env(num_envs=2, seed=4, obs_history=H), Go1Env(num_envs=2, seed=9, obs_history=H)
    td = a.reset()
    for _ in range(4):
        td.set("action", torch.randn(2, 12) * 0.3)
        td = a.step(td)["next"]
    b.reset()
    b.set_sim_state(a.get_sim_state())
    act = torch.randn(2, 12) * 0.3
    out_a, out_b = a.step(td.clone().set("action", act)), b.step(td.clone().set("action", act))
    torch.testing.assert_close(out_b["next", K.OBSERVATION_HISTORY], out_a["next", K.OBSERVATION_HISTORY],
                               rtol=0, atol=0)
    with pytest.raises(ValueError, match=r"3 past observations per robot; this env keeps 0 \(obs_history\)"):
        Go1Env(num_envs=2).set_sim_state(a.get_sim_state())
    with pytest.raises(ValueError, match="obs_history must be an integer >= 0"):
        Go1Env(num_envs=2, obs_history=-1)
    with pytest.raises(ValueError, match="policy.obs_history must be an integer >= 0"):
        PolicyConfig(obs_history=1.5)


def test_the_history_mirrors_frame_by_frame():
    m = history_mirror(H)
    torch.testing.assert_close(m @ m, torch.eye(H * OBS_DIM))
    x = torch.randn(2, H * OBS_DIM)
    per_frame = (x.reshape(2, H, OBS_DIM) @ observation_mirror().T).reshape(2, -1)
    torch.testing.assert_close(x @ m.T, per_frame)
    full = input_mirror([K.OBSERVATION, "oscillator", K.OBSERVATION_HISTORY], obs_history=H)
    assert full.shape == (OBS_DIM + 2 + H * OBS_DIM,) * 2


def test_a_run_with_a_history_trains_evaluates_and_warm_starts(tiny_policy):
    """The real trainer with the mirror loss and the mirrored batch; the networks are 3 x 49 inputs wider; a
    warm start adds a history to a checkpoint without one (zero columns: the same actions) but does not
    resize one."""
    import synloco.evaluate as E
    import synloco.train as T
    from synloco.checkpoint import CheckpointError
    from synloco.config import policy_config
    from synloco.modules.policy import make_actor_critic
    from synloco.policy_io import load_policy, make_eval_env

    assert HISTORY[0] == f"policy.obs_history={H}"
    pol, plain = load_policy(tiny_policy("synloco", *HISTORY)), load_policy(tiny_policy("synloco"))
    heads = [next(m for m in p.actor.modules() if isinstance(m, GaussianHead)) for p in (pol, plain)]
    width = [next(m for m in h.modules() if isinstance(m, torch.nn.Linear)).in_features for h in heads]
    assert width[0] - width[1] == H * OBS_DIM
    env = make_eval_env(pol, 2)
    td = E.act(pol, env.reset())
    assert td[K.OBSERVATION_HISTORY].shape == (2, H * OBS_DIM) and torch.isfinite(td["action"]).all()

    def build(src, h):
        with initialize_config_dir(config_dir=str(REPO / "conf"), version_base=None):
            cfg = compose("config", overrides=["+experiment=synloco", *TINY, f"init_from={src}",
                                               f"policy.obs_history={h}"])
        planner = T.make_planner(cfg)
        env = T.make_env(cfg, planner, num_envs=2)
        _, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
        return cfg, env, actor, T.ClipPPOLoss(actor, critic)

    cfg, env, actor, loss = build(tiny_policy("synloco"), H)
    assert len(T.init_networks(cfg, loss, True)) == 2  # the actor's and the critic's first layers
    td = env.reset()
    actions = actor(td.clone())["loc"]
    td.set(K.OBSERVATION_HISTORY, torch.randn_like(td[K.OBSERVATION_HISTORY]))
    torch.testing.assert_close(actor(td)["loc"], actions)  # the history's weights start at zero
    cfg, _, _, loss = build(tiny_policy("synloco", *HISTORY), H + 1)
    with pytest.raises(CheckpointError, match="reads 3 past observations"):
        T.init_networks(cfg, loss, True)
