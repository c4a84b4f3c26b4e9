"""End-to-end training throughput against raw MuJoCo physics, in one process.

Runs ``synloco.train.train`` for a few iterations at the default preset (``algo=ppo_paper``,
4096 robots x 24 steps, ``algo.precision=auto``, unless overrides name others, e.g.
``algo=ppo_cpu`` or ``algo.precision=float32``; logger off; the first two iterations are
warm-up, the rest measured) and, in the same process, raw
``mujoco.batch`` stepping of the same model, N and ``env.nthread``
(``benchmarks/env_throughput.py``'s (a): a trot plus random residuals written straight
into ``ctrl``, no task, no torch).
Prints:

- raw physics: env-steps/s of that bare stepping, the ceiling;
- collection: frames/s while the collector runs (env, rewards, planner, actor);
- PPO update: samples/s (epochs x frames / update seconds);
- iteration: wall seconds from one iteration's end to the next (collection,
  advantage, update, metrics), the end-to-end env frames/s and its ratio to raw physics.

``--breakdown`` adds a second, instrumented training that splits an iteration's
seconds by part (each wrapped call's own time, less the wrapped calls inside it).
Idle OpenMP threads spin ``GOMP_SPINCOUNT=10000`` rounds before they sleep, set before
torch loads as ``python -m synloco.train`` does (``GOMP_SPINCOUNT=300000`` in the
environment is libgomp's default, ``OMP_WAIT_POLICY=PASSIVE`` no spin at all). Run:

    MUJOCO_GL=disable python benchmarks/train_throughput.py [--iterations 12] [--breakdown] [overrides ...]
"""

from __future__ import annotations

import argparse
import functools
import os
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")
os.environ.setdefault("GOMP_SPINCOUNT", "10000")  # before torch loads OpenMP, as python -m synloco.train does

import numpy as np  # noqa: E402
import torch  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402

import synloco.train as T  # noqa: E402
from synloco.config import model_config  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from env_throughput import RawRunner  # noqa: E402

CONF = str(Path(__file__).resolve().parents[1] / "conf")
WARMUP = 2  # iterations not measured


class Stopwatch:
    """Seconds of wrapped calls, each call's own: its time less that of the wrapped calls inside it.

    ``label`` may depend on the innermost wrapped call open at the time (``{parent: label}``,
    ``None`` for top level), so the same function is counted apart where it runs for different parts.
    """

    def __init__(self):
        self.seconds: dict[str, float] = defaultdict(float)
        self._open: list[list] = []  # [label, seconds of the wrapped calls inside]

    def wrap(self, owner, attr: str, label: str | dict) -> None:
        inner = getattr(owner, attr)
        watch = self

        @functools.wraps(inner)
        def timed(*args, **kwargs):
            parent = watch._open[-1][0] if watch._open else None
            name = label if isinstance(label, str) else label.get(parent, label[None])
            watch._open.append([name, 0.0])
            t = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                dt = time.perf_counter() - t
                watch.seconds[name] += dt - watch._open.pop()[1]
                if watch._open:
                    watch._open[-1][1] += dt

        setattr(owner, attr, timed)

    def reset(self) -> None:
        self.seconds.clear()


class IterationClock:
    """Wall time of each training iteration: the gaps between successive ``metrics.jsonl`` writes."""

    def __init__(self, on_iteration=None):
        self.stamps: list[float] = []
        self.on_iteration = on_iteration
        inner = T._write_jsonl

        def write(path, metrics):
            inner(path, metrics)
            self.stamps.append(time.perf_counter())
            if self.on_iteration is not None:
                self.on_iteration(len(self.stamps))

        T._write_jsonl = write
        self._inner = inner

    def iteration_seconds(self) -> np.ndarray:
        return np.diff(self.stamps[WARMUP - 1:])

    def restore(self) -> None:
        T._write_jsonl = self._inner


def compose_cfg(iterations: int, run_dir: str, overrides: list[str]):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        return compose("config", overrides=[f"algo.iterations={iterations}", "logger.mode=disabled",
                                            "logger.progress=false", "checkpoint_every=0",
                                            f"run_dir={run_dir}", *overrides])


