"""Env-steps/s of the batched Go1 env against its ceiling and the dm-control path.

In one process, for each contact preset, N and thread count, in a trotting
regime (an open-loop 2 Hz trot, not a robot standing still):

  (a) raw ``mujoco.batch`` stepping of the same model, N and threads, with the
      same control (trot + random residual, filtered) written straight into
      ``ctrl`` (the ceiling: no task logic, no torch);
  (b) :class:`synloco.envs.batched.Go1Env`: the trot plus random actions through
      the residual hook, with the full observation and every reward input;
  (c) torchrl's ``DMControlWrapper`` + ``SerialEnv`` over the dm-control task.

Prints b/a and b/c, and the memory per robot of (b). ``--mix P`` instead times (b) on the
``fast`` model with a share P of the robots under the Menagerie contacts (``env.task.mix_contact_prob``)
against (b) without, interleaved in the same process. Run:

    MUJOCO_GL=disable python benchmarks/env_throughput.py            # full grid
    MUJOCO_GL=disable python benchmarks/env_throughput.py --quick    # N=256, 2 threads
    MUJOCO_GL=disable python benchmarks/env_throughput.py --mix 0.25 0.5 1.0 --n 2048 --threads 2
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "disable")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from synloco.envs.backends import BatchBackend  # noqa: E402
from synloco.envs.batched import Go1Env  # noqa: E402
from synloco.envs.go1_model import DEFAULT_JOINT_POS, ModelConfig, build_scene  # noqa: E402
from synloco.envs.task import TaskConfig  # noqa: E402

TROT_HZ = 2.0
DT = 0.02  # policy step [s]


def trot_targets(step: int, n: int) -> np.ndarray:
    """(n, 12) open-loop trot joint targets: diagonal pairs in phase, 2 Hz."""
    phase = 2 * np.pi * TROT_HZ * step * DT + np.array([0.0, np.pi, np.pi, 0.0])  # FR FL RR RL
    lift = np.maximum(np.sin(phase), 0.0)
    q = np.tile(DEFAULT_JOINT_POS, (n, 1)).reshape(n, 4, 3)
    q[:, :, 1] += 0.25 * np.sin(phase)
    q[:, :, 2] -= 0.6 * lift
    return q.reshape(n, 12)


class PhysicsTimer:
    """Wraps a backend's ``step`` to accumulate the seconds spent inside MuJoCo."""

    def __init__(self, backend):
        self.seconds, inner = 0.0, backend.step

        def step(nsub):
            t = time.perf_counter()
            inner(nsub)
            self.seconds += time.perf_counter() - t

        backend.step = step


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024
    return float("nan")


class RawRunner:
    """(a): the same control as (b) (trot + random residual, through the same filter),
    written straight into ``ctrl`` of a bare ``mujoco.batch``: no task, no torch."""

    def __init__(self, model_cfg, n, threads):
        self.n, self.s, self.gen = n, 0, torch.Generator().manual_seed(0)
        self.task = TaskConfig()
        self.backend = BatchBackend(build_scene(model_cfg), n, nthread=threads)
        self.backend.qpos[:, 2] = self.task.spawn_height
        self.backend.forward(np.arange(n))
        self.filtered = np.tile(DEFAULT_JOINT_POS, (n, 1))
        self.timer = PhysicsTimer(self.backend)
        self.run(10)

    def run(self, steps) -> float:
        a, scale = self.task.filter_alpha, self.task.action_scale
        t = time.perf_counter()
        for _ in range(steps):
            q = trot_targets(self.s, self.n) + scale * 0.2 * torch.randn(self.n, 12, generator=self.gen).numpy()
            self.filtered = a * q + (1 - a) * self.filtered
            self.backend.ctrl[:] = self.filtered
            self.backend.step(4)
            self.s += 1
        return self.n * steps / (time.perf_counter() - t)


class EnvRunner:
    """(b): the env, the trot baseline through the residual hook plus random actions."""

    def __init__(self, model_cfg, n, threads, task: TaskConfig | None = None):
        before = rss_mb()
        self.env = Go1Env(num_envs=n, model=model_cfg, task=task or TaskConfig(), nthread=threads, seed=0)
        self.td = self.env.reset()
        self.mem_per_robot = (rss_mb() - before) / n
        self.n, self.s, self.gen = n, 0, torch.Generator().manual_seed(0)
        self.timer = PhysicsTimer(self.env.backend)
        self.run(10)

    def run(self, steps) -> float:
        env, n, td = self.env, self.n, self.td
        t = time.perf_counter()
        for _ in range(steps):
            td.set("q_cpg", torch.as_tensor(trot_targets(self.s, n), dtype=torch.float32))
            td.set("action", 0.2 * torch.randn(n, 12, generator=self.gen))
            td = env.step(td)["next"]
            if td["done"].any():
                td = env.reset(td.set("_reset", td["done"]))
            self.s += 1
        self.td = td
        return n * steps / (time.perf_counter() - t)


