"""A copy of a checkpoint with planner settings changed in its config, networks untouched (session 9, README.md):
how a policy trained with the clone's stance walks with another planner stance, before any training.

    python results/push_recovery/with_planner.py synloco/assets/policy_synloco.pt /tmp/sw.pt stance_width=0.2535
    MUJOCO_GL=disable python -m synloco.evaluate checkpoint=/tmp/sw.pt protocols=[fixed] plots=false out_dir=...
"""
import sys

import torch
import yaml
from omegaconf import OmegaConf

src, dst, *settings = sys.argv[1:]
data = torch.load(src, weights_only=True)
cfg = OmegaConf.create(data["config"])
for item in settings:
    key, value = item.split("=", 1)
    cfg.planner[key] = yaml.safe_load(value)
data["config"] = OmegaConf.to_yaml(cfg)
torch.save(data, dst)
print(f"{dst}: planner {OmegaConf.to_container(cfg.planner)}")
