"""Latency per 50 Hz control call at batch 1 on the CPU: eager vs the exported TorchScript module.

For one robot, after a warm-up, ``--calls`` calls of each of:

  (a) the TorchRL policy graph on a TensorDict (planner -> policy input -> actor
      mean), the training-time path; it does *not* build the observation or
      run the filter, so it is a lower bound for an eager deployment;
  (b) :class:`synloco.export.DeployablePolicy` in eager mode: raw readings ->
      observation -> planner -> actor -> filtered PD targets;
  (c) the same module compiled with ``torch.jit.script`` (what
      ``python -m synloco.export`` writes).

Prints median and p99 [us] and the ratios against (c). The readings are a real
env state (one reset of the eval env). One torch thread. Run:

    MUJOCO_GL=disable python benchmarks/export_latency.py --checkpoint runs/<run>/checkpoint_last.pt
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "disable")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from synloco import keys as K  # noqa: E402
from synloco.evaluate import act  # noqa: E402
from synloco.export import DeployablePolicy  # noqa: E402
from synloco.policy_io import load_policy, make_eval_env  # noqa: E402

READING_KEYS = (K.COMMANDS, K.BASE_ANG_VEL, K.PROJECTED_GRAVITY, K.JOINT_POS, K.JOINT_VEL, K.FOOT_CONTACT)


def time_calls(fn, calls: int, warmup: int) -> np.ndarray:
    """Seconds per call of ``fn()`` over ``calls`` calls after ``warmup`` untimed ones."""
    for _ in range(warmup):
        fn()
    out = np.empty(calls)
    for i in range(calls):
        t0 = time.perf_counter()
        fn()
        out[i] = time.perf_counter() - t0
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", default=None, help="training checkpoint; default: the shipped policy")
    parser.add_argument("--calls", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=200)
    args = parser.parse_args()
    torch.set_num_threads(1)

    pol = load_policy(args.checkpoint)
    env = make_eval_env(pol, 1, task={"noise": False})
    td = env.reset()
    readings = [td[k][0].float() for k in READING_KEYS]
    eager = DeployablePolicy.from_loaded(pol, batch_size=1)
    scripted = torch.jit.script(DeployablePolicy.from_loaded(pol, batch_size=1))

    def run_module(m):
        def call():
            with torch.no_grad():
                m(*readings)
        return call

    results = {
        "(a) torchrl TensorDict graph, policy only": time_calls(lambda: act(pol, td), args.calls, args.warmup),
        "(b) DeployablePolicy, eager": time_calls(run_module(eager), args.calls, args.warmup),
        "(c) DeployablePolicy, TorchScript (exported)": time_calls(run_module(scripted), args.calls, args.warmup),
    }
    ref = np.median(results["(c) DeployablePolicy, TorchScript (exported)"])
    print(f"checkpoint: {pol.path} (planner: {pol.planner is not None}); batch 1, 1 thread, "
          f"{args.calls} calls after {args.warmup} warm-up; torch {torch.__version__}")
    print(f"{'path':48s} {'median us':>10s} {'p99 us':>10s} {'median / (c)':>13s}")
    for name, t in results.items():
        med, p99 = np.median(t), np.percentile(t, 99)
        print(f"{name:48s} {med * 1e6:10.1f} {p99 * 1e6:10.1f} {med / ref:13.2f}")


if __name__ == "__main__":
    main()
