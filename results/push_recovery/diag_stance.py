"""Stance width: each foot's body-frame y while it is in stance, actual (``foot_pos_b``) and planned
(``foot_pos_des_b``, the planner's, before any reward reading), for 32 robots at 0.5 m/s without pushes,
deterministic actions, the last 6 s of 8 s. Session 8, README.md.

    MUJOCO_GL=disable python results/push_recovery/diag_stance.py CHECKPOINT
"""
import sys, numpy as np, torch
from torchrl.envs.utils import ExplorationType, set_exploration_type
from synloco.policy_io import load_policy, make_eval_env
pol = load_policy(sys.argv[1]); policy = pol.policy
env = make_eval_env(pol, 32, task={"push_interval_s": 0.0, "vx_range": [0.5, 0.5], "wz_range": [0.0, 0.0]}, seed=5)
with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
    td = env.rollout(400, policy, break_when_any_done=False)["next"][:, 100:]
c = td["foot_contact"]; act = td["foot_pos_b"]; des = td["foot_pos_des_b"]
for i, n in enumerate(["FR", "FL", "RR", "RL"]):
    m = c[..., i]
    print(f"{n}: stance y actual {act[..., i, 1][m].mean():+.3f} planned {des[..., i, 1][m].mean():+.3f} | x actual {act[..., i, 0][m].mean():+.3f}")
g = td["projected_gravity"]; print("roll mean (deg) %.2f" % np.degrees(torch.atan2(g[..., 1], -g[..., 2]).mean().item()), "vx", td["base_lin_vel"][..., 0].mean().item())
