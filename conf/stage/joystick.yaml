# @package _global_
# A training stage, not an experiment: it keeps the experiment's name, so a run resumes across it.
#   python -m synloco.train +experiment=synloco +stage=joystick resume=runs/<run>/checkpoint_last.pt
# The paper's joystick command range (SYNLOCO Sec. V: v*_x in [0, 1] m/s, w*_z in +-1 rad/s, no
# lateral command) instead of its uniform +-1 training range; the training push held at its
# start value (+-1.8 m/s every 15 s) instead of the curriculum; a small entropy bonus and a cap on
# the action std. results/reference/README.md measures why (stages 2-4 of the reference run).
defaults:
  - override /curriculum: none
env:
  task:
    vx_range: [0.0, 1.0]
    vy_range: [0.0, 0.0]
    wz_range: [-1.0, 1.0]
algo:
  entropy_coef: 0.001
  noise_std_max: 0.3
