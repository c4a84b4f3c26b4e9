"""The training loop's speed-ups learn what the loop learned before them (benchmarks/train_throughput.py)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

import synloco.train as T
from synloco.config import policy_config
from synloco.modules.policy import make_actor_critic

CONF = str(Path(__file__).resolve().parents[1] / "conf")
SHORT = ["algo=ppo_cpu", "algo.num_envs=8", "algo.steps_per_env=8", "algo.num_minibatches=2", "algo.epochs=2",
         "algo.iterations=3", "logger.mode=disabled", "logger.progress=false", "torch_threads=1",
         "env.nthread=1", "checkpoint_every=0", "algo.precision=float32"]
#: the same-seed run of SHORT, recorded from the loop before its speed-ups (commit a96ce29), per iteration
RECORDED = [
    {"train/loss_objective": -0.04033582657575607,
     "train/loss_critic": 0.023294051527045667,
     "train/loss_entropy": -0.17035403102636337,
     "train/kl": 0.052972628735005856,
     "train/lr": 0.0002962962962962963,
     "train/action_std": 1.0011433362960815,
     "reward/total_per_step": -0.021321866661310196},
    {"train/loss_objective": -0.04542449861764908,
     "train/loss_critic": 0.005494612501934171,
     "train/loss_entropy": -0.17042190581560135,
     "train/kl": 0.007949854247272015,
     "train/lr": 0.0002962962962962963,
     "train/action_std": 1.001335620880127,
     "reward/total_per_step": 0.004583147354424},
    {"train/loss_objective": -0.035240125143900514,
     "train/loss_critic": 0.008809849503450096,
     "train/loss_entropy": -0.17042895779013634,
     "train/kl": 0.005169420503079891,
     "train/lr": 0.0006666666666666668,
     "train/action_std": 1.0011192560195923,
     "reward/total_per_step": -0.011783013120293617},
]


def _cfg(*overrides):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        return compose("config", overrides=list(overrides))


def test_same_seed_training_gives_the_recorded_losses_and_metrics(tmp_path):
    hist = T.train(_cfg(*SHORT, "recipe=none", f"run_dir={tmp_path}"))["history"]  # the recording's fixed config
    assert len(hist) == len(RECORDED)
    for it, (got, want) in enumerate(zip(hist, RECORDED), start=1):
        for key, value in want.items():
            assert got[key] == pytest.approx(value, rel=1e-4, abs=1e-7), (it, key)


def test_the_loss_returns_the_distribution_of_a_fresh_actor_pass():
    """The adaptive lr's KL reads the loss's own ``loc`` and ``scale``: they are what a second pass gives."""
    cfg = _cfg(*SHORT)
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner)
    policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
    loss_module = T.make_loss(actor, critic, cfg.algo)
    with torch.no_grad():  # as the collector and the advantage run
        data = env.rollout(8, policy, break_when_any_done=False)
        T.GAE(gamma=0.99, lmbda=0.95, value_network=critic, average_gae=False)(data)
    torch.manual_seed(0)
    with torch.no_grad():  # as after an optimiser step: the actor is no longer the collecting policy
        for p in actor.parameters():
            if p.requires_grad:
                p.add_(0.01 * torch.randn_like(p))
    mb = data.reshape(-1)[:32]
    collected = mb["loc"].clone()
    losses = loss_module(mb)
    fresh = actor.get_dist(mb.copy()).base_dist
    assert torch.equal(losses["loc"], fresh.loc) and torch.equal(losses["scale"], fresh.scale)
    assert torch.equal(mb["loc"], collected)  # the collected distribution, the KL's other side, untouched
    assert not torch.allclose(losses["loc"], collected)


def test_iteration_seconds_cover_collection_and_update(tmp_path):
    cfg = _cfg(*SHORT, "algo.iterations=2", f"run_dir={tmp_path}")
    frames = cfg.algo.num_envs * cfg.algo.steps_per_env
    for h in T.train(cfg)["history"]:
        parts = frames / h["time/collect_fps"] + frames * cfg.algo.epochs / h["time/update_fps"]
        assert h["time/iteration_s"] > parts


def _spin_count_after(code: str) -> str:
    env = {k: v for k, v in os.environ.items() if k != "GOMP_SPINCOUNT"}
    out = subprocess.run([sys.executable, "-c", code + "\nprint('spin', os.environ.get('GOMP_SPINCOUNT'))"],
                         env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip().splitlines()[-1]


def test_the_entry_point_shortens_openmp_spinning_and_an_import_does_not():
    assert _spin_count_after("import os, synloco.train") == "spin None"
    entry = ("import os, runpy, sys\nsys.argv = ['train', '--cfg', 'job']\n"  # prints the config, trains nothing
             "runpy.run_module('synloco.train', run_name='__main__')")
    assert _spin_count_after(entry) == "spin 10000"
