"""rsl_rl's PPO on synloco's env (synloco.peers.rsl_rl) and the learning-efficiency benchmark's arithmetic."""

import importlib.util
import os
import signal
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from tensordict import TensorDict

import synloco.train as T
from synloco.checkpoint import CheckpointError
from synloco.config import policy_config
from synloco.modules.policy import CRITIC_INPUT, POLICY_INPUT, make_actor_critic

pytest.importorskip("rsl_rl", reason="the peer extra: pip install -e '.[peer]'")
from synloco.peers.rsl_rl import RslRlGo1Env, rsl_rl_config, train_rsl_rl  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
TINY = ["algo.num_envs=8", "algo.steps_per_env=8", "algo.num_minibatches=2", "algo.epochs=1",
        "algo.iterations=1", "logger.mode=disabled", "logger.progress=false", "torch_threads=1",
        "env.nthread=1", "checkpoint_every=0"]


def _cfg(*overrides):
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base=None):
        return compose("config", overrides=[*TINY, *overrides])


@pytest.mark.parametrize("experiment", ["synloco", "ablation_no_cpg"])
def test_adapter_feeds_rsl_rl_what_synlocos_actor_and_critic_see(experiment):
    cfg = _cfg(f"+experiment={experiment}")
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner)
    vec = RslRlGo1Env(env, planner, policy_config(cfg.policy))
    _, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
    td = vec._td.clone()
    obs = vec.get_observations()
    assert torch.equal(obs["policy"], actor(td)[POLICY_INPUT])
    assert torch.equal(obs["critic"], critic(td)[CRITIC_INPUT])
    assert vec.num_envs == 8 and vec.num_actions == 12


def test_adapter_marks_time_limits_as_time_outs_and_steps_the_planner():
    cfg = _cfg("env.task.episode_length_s=0.1", "env.task.push_interval_s=0")  # 5 policy steps
    planner = T.make_planner(cfg)
    vec = RslRlGo1Env(T.make_env(cfg, planner), planner, policy_config(cfg.policy))
    signals = []
    for step in range(1, 7):
        obs, reward, done, extras = vec.step(torch.zeros(8, 12))
        signals.append(vec._td["cpg_signal"].clone())
        assert reward.shape == (8,) and torch.isfinite(reward).all()
        fell = vec.last_next["terminated"].reshape(-1)
        assert torch.equal(extras["time_outs"], done & ~fell)
        if step == 5:
            assert (done | fell).all() and extras["time_outs"][~fell].all()
        else:
            assert not extras["time_outs"].any()
    assert not torch.allclose(signals[0], signals[1])  # the oscillator advances every step
    assert torch.allclose(signals[4], planner.init_state.expand(8, 2))  # and restarts with each episode


def test_rsl_rl_config_carries_synlocos_ppo_settings():
    cfg = _cfg("algo.lr=3e-4", "algo.epochs=3", "algo.desired_kl=0.02")
    run = rsl_rl_config(cfg)
    alg = run["algorithm"]
    assert (alg["learning_rate"], alg["num_learning_epochs"], alg["desired_kl"]) == (3e-4, 3, 0.02)
    assert run["actor"]["hidden_dims"] == [512, 256, 128] and run["num_steps_per_env"] == 8


@pytest.mark.parametrize("option", ["algo.noise_std_max=0.5", "algo.symmetry_coef=1.0", "algo.augment_symmetry=True"])
def test_rsl_rl_config_refuses_what_rsl_rls_loop_would_leave_out(option):
    with pytest.raises(ValueError, match=f"{option}.*no counterpart in rsl_rl's loop"):
        rsl_rl_config(_cfg(option))


def test_one_rsl_rl_iteration_trains_and_logs_synlocos_metrics():
    cfg = _cfg()
    history = train_rsl_rl(cfg, iterations=2)
    assert [h["train/frames"] for h in history] == [64, 128]
    for key in ("reward/tracking_lin_vel", "train/lin_vel_error", "train/lr", "train/lr_mean", "train/loss_critic"):
        assert torch.isfinite(torch.tensor(history[-1][key])), key
    assert history[-1]["train/lr"] != cfg.algo.lr  # the adaptive rule ran


