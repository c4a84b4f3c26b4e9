"""Training: every experiment composes and trains a few iterations; resume is exact."""

import math
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from torchrl.envs.utils import check_env_specs

import synloco.train as T
from synloco.checkpoint import CheckpointError
from synloco.config import policy_config
from synloco.rewards.compose import RewardComposer

CONF = str(Path(__file__).resolve().parents[1] / "conf")
EXPERIMENTS = sorted(p.stem for p in Path(CONF, "experiment").glob("*.yaml"))
TINY = ["algo.num_envs=8", "algo.steps_per_env=8", "algo.num_minibatches=2", "algo.epochs=1",
        "algo.iterations=2", "logger.mode=disabled", "logger.progress=false", "torch_threads=1",
        "env.nthread=1", "checkpoint_every=0"]
# the config's values for the whole run (the synloco recipe's first phase turns the push curriculum off)
FIXED = [*TINY, "recipe=none"]


def _cfg(*overrides):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        return compose("config", overrides=list(overrides))


def test_experiment_registry_is_complete():
    assert {"synloco", "ablation_no_cpg", "ablation_no_bc"} <= set(EXPERIMENTS)


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_experiment_composes_instantiates_and_trains(experiment, tmp_path):
    cfg = _cfg(f"+experiment={experiment}", *TINY, f"run_dir={tmp_path}")
    assert cfg.name == experiment
    planner = T.make_planner(cfg)
    assert (planner is None) == (experiment in ("ablation_no_cpg", "anchor_legged_gym"))
    check_env_specs(T.make_env(cfg, planner, num_envs=2))
    summary = T.train(cfg)
    hist = summary["history"]
    assert len(hist) == 2 and summary["frames"] == 2 * 8 * 8
    for name in OmegaConf.to_container(cfg.reward.terms):
        assert f"reward/{name}" in hist[-1]
    for key in ("train/lr", "train/kl", "train/loss_objective", "time/collect_fps", "train/lin_vel_error",
                "train/vx_command_slope"):
        assert torch.isfinite(torch.tensor(hist[-1][key])), key
    assert (tmp_path / "checkpoint_last.pt").is_file() and (tmp_path / "config.yaml").is_file()
    assert len((tmp_path / "metrics.jsonl").read_text().splitlines()) == 2


def test_no_cpg_observation_is_smaller():
    from synloco.modules.policy import POLICY_INPUT, make_actor_critic

    sizes = {}
    for exp in ("synloco", "ablation_no_cpg"):
        cfg = _cfg(f"+experiment={exp}", *TINY)
        planner = T.make_planner(cfg)
        env = T.make_env(cfg, planner, num_envs=2)
        policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
        td = policy(env.reset())
        sizes[exp] = td[POLICY_INPUT].shape[-1]
        assert td["action"].shape == (2, 12)
    assert sizes == {"synloco": 49 + 2 + 12, "ablation_no_cpg": 49}


def test_command_slope_by_hand():
    cmd = torch.tensor([-1.0, 0.0, 1.0, 2.0])
    assert T.command_slope(cmd, 0.5 * cmd + 3.0) == pytest.approx(0.5)
    assert T.command_slope(cmd, torch.tensor([1.0, -1.0, -1.0, 1.0])) == pytest.approx(0.0)  # ignores it
    assert math.isnan(T.command_slope(torch.ones(4), cmd))


def test_critic_sees_the_trunk_velocity_the_actor_does_not():
    from synloco.modules.policy import CRITIC_INPUT, POLICY_INPUT, make_actor_critic

    widths = {}
    for privileged in ("[base_lin_vel]", "[]"):
        cfg = _cfg(*TINY, f"policy.critic_privileged={privileged}")
        planner = T.make_planner(cfg)
        env = T.make_env(cfg, planner, num_envs=2)
        policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
        td = critic(policy(env.reset()))
        widths[privileged] = (td[POLICY_INPUT].shape[-1], td[CRITIC_INPUT].shape[-1])
        if privileged != "[]":  # the last 3 critic inputs are 2 x the body-frame trunk velocity
            torch.testing.assert_close(td[CRITIC_INPUT][:, -3:], 2.0 * td["base_lin_vel"])
    assert widths == {"[base_lin_vel]": (63, 66), "[]": (63, 63)}
    cfg = _cfg("+experiment=synloco_linvel", *TINY)  # the actor reads it too (not the paper's policy)
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner, num_envs=2)
    policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
    td = critic(policy(env.reset()))
    assert (td[POLICY_INPUT].shape[-1], td[CRITIC_INPUT].shape[-1]) == (66, 66)
    torch.testing.assert_close(td[POLICY_INPUT][:, -3:], 2.0 * td["base_lin_vel"])
    bad = _cfg(*TINY, "policy.critic_privileged=[base_lin_vell]")
    with pytest.raises(ValueError, match="Unknown critic_privileged.*base_lin_vel"):
        make_actor_critic(T.make_env(bad, None, num_envs=2), policy_config(bad.policy), None)
    bad = _cfg(*TINY, "policy.actor_privileged=[base_lin_vell]")
    with pytest.raises(ValueError, match="Unknown actor_privileged.*base_lin_vel"):
        make_actor_critic(T.make_env(bad, None, num_envs=2), policy_config(bad.policy), None)


