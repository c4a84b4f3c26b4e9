"""Stance width: each foot's body-frame y while it is in stance, actual (``foot_pos_b``) and planned
(``foot_pos_des_b``, the planner's, before any reward reading), for 32 robots at 0.5 m/s without pushes,
deterministic actions, the last 6 s of 8 s. Session 8, README.md.

    MUJOCO_GL=disable python results/push_recovery/diag_stance.py CHECKPOINT
"""
import sys, numpy as np, torch
from hydra import compose, initialize_config_dir
from pathlib import Path
from synloco.train import make_planner, make_env
from synloco.modules.policy import make_actor_critic
from synloco.config import policy_config
from synloco.checkpoint import load_checkpoint
from torchrl.objectives import ClipPPOLoss
from torchrl.envs.utils import ExplorationType, set_exploration_type
ov = ["+experiment=synloco", "+stage=trot", "env.task.push_interval_s=0", "env.task.vx_range=[0.5,0.5]", "env.task.wz_range=[0,0]"] + sys.argv[2:]
with initialize_config_dir(config_dir=str(Path("conf").resolve()), version_base=None):
    cfg = compose("config", overrides=ov)
planner = make_planner(cfg); env = make_env(cfg, planner, num_envs=32, seed=5)
policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
ClipPPOLoss(actor, critic).load_state_dict(load_checkpoint(sys.argv[1], None)["loss_module"])
with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
    td = env.rollout(400, policy, break_when_any_done=False)["next"][:, 100:]
c = td["foot_contact"]; act = td["foot_pos_b"]; des = td["foot_pos_des_b"]
for i, n in enumerate(["FR", "FL", "RR", "RL"]):
    m = c[..., i]
    print(f"{n}: stance y actual {act[..., i, 1][m].mean():+.3f} planned {des[..., i, 1][m].mean():+.3f} | x actual {act[..., i, 0][m].mean():+.3f}")
g = td["projected_gravity"]; print("roll mean (deg) %.2f" % np.degrees(torch.atan2(g[..., 1], -g[..., 2]).mean().item()), "vx", td["base_lin_vel"][..., 0].mean().item())