def test_synlocos_update_is_rsl_rls_on_the_same_batch():
    """From the same weights, on one collected batch with its advantages, and with rsl_rl's mini-batch
    order, synloco's PPO update (torchrl's ClipPPOLoss, synloco.train.ppo_update) and rsl_rl's
    PPO.update take the same steps: the same lr at each, the same critic, and an actor within 0.1 %
    of its change (synloco's std is a log-std parameter, rsl_rl's the std itself)."""
    from rsl_rl.algorithms import PPO

    cfg = _cfg("algo.epochs=3", "algo.minibatch_order=fixed", "algo.precision=float32")
    algo = cfg.algo
    torch.manual_seed(0)
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner)
    policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
    loss_module = T.make_loss(actor, critic, algo)
    gae = T.make_gae(critic, algo)
    data = next(iter(T.Collector(env, policy, frames_per_batch=64, total_frames=64)))
    with torch.no_grad():
        gae(data)
        T.normalize_advantage(data)
    flat = data.exclude("next").reshape(-1)
    with torch.no_grad():
        critic_input = critic(flat.clone())[CRITIC_INPUT]

    vec = RslRlGo1Env(env, planner, policy_config(cfg.policy))
    alg = PPO.construct_algorithm(vec.get_observations(), vec, rsl_rl_config(cfg), "cpu")
    head = next(m for m in actor.modules() if isinstance(m, T.GaussianHead))
    actor_ids = {id(p) for p in actor.parameters()}

    def linears(module, skip=()):
        return [m for m in module.modules() if isinstance(m, torch.nn.Linear) and id(m.weight) not in skip]

    pairs = {"actor": list(zip(linears(head.net), linears(alg.actor))),
             "critic": list(zip(linears(critic, actor_ids), linears(alg.critic)))}
    with torch.no_grad():
        for ours, theirs in pairs["actor"] + pairs["critic"]:
            theirs.weight.copy_(ours.weight)
            theirs.bias.copy_(ours.bias)
        alg.actor.distribution.std_param.copy_(head.log_std.exp())
    before = {k: [o.weight.detach().clone() for o, _ in v] for k, v in pairs.items()}

    st = alg.storage  # the batch in rsl_rl's storage, frame for frame in synloco's order

    def rows(x):
        return x.reshape(st.num_transitions_per_env, st.num_envs, *x.shape[1:])

    st.observations = TensorDict({"policy": rows(flat[POLICY_INPUT]), "critic": rows(critic_input)},
                                 batch_size=[st.num_transitions_per_env, st.num_envs])
    st.actions, st.values = rows(flat["action"]), rows(flat["state_value"])
    st.returns, st.advantages = rows(flat["value_target"]), rows(flat["advantage"])
    st.actions_log_prob = rows(flat["action_log_prob"].unsqueeze(-1))
    st.distribution_params = (rows(flat["loc"]), rows(flat["scale"]))
    lrs = {"rsl_rl": [], "synloco": []}
    alg.optimizer.register_step_pre_hook(lambda opt, *_: lrs["rsl_rl"].append(opt.param_groups[0]["lr"]))
    optim = torch.optim.Adam(loss_module.parameters(), lr=algo.lr)
    optim.register_step_pre_hook(lambda opt, *_: lrs["synloco"].append(opt.param_groups[0]["lr"]))

    torch.manual_seed(1)
    alg.update()
    torch.manual_seed(1)  # the same permutation
    batches = T.minibatches(64, 64 // algo.num_minibatches, algo.epochs, algo.minibatch_order)
    T.ppo_update(flat, batches, loss_module, optim, actor, critic, algo.lr, algo, (None, None))

    assert len(lrs["synloco"]) == 6 and lrs["synloco"] == pytest.approx(lrs["rsl_rl"], rel=1e-12)
    assert lrs["synloco"][-1] != algo.lr  # the rule moved it
    for net, tol in (("actor", 1e-3), ("critic", 1e-5)):
        for (ours, theirs), w0 in zip(pairs[net], before[net]):
            moved = float((ours.weight.detach() - w0).abs().max())
            assert moved > 1e-3, net
            assert float((ours.weight - theirs.weight).detach().abs().max()) <= tol * moved, net
    assert torch.allclose(head.log_std.exp(), alg.actor.distribution.std_param, rtol=1e-5)


def _bench():
    spec = importlib.util.spec_from_file_location("learning_efficiency", REPO / "benchmarks" / "learning_efficiency.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_steps_to_criterion_by_hand():
    b = _bench()
    errors = [0.8, 0.6, 0.4, 0.3, 0.2, 0.1]
    hist = [{"train/lin_vel_error": e, "train/frames": 100 * (i + 1)} for i, e in enumerate(errors)]
    # window 2: averages 0.8, 0.7, 0.5, 0.35, 0.25, 0.15
    assert b.steps_to_reach(hist, 0.36, 2) == 400
    assert b.steps_to_reach(hist, 0.25, 2) == 600
    assert b.steps_to_reach(hist, 0.1, 2) is None
    runs = {("synloco", 0): hist, ("rsl_rl", 0): hist[:1] + [dict(h, **{"train/lin_vel_error": 0.9})
                                                            for h in hist[1:]]}
    table = b.summarise(runs, [0.36], 2)
    assert table["ratio"]["0.36"]["ratio"] == pytest.approx(400 / 600)  # rsl_rl never reaches it: its budget
    assert table["ratio"]["0.36"]["reached"] == {"synloco": True, "rsl_rl": False}


def test_no_ratio_when_neither_loop_reaches_the_criterion_and_gzip_logs_replot(tmp_path):
    import gzip
    import json

    b = _bench()
    flat = [{"train/lin_vel_error": 0.8, "train/frames": 100 * (i + 1), "train/lr": 1e-3} for i in range(4)]
    table = b.summarise({("synloco", 0): flat, ("rsl_rl", 0): flat}, [0.5], 2)
    assert table["ratio"]["0.5"]["ratio"] is None
    assert "reached by neither loop" in b.report(table)
    for loop in b.LOOPS:
        (tmp_path / f"metrics_{loop}_s3.jsonl.gz").write_bytes(
            gzip.compress("\n".join(json.dumps(h) for h in flat).encode()))
    (tmp_path / "summary.json").write_text(json.dumps({"command": "the command that made it"}))
    table = b.main(["--replot", "--out", str(tmp_path), "--criteria", "0.5", "--window", "2"])
    assert set(table["runs"]) == {"synloco_s3", "rsl_rl_s3"} and table["command"] == "the command that made it"
    assert (tmp_path / "learning_efficiency.png").stat().st_size > 10_000


def test_a_replot_of_runs_named_by_a_study_plots_each_name(tmp_path):
    import json

    b = _bench()
    flat = [{"train/lin_vel_error": 0.8 - 0.1 * i, "train/frames": 100 * (i + 1), "train/lr": 1e-3} for i in range(4)]
    for name in ("floor", "no_floor"):  # names outside LOOPS, as results/recipe/paper_commands/lr_floor/ has
        (tmp_path / f"metrics_{name}_s0.jsonl").write_text("\n".join(json.dumps(h) for h in flat))
    table = b.main(["--replot", "--out", str(tmp_path), "--criteria", "0.65", "--window", "1"])
    assert set(table["runs"]) == {"floor_s0", "no_floor_s0"}
    assert table["runs"]["floor_s0"]["steps_to"]["0.65"] == 300
    assert (tmp_path / "learning_efficiency.png").stat().st_size > 10_000


def _precision_bench():
    sys.path.insert(0, str(REPO / "benchmarks"))
    spec = importlib.util.spec_from_file_location("precision_bench", REPO / "benchmarks" / "precision.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_precision_summary_by_hand_and_replot(tmp_path):
    import json

    b = _precision_bench()

    def hist(err, seconds):  # 3 iterations; the last window (2) averages the last two errors
        return [{"train/lin_vel_error": e, "train/ang_vel_error": 0.5, "train/vx_command_slope": 0.1,
                 "train/action_std": 1.0, "time/iteration_s": seconds, "train/frames": 100 * (i + 1)}
                for i, e in enumerate(err)]

    runs = {("float32", 0): hist([0.9, 0.6, 0.4], 17.0), ("float32", 1): hist([0.9, 0.7, 0.5], 17.0),
            ("bfloat16", 0): hist([0.9, 0.5, 0.5], 12.0), ("bfloat16", 1): hist([0.9, 0.8, 0.6], 12.0)}
    table = b.summarise(runs, 2)
    c = table["compare"]["train/lin_vel_error"]
    assert c["float32"] == pytest.approx([0.5, 0.6]) and c["bfloat16"] == pytest.approx([0.5, 0.7])
    assert c["gap"] == pytest.approx(0.05) and c["seed_spread"] == pytest.approx(0.2)
    assert table["compare"]["time/iteration_s"]["gap"] == pytest.approx(-5.0)
    for (p, s), h in runs.items():
        (tmp_path / f"metrics_{p}_s{s}.jsonl").write_text("\n".join(json.dumps(x) for x in h))
    table = b.main(["--replot", "--out", str(tmp_path), "--window", "2"])
    assert set(table["runs"]) == {"float32_s0", "float32_s1", "bfloat16_s0", "bfloat16_s1"}
    assert "bfloat16 - float32 = +0.050" in b.report(table)
    assert (tmp_path / "precision.png").stat().st_size > 10_000


def test_benchmark_runs_keep_their_checkpoints_out_of_the_study_folder(tmp_path):
    b = _bench()
    where = b.run_dir(tmp_path / "results" / "study", "synloco_s0")
    assert where == REPO / "outputs" / "benchmark_runs" / "study" / "synloco_s0"
    assert "outputs/" in (REPO / ".gitignore").read_text().split()  # ignored by git


@pytest.mark.parametrize("loop", ["synloco", "rsl_rl"])
def test_a_resumed_benchmark_run_gives_the_rows_of_one_run_through(tmp_path, monkeypatch, loop):
    """--resume continues a loop from its run folder's checkpoint_last.pt: 2 iterations, then 2
    more, log the rows of 4 in one go; without --resume a folder that holds a run is refused."""
    b = _bench()
    tiny = [o for o in TINY if not o.startswith("algo.iterations")]
    rows = {}
    for name, steps in (("through", [4]), ("resumed", [2, 4])):
        monkeypatch.setattr(b, "run_dir", lambda out, run, name=name: tmp_path / "runs" / name / run)
        for i, n in enumerate(steps):
            out = tmp_path / name
            args = ["--loops", loop, "--seeds", "0", "--iterations", str(n), "--window", "1", "--out", str(out)]
            b.main(args + (["--resume"] if i else []) + ["--", *tiny])
        rows[name] = b.load_metrics(out / f"metrics_{loop}_s0.jsonl")
    assert [r["train/iteration"] for r in rows["resumed"]] == [1, 2, 3, 4]
    for key in ("train/lin_vel_error", "train/loss_critic", "train/lr", "train/action_std"):
        assert [r[key] for r in rows["resumed"]] == [r[key] for r in rows["through"]], key
    with pytest.raises(SystemExit, match="--resume continues it"):
        b.main(["--loops", loop, "--seeds", "0", "--iterations", "5", "--out", str(tmp_path / "resumed"),
                "--", *tiny])


def test_a_signal_stops_rsl_rls_loop_after_its_iteration_with_a_checkpoint_that_resumes_it(tmp_path):
    cfg = _cfg()
    through = train_rsl_rl(cfg, iterations=3)
    last = tmp_path / "checkpoint_last.pt"

    def interrupt(metrics):
        if metrics["train/iteration"] == 2:
            os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C does: the iteration in progress is the last

    stopped = train_rsl_rl(cfg, iterations=3, on_iteration=interrupt, checkpoint=last)
    assert [r["train/iteration"] for r in stopped] == [1, 2]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the handler is given back
    resumed = train_rsl_rl(cfg, iterations=3, checkpoint=last, resume=last)
    assert [r["train/lin_vel_error"] for r in resumed] == [r["train/lin_vel_error"] for r in through]
    assert resumed[-1]["train/lr"] == through[-1]["train/lr"]
    with pytest.raises(CheckpointError, match="seed 0; the config asks for 1"):
        train_rsl_rl(_cfg("seed=1"), iterations=3, resume=last)
    (tmp_path / "bad.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="bad.pt' is corrupt"):
        train_rsl_rl(cfg, iterations=3, resume=tmp_path / "bad.pt")