def test_untrained_planner_plays_the_default_pose():
    from synloco.envs.go1_model import DEFAULT_JOINT_POS

    planner = T.make_planner(_cfg("+experiment=ablation_no_bc"))
    states = planner.network.cycle_states(torch.linspace(0, 1, 50))
    q = planner.network(states)
    assert (q - torch.as_tensor(DEFAULT_JOINT_POS, dtype=torch.float32)).abs().max() < 0.02


def test_resume_gives_the_same_metrics_as_an_uninterrupted_run(tmp_path):
    import gzip
    import shutil

    full = T.train(_cfg(*TINY, "algo.iterations=4", f"run_dir={tmp_path / 'full'}"))["history"]
    T.train(_cfg(*TINY, "algo.iterations=2", f"run_dir={tmp_path / 'a'}"))
    with open(tmp_path / "a" / "checkpoint_last.pt", "rb") as src, gzip.open(tmp_path / "a.pt.gz", "wb") as dst:
        shutil.copyfileobj(src, dst)  # a compressed checkpoint resumes the same
    rest = T.train(_cfg(*TINY, "algo.iterations=4", f"run_dir={tmp_path / 'b'}",
                        f"resume={tmp_path / 'a.pt.gz'}"))["history"]
    assert [h["train/iteration"] for h in rest] == [3, 4]
    for a, b in zip(full[2:], rest):
        for key in a:
            if not key.startswith("time/"):
                assert a[key] == b[key] or (a[key] != a[key] and b[key] != b[key]), key


def test_resume_trains_with_the_pushes_the_config_asks_for(tmp_path, capsys):
    """The checkpoint's env state holds the pushes it trained with; a resumed run that changes them must get
    the new ones, and say so, not silently keep the checkpoint's."""
    T.train(_cfg(*FIXED, "curriculum=none", f"run_dir={tmp_path / 'a'}"))
    ckpt = f"resume={tmp_path / 'a' / 'checkpoint_last.pt'}"
    same = T.train(_cfg(*FIXED, "curriculum=none", "algo.iterations=3", f"run_dir={tmp_path / 'b'}", ckpt))["history"]
    assert [(h["train/push_interval_s"], h["train/push_max_vel"]) for h in same] == [(15.0, 1.8)]
    assert "pushes:" not in capsys.readouterr().out
    hist = T.train(_cfg(*FIXED, "curriculum=none", "algo.iterations=4", "env.task.push_interval_s=2.5", "env.task.push_max_vel=2.2",
                        f"run_dir={tmp_path / 'c'}", ckpt))["history"]
    assert [(h["train/push_interval_s"], h["train/push_max_vel"]) for h in hist] == [(2.5, 2.2)] * 2
    assert "pushes: every 2.5 s up to 2.2 m/s (the checkpoint's env trained with every 15 s up to 1.8 m/s)" in (
        capsys.readouterr().out)
    curriculum = T.train(_cfg(*FIXED, "algo.iterations=3", "curriculum=impulse", "env.task.push_interval_s=2.5",
                              f"run_dir={tmp_path / 'd'}", ckpt))["history"]
    assert curriculum[0]["train/push_interval_s"] == 15.0  # the curriculum's start, not the config's