def bench_dm_serial(model_cfg, n, steps) -> float:
    from torchrl.envs import SerialEnv

    from synloco.envs.dm_task import make_torchrl_dm_env

    env = SerialEnv(n, lambda: make_torchrl_dm_env(model=model_cfg, seed=0))
    td = env.reset()
    for s in range(3):
        td = env.step(td.set("action", torch.zeros(n, 12)))["next"]
    t = time.perf_counter()
    for s in range(steps):
        a = torch.as_tensor((trot_targets(s, n) - DEFAULT_JOINT_POS) / 0.25, dtype=torch.float32)
        td = env.step(td.set("action", a))["next"]
    rate = n * steps / (time.perf_counter() - t)
    env.close()
    return rate


def bench_mix(shares, ns, threads_list, steps, repeats) -> None:
    """(b) with a share of the robots under the Menagerie contacts against (b) without, interleaved."""
    fast = ModelConfig(contact="fast")
    print(f"{'N':>6}{'thr':>4}{'share':>7}{'fast (b)':>10}{'mixed (b)':>10}{'ratio':>7}")
    for n in ns:
        for threads in threads_list:
            base = EnvRunner(fast, n, threads)
            for share in shares:
                mixed = EnvRunner(fast, n, threads, TaskConfig(mix_contact_prob=share))
                ra, rb = [], []
                for _ in range(repeats):
                    ra.append(base.run(steps))
                    rb.append(mixed.run(steps))
                a, b = float(np.median(ra)), float(np.median(rb))
                print(f"{n:>6}{threads:>4}{share:>7.2f}{a:>10.0f}{b:>10.0f}{b / a:>7.2f}", flush=True)
    print("env-steps/s of the env (b) on the fast model, without and with the contact mix")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, nargs="+", default=[64, 256, 1024])
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--presets", nargs="+", default=["fast", "menagerie"])
    p.add_argument("--steps", type=int, default=200, help="policy steps per measurement")
    p.add_argument("--repeats", type=int, default=3, help="interleaved a/b repeats (median)")
    p.add_argument("--dm-steps", type=int, default=20, help="policy steps of the dm-control path")
    p.add_argument("--quick", action="store_true", help="N = 256 on 2 threads only")
    p.add_argument("--mix", type=float, nargs="+", help="time the contact mix at these shares instead")
    args = p.parse_args()
    if args.quick:
        args.n, args.threads = [256], [2]
    torch.set_num_threads(1)
    if args.mix:
        return bench_mix(args.mix, args.n, args.threads, args.steps, args.repeats)
    print(f"{'preset':<10}{'N':>6}{'thr':>4}{'raw (a)':>10}{'env (b)':>10}{'dm (c)':>9}"
          f"{'b/a':>7}{'b/c':>7}{'MB/robot':>10}{'blowups':>8}{'phys a':>8}{'phys b':>8}{'own b':>7}")
    for preset in args.presets:
        cfg = ModelConfig(contact=preset)
        dm_rate = {}
        for n in args.n:
            for threads in args.threads:
                raw, env = RawRunner(cfg, n, threads), EnvRunner(cfg, n, threads)
                ra, rb, pa, pb = [], [], [], []
                for _ in range(args.repeats):  # interleaved: the machine's drift hits both
                    for runner, rates, phys in ((raw, ra, pa), (env, rb, pb)):
                        runner.timer.seconds = 0.0
                        rates.append(runner.run(args.steps))
                        phys.append(runner.timer.seconds / args.steps * 1e3)  # ms per step in MuJoCo
                a, b = float(np.median(ra)), float(np.median(rb))
                ms_b = 1e3 * n / b  # ms per env step of the whole batch
                if n not in dm_rate:
                    dm_rate[n] = bench_dm_serial(cfg, min(n, 256), args.dm_steps)
                c = dm_rate[n]
                print(f"{preset:<10}{n:>6}{threads:>4}{a:>10.0f}{b:>10.0f}{c:>9.0f}{b / a:>7.2f}"
                      f"{b / c:>7.1f}{env.mem_per_robot:>10.3f}{env.env.num_unstable:>8d}"
                      f"{np.median(pa):>8.2f}{np.median(pb):>8.2f}{ms_b - np.median(pb):>7.2f}", flush=True)
    print("env-steps/s; (c) is serial, so it is measured on min(N, 256) envs; phys a / phys b: ms per "
          "step inside MuJoCo in (a) / (b); own b: ms per step of (b) outside MuJoCo (task, torch, torchrl)")


if __name__ == "__main__":
    main()
