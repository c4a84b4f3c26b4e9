"""Diagnostic: resume exactly (optimiser, iteration, RNG) but with fresh robots (env state not restored)."""
import sys
from pathlib import Path
from hydra import compose, initialize_config_dir
import synloco.envs.batched as B
import synloco.train as T
B.Go1Env.set_sim_state = lambda self, state: None  # keep the fresh robots of the new env
orig_update = None
with initialize_config_dir(config_dir=str(Path("conf").resolve()), version_base=None):
    cfg = compose("config", overrides=sys.argv[1:])
T.train(cfg)