def run_training(iterations: int, overrides: list[str]) -> tuple[dict, np.ndarray]:
    with tempfile.TemporaryDirectory() as tmp:
        cfg = compose_cfg(iterations, tmp, overrides)
        clock = IterationClock()
        try:
            hist = T.train(cfg)["history"][WARMUP:]
        finally:
            clock.restore()
    return {"cfg": cfg, "hist": hist}, clock.iteration_seconds()


def raw_physics_rate(cfg, steps: int = 100, repeats: int = 3) -> float:
    """Median env-steps/s of bare ``mujoco.batch`` stepping of the config's model, N and nthread."""
    raw = RawRunner(model_config(cfg.env.model), cfg.algo.num_envs, cfg.env.nthread)
    return float(np.median([raw.run(steps) for _ in range(repeats)]))


# ---------------------------------------------------------------------------
# the instrumented run
# ---------------------------------------------------------------------------
COLLECT, GAE_, UPDATE = "collection", "advantage (GAE)", "PPO update"
ROWS = [  # (phase, label)
    (COLLECT, "physics (mujoco.batch step)"),
    (COLLECT, "task (numpy: action, features, observation, resets)"),
    (COLLECT, "env outputs (arrays -> TensorDict)"),
    (COLLECT, "transforms (11 reward terms, sums, trackers)"),
    (COLLECT, "torchrl env step (step, step_mdp, partial reset)"),
    (COLLECT, "policy forward (planner, actor MLP, sampling)"),
    (COLLECT, "collector (carrier, stacking, copy)"),
    (GAE_, "critic forward (GAE)"),
    (GAE_, "GAE rest"),
    (UPDATE, "actor forward (loss)"),
    (UPDATE, "critic forward (loss)"),
    (UPDATE, "ClipPPOLoss rest"),
    (UPDATE, "backward"),
    (UPDATE, "gradient clipping"),
    (UPDATE, "actor forward (KL)"),
    (UPDATE, "KL formula"),
    (UPDATE, "optimiser (Adam step, zero_grad)"),
    (UPDATE, "mini-batches (indexing), stats, lr"),
    ("other", "metrics, logging, curriculum"),
]


def instrument(watch: Stopwatch) -> None:
    """Wraps the parts of a training iteration (classes and ``synloco.train``'s factories) in ``watch``."""
    from torchrl.collectors import Collector
    from torchrl.objectives import ClipPPOLoss

    from synloco.envs.backends import BatchBackend
    from synloco.envs.batched import Go1Env
    from synloco.envs.task import Go1Task

    watch.wrap(BatchBackend, "step", "physics (mujoco.batch step)")
    for method in ("apply_action", "after_physics", "observation", "reset"):
        watch.wrap(Go1Task, method, "task (numpy: action, features, observation, resets)")
    for method in ("_step", "_reset"):
        watch.wrap(Go1Env, method, "env outputs (arrays -> TensorDict)")
    watch.wrap(Collector, "rollout", "collector (carrier, stacking, copy)")
    watch.wrap(ClipPPOLoss, "forward", "ClipPPOLoss rest")
    watch.wrap(torch.Tensor, "backward", "backward")
    watch.wrap(torch.nn.utils, "clip_grad_norm_", "gradient clipping")
    watch.wrap(T, "gaussian_kl", "KL formula")
    for method in ("step", "zero_grad"):
        watch.wrap(torch.optim.Adam, method, "optimiser (Adam step, zero_grad)")

    make_env = T.make_env

    def timed_make_env(*args, **kwargs):
        env = make_env(*args, **kwargs)
        for method in ("_step", "_reset"):
            watch.wrap(env.transform, method, "transforms (11 reward terms, sums, trackers)")
        watch.wrap(env, "step_and_maybe_reset", "torchrl env step (step, step_mdp, partial reset)")
        return env

    make_actor_critic = T.make_actor_critic

    def timed_make_actor_critic(*args, **kwargs):
        policy, actor, critic = make_actor_critic(*args, **kwargs)
        watch.wrap(policy, "forward", "policy forward (planner, actor MLP, sampling)")
        watch.wrap(actor, "get_dist", {None: "actor forward (KL)", "ClipPPOLoss rest": "actor forward (loss)",
                                       "policy forward (planner, actor MLP, sampling)":
                                           "policy forward (planner, actor MLP, sampling)"})
        watch.wrap(critic, "forward", {None: "critic forward (loss)", "GAE rest": "critic forward (GAE)",
                                       "ClipPPOLoss rest": "critic forward (loss)"})
        return policy, actor, critic

    gae_cls = T.GAE

    def timed_gae(*args, **kwargs):
        gae = gae_cls(*args, **kwargs)
        watch.wrap(gae, "forward", "GAE rest")
        return gae

    T.make_env, T.make_actor_critic, T.GAE = timed_make_env, timed_make_actor_critic, timed_gae