def test_only_positive_reward_is_off_by_default_and_reaches_the_env():
    for overrides, expected in (((), False), (("reward.only_positive=true",), True)):
        cfg = _cfg("+experiment=synloco", *overrides)
        env = T.make_env(cfg, None, num_envs=2)
        composer = next(t for t in env.transform if isinstance(t, RewardComposer))
        assert cfg.reward.only_positive is expected and composer.only_positive is expected


def test_noise_std_cap_holds_from_the_first_collection(tmp_path):
    hist = T.train(_cfg(*TINY, "algo.noise_std_max=0.4", "algo.entropy_coef=1.0", f"run_dir={tmp_path}"))["history"]
    # the init std is 1.0 and a strong entropy bonus pushes it up: the cap alone holds it at 0.4
    assert [h["train/action_std"] for h in hist] == pytest.approx([0.4, 0.4], abs=1e-6)
    with pytest.raises(ValueError, match="noise_std_max"):
        T.train(_cfg(*TINY, "algo.noise_std_max=0.0", f"run_dir={tmp_path}"))


def test_logged_pushes_are_the_ones_in_force(tmp_path):
    """With the curriculum off the env's own push setting holds, and the log says so, not the curriculum's
    unused start value (15 s)."""
    hist = T.train(_cfg(*FIXED, "curriculum=none", "env.task.push_interval_s=5.0", "env.task.push_max_vel=1.2",
                        f"run_dir={tmp_path}"))["history"]
    assert [(h["train/push_interval_s"], h["train/push_max_vel"]) for h in hist] == [(5.0, 1.2)] * 2
    hist = T.train(_cfg(*FIXED, "curriculum.start_interval_s=12.0", f"run_dir={tmp_path}/on"))["history"]
    assert hist[0]["train/push_interval_s"] == pytest.approx(12.0)


def test_adaptive_lr_rule():
    algo = OmegaConf.create({"desired_kl": 0.01, "lr_min": 1e-5, "lr_max": 1e-2})
    assert T.adapt_lr(1e-3, 0.03, algo) == pytest.approx(1e-3 / 1.5)
    assert T.adapt_lr(1e-3, 0.004, algo) == pytest.approx(1.5e-3)
    assert T.adapt_lr(1e-3, 0.01, algo) == 1e-3
    assert T.adapt_lr(1e-5, 1.0, algo) == 1e-5 and T.adapt_lr(1e-2, 0.0, algo) == 1e-2


def test_gaussian_kl_matches_torch():
    d = torch.distributions
    l0, s0, l1, s1 = torch.randn(5, 12), torch.rand(5, 12) + 0.1, torch.randn(5, 12), torch.rand(5, 12) + 0.1
    ref = d.kl_divergence(d.Normal(l0, s0), d.Normal(l1, s1)).sum(-1)
    torch.testing.assert_close(T.gaussian_kl(l0, s0, l1, s1), ref)


def test_curriculum_promotes_only_above_threshold():
    cfg = OmegaConf.create({"enabled": True, "threshold": 0.7, "interval_factor": 0.5, "vel_step": 0.5,
                            "min_interval_s": 5.0, "max_vel": 2.5})
    c = T.ImpulseCurriculum(15.0, 1.8)
    assert not c.update(0.69, cfg) and (c.interval_s, c.max_vel) == (15.0, 1.8)
    assert c.update(0.71, cfg) and (c.interval_s, c.max_vel, c.level) == (7.5, 2.3, 1)
    assert c.update(0.9, cfg) and (c.interval_s, c.max_vel) == (5.0, 2.5)
    assert not c.update(0.9, cfg)


@pytest.mark.parametrize("overrides,match", [
    (["+experiment=nope"], "ablation_no_cpg"),
    (["algo.num_envs=abc"], "num_envs"),
    (["algo.num_env=3"], "num_env"),
])
def test_bad_overrides_fail_at_composition(overrides, match):
    with pytest.raises(Exception, match=match):
        _cfg(*overrides)


def test_unknown_reward_term_fails_fast(tmp_path):
    cfg = _cfg(*TINY, "+reward.terms.tracking_lin_vell=1.0", f"run_dir={tmp_path}")
    with pytest.raises(ValueError, match="tracking_lin_vell.*tracking_lin_vel"):
        T.train(cfg)


