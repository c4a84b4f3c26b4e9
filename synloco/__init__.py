"""synloco: SYNLOCO (CPG gait planner + residual PPO) for the Unitree Go1 on TorchRL and MuJoCo.

Entry points: ``python -m synloco.train``, ``synloco.bc``, ``synloco.evaluate``,
``synloco.play``, ``synloco.export``, ``synloco.deploy``. The key contract between env, planner,
reward terms and metrics is :mod:`synloco.keys`.
"""

__version__ = "0.1.0"