def breakdown(iterations: int, overrides: list[str]) -> list[tuple[str, str, float]]:
    """(phase, part, seconds per measured iteration) of an instrumented training."""
    watch = Stopwatch()
    instrument(watch)
    with tempfile.TemporaryDirectory() as tmp:
        cfg = compose_cfg(iterations, tmp, overrides)
        clock = IterationClock(on_iteration=lambda i: watch.reset() if i == WARMUP else None)
        try:
            hist = T.train(cfg)["history"][WARMUP:]
        finally:
            clock.restore()
    n = len(hist)
    frames = cfg.algo.num_envs * cfg.algo.steps_per_env
    s = {k: v / n for k, v in watch.seconds.items()}
    collect = float(np.mean([frames / h["time/collect_fps"] for h in hist]))
    update = float(np.mean([frames * cfg.algo.epochs / h["time/update_fps"] for h in hist]))
    wall = float(np.mean(clock.iteration_seconds()))
    in_collect = sum(s.get(label, 0.0) for phase, label in ROWS if phase == COLLECT)
    s["collector (carrier, stacking, copy)"] += collect - in_collect  # the iterator around rollout()
    in_update = sum(s.get(label, 0.0) for phase, label in ROWS if phase == UPDATE)
    s["mini-batches (indexing), stats, lr"] = update - in_update
    gae = s.get("critic forward (GAE)", 0.0) + s.get("GAE rest", 0.0)
    s["metrics, logging, curriculum"] = wall - collect - update - gae
    return [(phase, label, s.get(label, 0.0)) for phase, label in ROWS] + [("total", "iteration (wall)", wall)]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--iterations", type=int, default=12, help="iterations per training, the first 2 warm-up")
    p.add_argument("--breakdown", action="store_true", help="also time each part (a second, instrumented run)")
    p.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. torch_threads=1 env.nthread=1 algo=ppo_paper")
    args = p.parse_args()
    run, seconds = run_training(args.iterations, args.overrides)
    cfg, hist = run["cfg"], run["hist"]
    raw = raw_physics_rate(cfg)
    a = cfg.algo
    frames = a.num_envs * a.steps_per_env
    collect = float(np.median([h["time/collect_fps"] for h in hist]))
    update = float(np.median([h["time/update_fps"] for h in hist]))
    it_s = float(np.median(seconds))
    e2e = frames / it_s
    print(f"preset: num_envs={a.num_envs} steps_per_env={a.steps_per_env} epochs={a.epochs} "
          f"precision={a.precision} "  # auto is resolved by train() into the config
          f"minibatches={a.num_minibatches} torch_threads={cfg.torch_threads} env.nthread={cfg.env.nthread} "
          f"contact={cfg.env.model.contact} GOMP_SPINCOUNT={os.environ.get('GOMP_SPINCOUNT')} "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')}")
    print(f"raw physics: {raw:,.0f} env-steps/s (mujoco.batch, same model, N and nthread)")
    print(f"collection: {collect:,.0f} frames/s ({collect / raw:.2f} of raw physics)")
    print(f"PPO update: {update:,.0f} samples/s ({a.epochs} epochs x {frames} frames)")
    print(f"iteration: {it_s:.3f} s median (min {seconds.min():.3f}, max {seconds.max():.3f}, "
          f"{len(seconds)} iterations) -> {e2e:,.0f} env frames/s end to end, "
          f"{3600 * e2e / 1e6:.1f} M frames/hour")
    print(f"end to end / raw physics: {e2e / raw:.2f}")
    if args.breakdown:
        rows = breakdown(args.iterations, args.overrides)
        wall = rows[-1][2]
        print(f"\nbreakdown (instrumented run, mean over {args.iterations - WARMUP} iterations)")
        print(f"{'phase':<18}{'part':<56}{'s/iter':>8}{'share':>7}")
        for phase, label, sec in rows:
            print(f"{phase:<18}{label:<56}{sec:>8.3f}{sec / wall:>7.0%}")


if __name__ == "__main__":
    main()