def test_bad_checkpoints_get_clear_errors(tmp_path):
    cfg = _cfg(*TINY, f"run_dir={tmp_path / 'run'}")
    with pytest.raises(CheckpointError, match="does not exist"):
        T.train(_cfg(*TINY, f"resume={tmp_path / 'missing.pt'}"))
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="corrupt"):
        T.train(_cfg(*TINY, f"resume={corrupt}"))
    T.train(cfg)
    last = tmp_path / "run" / "checkpoint_last.pt"
    with pytest.raises(CheckpointError, match="experiment 'synloco'"):
        T.train(_cfg("+experiment=ablation_no_cpg", *TINY, "algo.iterations=4", f"resume={last}"))
    with pytest.raises(CheckpointError, match="8 envs"):
        T.train(_cfg(*TINY, "algo.num_envs=4", "algo.iterations=4", f"resume={last}"))
    with pytest.raises(CheckpointError, match="shape"):
        T.train(_cfg(*TINY, "algo.iterations=4", "policy.planner_signal=[oscillator]", f"resume={last}"))


def test_wandb_offline_run_writes_its_files(tmp_path):
    cfg = _cfg(*TINY, "algo.iterations=1", "logger.mode=offline", f"run_dir={tmp_path}")
    T.train(cfg)
    assert list((tmp_path / "wandb").glob("offline-run-*")), "no offline wandb run written"


def test_release_checkpoint_loads_for_acting_but_not_for_resume(tmp_path):
    from synloco.checkpoint import export_release
    from synloco.policy_io import load_policy

    T.train(_cfg(*TINY, f"run_dir={tmp_path / 'run'}"))
    full = tmp_path / "run" / "checkpoint_last.pt"
    small = export_release(full, tmp_path / "release.pt")
    assert small.stat().st_size < full.stat().st_size
    a, b = load_policy(full), load_policy(small)
    for pa, pb in zip(a.actor.parameters(), b.actor.parameters()):
        assert torch.equal(pa, pb)
    with pytest.raises(CheckpointError, match="release policy"):
        T.train(_cfg(*TINY, "algo.iterations=4", f"resume={small}"))


def test_sigterm_finishes_the_iteration_and_checkpoints(tmp_path):
    """A stopped run writes checkpoint_last.pt at the iteration it reached; resume continues it."""
    import os
    import signal
    import time

    cmd = [sys.executable, "-m", "synloco.train", *TINY, "algo.iterations=100000", f"run_dir={tmp_path}"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    metrics = tmp_path / "metrics.jsonl"
    deadline = time.time() + 120
    while time.time() < deadline and not (metrics.exists() and len(metrics.read_text().splitlines()) >= 2):
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err[-2000:]
    done = len(metrics.read_text().splitlines())
    from synloco.checkpoint import read_checkpoint

    assert read_checkpoint(tmp_path / "checkpoint_last.pt")["iteration"] == done


def test_warm_start_adds_an_input_without_changing_the_policy(tiny_policy, tmp_path):
    """init_from: the synloco networks start a synloco_linvel run; the new velocity inputs start at
    zero weight, so the actor's mean is the checkpoint's whatever the velocity."""
    from synloco.checkpoint import load_networks, read_checkpoint, warm_start
    from synloco.modules.policy import POLICY_INPUT, input_layout, make_actor_critic

    src = tiny_policy("synloco")
    cfg = _cfg("+experiment=synloco_linvel", *TINY, f"init_from={src}")
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner, num_envs=2)
    policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
    loss = T.ClipPPOLoss(actor, critic)
    padded = T.init_networks(cfg, loss, True)
    assert padded == ["actor_network_params.module.0.module.2.module.net.0.weight"]  # the actor's first layer
    assert loss.state_dict()[padded[0]].shape[-1] == 66 and (loss.state_dict()[padded[0]][:, 63:] == 0).all()
    old_cfg = _cfg(*TINY)
    old_env = T.make_env(old_cfg, planner, num_envs=2)
    _, old_actor, old_critic = make_actor_critic(old_env, policy_config(old_cfg.policy), planner)
    old_loss = T.ClipPPOLoss(old_actor, old_critic)
    load_networks(read_checkpoint(src), old_loss, src)
    td = actor(env.reset())
    td2 = td.clone()
    td2["base_lin_vel"] = td2["base_lin_vel"] + torch.tensor([1.0, -2.0, 0.5])
    assert td[POLICY_INPUT].shape[-1] == 66
    ref = old_actor(td.clone().exclude("loc", "scale", "action"))
    torch.testing.assert_close(actor(td2)["loc"], ref["loc"])  # the velocity has no effect yet
    torch.testing.assert_close(critic(td.clone())["state_value"], old_critic(td.clone())["state_value"])
    # leg_velocity joins the actor's and, after the trunk velocity, the critic's input: both first layers grow
    leg = _cfg("+experiment=synloco_legvel", *TINY, f"init_from={src}")
    _, leg_actor, leg_critic = make_actor_critic(T.make_env(leg, planner, num_envs=2), policy_config(leg.policy),
                                                 planner)
    assert [k.split("_params")[0] for k in T.init_networks(leg, T.ClipPPOLoss(leg_actor, leg_critic), True)] \
        == ["actor_network", "critic_network"]
    # a run trains from it; the wrong way round (an input removed) is refused
    out = T.train(_cfg("+experiment=synloco_linvel", *TINY, f"init_from={src}", f"run_dir={tmp_path / 'w'}"))
    assert out["history"][0]["train/iteration"] == 1
    with pytest.raises(CheckpointError, match="not a prefix"):
        warm_start(read_checkpoint(out["checkpoint"]), old_loss, input_layout(policy_config(cfg.policy), True),
                   input_layout(policy_config(old_cfg.policy), True))
    with pytest.raises(CheckpointError, match="planner on"):
        T.train(_cfg("+experiment=ablation_no_cpg", *TINY, f"init_from={src}", f"run_dir={tmp_path / 'n'}"))
    with pytest.raises(ValueError, match="give one of them"):
        T.train(_cfg(*TINY, f"init_from={src}", f"resume={src}", f"run_dir={tmp_path / 'r'}"))


