"""Slopes under each contact model: how fast a standing Go1 creeps down 10 deg, and what each model costs.

For each variant, in one process:

  (a) creep: one robot in its default pose on a 10 deg slope (PD holding the home targets),
      its downhill speed over 2 s after 6 s of settling [m/s] (0: the feet hold);
  (b) standing height: the same pose on the flat floor, the trunk's height (the feet's normal compliance);
  (c) throughput: raw ``mujoco.batch`` stepping of N robots trotting open loop on flat
      ground (``env_throughput.trot_targets``), env-steps/s, the median of alternating
      repeats, and its ratio to the ``fast`` preset measured in the same process.

Variants: the two contact presets, ``fast`` with ``impratio`` raised (on its own pyramidal cone, and on
Menagerie's elliptic one with ``fast``'s 3-D foot contacts), ``fast`` with no-slip iterations, and the
``tilted`` ground (the floor on a mocap body) under ``fast``.

    MUJOCO_GL=disable python benchmarks/slope_contacts.py            # N = 256, 2 threads
    MUJOCO_GL=disable python benchmarks/slope_contacts.py --quick    # N = 64, 1 repeat
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import mujoco  # noqa: E402
import mujoco.batch  # noqa: E402
import numpy as np  # noqa: E402

from env_throughput import trot_targets  # noqa: E402
from synloco.envs.go1_model import DEFAULT_JOINT_POS, ModelConfig, build_spec, tilt_quat  # noqa: E402


def _elliptic(spec):
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC


VARIANTS = {  # name: (ModelConfig fields, an edit of the compiled scene's spec or None)
    "fast": ({}, None),
    "menagerie": ({"contact": "menagerie"}, None),
    "fast, impratio 100": ({"impratio": 100.0}, None),
    "fast, impratio 100, elliptic cone": ({"impratio": 100.0}, _elliptic),
    "fast, 2 no-slip iterations": ({"noslip_iterations": 2}, None),
    "fast, tilted ground": ({"ground": "tilted"}, None),
}


def compile_variant(name: str, **fields) -> mujoco.MjModel:
    base, edit = VARIANTS[name]
    spec = build_spec(ModelConfig(**{**base, **fields}))
    if edit is not None:
        edit(spec)
    return spec.compile()


def creep_speed(name: str, slope_deg: float = 10.0) -> float:
    """Downhill speed [m/s] of a robot holding its default pose on ``slope_deg``, over 2 s after 6 s."""
    tilted = VARIANTS[name][0].get("ground") == "tilted"
    model = compile_variant(name, **({} if tilted else {"ground": "slope", "slope_deg": slope_deg}))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    if tilted:  # the same slope, as the task draws it: the mocap floor rising along +x
        data.mocap_quat[0] = tilt_quat(np.float64(slope_deg), np.float64(0.0))
    data.qpos[2] = 0.35
    data.ctrl[:] = DEFAULT_JOINT_POS
    steps = int(round(1.0 / model.opt.timestep))
    for _ in range(6 * steps):
        mujoco.mj_step(model, data)
    x0 = data.qpos[0]
    for _ in range(2 * steps):
        mujoco.mj_step(model, data)
    return float(-(data.qpos[0] - x0) / (2.0 * np.cos(np.radians(slope_deg))))  # along the slope, downhill


def stand_height(name: str) -> float:
    """Trunk height [m] of a robot holding its default pose on the flat floor, the mean over 2-12 s: the
    feet's normal compliance (the pyramidal cone's impratio stiffens it, the elliptic cone's does not)."""
    model = compile_variant(name)  # every variant's ground is level until a slope is asked for
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.ctrl[:] = DEFAULT_JOINT_POS
    steps = int(round(1.0 / model.opt.timestep))
    heights = []
    for k in range(12 * steps):
        mujoco.mj_step(model, data)
        if k >= 2 * steps:
            heights.append(data.qpos[2])
    return float(np.mean(heights))


def throughput(model: mujoco.MjModel, n: int, nthread: int, steps: int) -> float:
    """Env-steps/s of ``n`` robots trotting open loop (4 physics steps per env step)."""
    batch = mujoco.batch.Batch(model, nsim=n, nthread=nthread)
    batch.reset(keyframe=0)
    ctrl = batch.bind("ctrl")
    t = time.perf_counter()
    for k in range(steps):
        ctrl[:] = trot_targets(k, n)
        batch.step(nstep=4)
    return n * steps / (time.perf_counter() - t)


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="N = 64, one repeat")
    p.add_argument("--num-envs", type=int, default=256)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--steps", type=int, default=100, help="env steps per timed repeat")
    args = p.parse_args(argv)
    if args.quick:
        args.num_envs, args.repeats, args.steps = 64, 1, 20
    models = {name: compile_variant(name) for name in VARIANTS}
    rates = {name: [] for name in VARIANTS}
    for _ in range(args.repeats):  # alternate, so drifts of a noisy machine hit every variant alike
        for name, model in models.items():
            rates[name].append(throughput(model, args.num_envs, args.threads, args.steps))
    fast = float(np.median(rates["fast"]))
    out = {}
    print(f"N = {args.num_envs}, {args.threads} threads, {args.repeats} repeats of {args.steps} env steps")
    print(f"{'variant':34s} {'creep on 10 deg (m/s)':>22s} {'standing height (m)':>20s} {'env-steps/s':>12s} "
          f"{'/ fast':>7s}")
    for name in VARIANTS:
        rate = float(np.median(rates[name]))
        out[name] = {"creep_m_s": creep_speed(name), "stand_height_m": stand_height(name), "steps_per_s": rate,
                     "ratio_to_fast": rate / fast}
        print(f"{name:34s} {out[name]['creep_m_s']:22.4f} {out[name]['stand_height_m']:20.4f} {rate:12.0f} "
              f"{rate / fast:7.2f}")
    return out


if __name__ == "__main__":
    main()
