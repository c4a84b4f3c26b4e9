"""Demonstration clips for behaviour cloning (SYNLOCO Sec. III-B).

- ``clip``: validated loader for DeepMimic-style JSON clips.
- ``laikago``: kinematics of the robot the clips were retargeted to.
- ``retarget``: foot trajectories adjusted to the Go1's geometry.
- ``periodic`` / ``demonstration``: seam-free periodic foot targets aligned by phase.
- ``gait_stats``, ``plots``: contact and correlation statistics, BC plots.
- ``data``: where the third-party data lives (``SYNLOCO_DATA``).
"""