def test_termination_term_marks_exactly_the_falls_of_the_go1_env():
    cfg = _cfg("+experiment=synloco", "+reward.terms.termination=-200", "env.task.episode_length_s=1.0")
    env = T.make_env(cfg, T.make_planner(cfg), num_envs=4)
    check_env_specs(env)
    torch.manual_seed(0)
    nxt = env.rollout(300, break_when_any_done=False)["next"]  # random residuals: the robots fall
    term, fell = nxt["reward_terms", "termination"], nxt["terminated"]
    assert fell.sum() > 0 and torch.equal(term.bool(), fell)
    assert nxt["truncated"].any() and not term[nxt["truncated"]].any()  # the time limit is not a fall


def test_swing_contact_takes_its_thresholds_from_the_planner():
    from synloco.rewards import SwingContact

    cfg = _cfg("+experiment=synloco", "+reward.terms.swing_contact=-0.5", "planner.stance_width=0.2535")
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner, num_envs=2)
    composer = next(t for t in env.transform if isinstance(t, RewardComposer))
    term = composer.terms["swing_contact"]
    assert isinstance(term, SwingContact)
    torch.testing.assert_close(term.swing_z, torch.tensor(planner.network.swing_heights()))
    with pytest.raises(ValueError, match="'swing_contact' needs the planner"):
        T.make_env(_cfg("+experiment=ablation_no_cpg", "+reward.terms.swing_contact=-0.5"), None, num_envs=2)


def test_progress_fields_show_a_dash_where_there_is_no_value_yet():
    """Before the first episode ends there is no return or length: the bar shows "-", not nan."""
    early = T.progress_fields({"reward/tracking_lin_vel": 0.183, "train/episode_return": float("nan")}, 3984.4)
    assert early == {"ret": "-", "len": "-", "track": "0.18", "resp": "-", "fps": "3984"}
    later = T.progress_fields({"train/episode_return": 12.345, "train/episode_length": 933.2,
                               "reward/tracking_lin_vel": 0.8, "train/vx_command_slope": 0.92}, 100.0)
    assert later == {"ret": "12.35", "len": "933", "track": "0.80", "resp": "0.92", "fps": "100"}


def test_resuming_a_finished_run_says_which_value_to_set(tmp_path):
    """algo.iterations is the total to reach: resuming a run at its last iteration names the value that
    trains further instead of failing without a way out."""
    T.train(_cfg(*TINY, f"run_dir={tmp_path / 'a'}"))
    with pytest.raises(CheckpointError, match=r"set it above 2, e.g. algo.iterations=1002"):
        T.train(_cfg(*TINY, f"resume={tmp_path / 'a' / 'checkpoint_last.pt'}", f"run_dir={tmp_path / 'b'}"))
