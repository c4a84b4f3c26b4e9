"""Training throughput at the CPU preset, with the env-only rate in the same process.

Runs ``synloco.train.train`` for a few iterations (logger off) and reports the
collection frames/s (env + planner + actor inference), the PPO update
frames/s (epochs x frames / update time) and seconds per iteration; then the
same env, with the same transforms, stepped with random actions (no policy),
so the policy's share of collection shows in the ratio. Run:

    MUJOCO_GL=disable python benchmarks/train_throughput.py [--iterations 10] [overrides ...]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")

import numpy as np  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402

import synloco.train as T  # noqa: E402

CONF = str(Path(__file__).resolve().parents[1] / "conf")


def env_only_rate(cfg, steps: int) -> float:
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner)
    td = env.reset()
    n = env.batch_size[0]
    t = time.perf_counter()
    for _ in range(steps):
        td = env.step_and_maybe_reset(env.rand_action(td))[1]
    return n * steps / (time.perf_counter() - t)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--iterations", type=int, default=10)
    p.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. +experiment=ablation_no_cpg")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        with initialize_config_dir(config_dir=CONF, version_base=None):
            cfg = compose("config", overrides=[f"algo.iterations={args.iterations}", "logger.mode=disabled",
                                               "logger.progress=false", "checkpoint_every=0",
                                               f"run_dir={tmp}", *args.overrides])
        hist = T.train(cfg)["history"][2:]  # skip warm-up iterations
    collect = float(np.median([h["time/collect_fps"] for h in hist]))
    update = float(np.median([h["time/update_fps"] for h in hist]))
    it_s = float(np.median([h["time/iteration_s"] for h in hist]))
    env_rate = env_only_rate(cfg, cfg.algo.steps_per_env * 4)
    a = cfg.algo
    print(f"preset: num_envs={a.num_envs} steps_per_env={a.steps_per_env} epochs={a.epochs} "
          f"minibatches={a.num_minibatches} torch_threads={cfg.torch_threads} env.nthread={cfg.env.nthread} "
          f"contact={cfg.env.model.contact}")
    print(f"collection: {collect:,.0f} frames/s   env only (random actions): {env_rate:,.0f} frames/s   "
          f"ratio {collect / env_rate:.2f}")
    print(f"PPO update: {update:,.0f} samples/s ({a.epochs} epochs x {a.num_envs * a.steps_per_env} frames)")
    print(f"iteration: {it_s:.2f} s  ->  {a.num_envs * a.steps_per_env / it_s:,.0f} env frames/s end to end, "
          f"{3600 / it_s * a.num_envs * a.steps_per_env / 1e6:.1f} M frames/hour")


if __name__ == "__main__":
    main()
