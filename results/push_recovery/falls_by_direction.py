"""Diagnostic: falls by push direction (world frame; the robots spawn facing +x) in training_pushes.

    MUJOCO_GL=disable python results/push_recovery/falls_by_direction.py CHECKPOINT [evaluate overrides...]
e.g. ``robustness.training_pushes.task.push_jitter_s=0.0`` for the push at 15 s exactly (one gait phase).
"""
import sys
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir

import synloco.evaluate as E
from synloco.policy_io import load_policy
ck = sys.argv[1]
E.register_configs()
with initialize_config_dir(config_dir=str(Path("conf").resolve()), version_base=None):
    cfg = compose("evaluate", overrides=[f"checkpoint={ck}"] + sys.argv[2:])
pol = E._with_nthread(load_policy(ck), 1)
sc = E.robustness_scenarios(cfg)["training_pushes"]
n = 256  # as in the study
env = E.make_protocol_env(pol, cfg, n, model=sc.model, task=sc.task)
cmd = np.array([sc.vx, 0, 0.])
d = E.durations(cfg)
r = E.run_rollout(pol, env, lambda k: cmd, int(round(20/env.base_env.control_dt)), int(round(d.settle/env.base_env.control_dt)))
dv = env.base_env.task.last_push
fell = ~r.survived
print("falls", fell.mean())
ang = np.degrees(np.arctan2(dv[:, 1], dv[:, 0]))
mag = np.linalg.norm(dv, axis=1)
for lo, hi in [(-180, -135), (-135, -45), (-45, 45), (45, 135), (135, 180)]:
    m = (ang >= lo) & (ang < hi)
    print(f"dir {lo:5d}..{hi:4d}: robots {m.sum():3d} falls {fell[m].mean():.2f}  mean|dv| {mag[m].mean():.2f}  falls|dv>1.2 {fell[m & (mag>1.2)].mean():.2f} ({(m&(mag>1.2)).sum()})")
# component-wise
for name, comp in [("fwd", dv[:, 0]), ("lat", np.abs(dv[:, 1]))]:
    for lo, hi in [(-1.8, -0.9), (-0.9, 0), (0, 0.9), (0.9, 1.8)]:
        m = (comp >= lo) & (comp < hi)
        if m.any(): print(f"{name} {lo:+.1f}..{hi:+.1f}: {m.sum():3d} falls {fell[m].mean():.2f}")
