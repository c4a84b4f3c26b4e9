"""Swing: per foot, the share of time in contact, and the planned and actual body-frame foot heights
(``foot_pos_des_b``, ``foot_pos_b``) while the planned foot is in its upper half (its planned swing), with
the foot-position term's per-foot value. 32 robots at 0.5 m/s without pushes, deterministic actions,
the last 6 s of 8 s. Session 9, README.md.

    MUJOCO_GL=disable python results/push_recovery/diag_swing.py CHECKPOINT [VX]
"""
import sys, torch
from torchrl.envs.utils import ExplorationType, set_exploration_type
from synloco.policy_io import load_policy, make_eval_env
vx = float(sys.argv[2]) if len(sys.argv) > 2 else 0.5
pol = load_policy(sys.argv[1]); policy = pol.policy
env = make_eval_env(pol, 32, task={"push_interval_s": 0.0, "vx_range": [vx, vx], "wz_range": [0.0, 0.0]}, seed=5)
with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
    td = env.rollout(400, policy, break_when_any_done=False)["next"][:, 100:]
c = td["foot_contact"].float(); act = td["foot_pos_b"]; des = td["foot_pos_des_b"]
for i, n in enumerate(["FR", "FL", "RR", "RL"]):
    zd, za = des[..., i, 2], act[..., i, 2]
    lo, hi = zd.min(), zd.max()
    swing = zd > (lo + hi) / 2
    term = torch.exp(-((act[..., i, :] - des[..., i, :]) ** 2).sum(-1) / pol.cfg.reward.foot_position_sigma)
    print(f"{n}: contact {c[..., i].mean():.2f} (in planned swing {c[..., i][swing].mean():.2f}) | planned lift "
          f"{100 * (hi - lo):.1f} cm; in planned swing: planned z {zd[swing].mean():+.3f}, actual {za[swing].mean():+.3f}"
          f" | term {term.mean():.2f} (swing {term[swing].mean():.2f}, rest {term[~swing].mean():.2f})")
