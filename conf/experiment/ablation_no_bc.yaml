# @package _global_
# CPG without behaviour cloning: the planner's motor layer plays the default pose,
# the oscillator clock stays in the observation (see conf/planner/untrained.yaml).
defaults:
  - override /planner: untrained
name: ablation_no_bc
