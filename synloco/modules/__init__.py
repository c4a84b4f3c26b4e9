"""Gait-planner math (plain torch modules) and its TensorDict shell (SYNLOCO Sec. III).

- ``oscillator``: SO(2) oscillator and limit-cycle analysis (period, phase 0, phi correction).
- ``rbf``: RBF layer with centres on the limit cycle.
- ``cpg_config`` / ``cpg_network``: ``CPGConfig`` and ``CPGNetwork`` (oscillator -> RBF -> motor layer).
- ``kinematics``: differentiable Go1 forward / inverse leg kinematics.
- ``checkpoint``: planner weight files; ``planner``: ``GaitPlanner`` TensorDictModule and loaders.
"""
