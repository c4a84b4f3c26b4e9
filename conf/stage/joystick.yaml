# @package _global_
# A training stage, not an experiment: it keeps the experiment's name, so a run resumes across it.
#   python -m synloco.train +experiment=synloco +stage=joystick resume=runs/<run>/checkpoint_last.pt
# The paper's joystick command range (SYNLOCO Sec. V: v*_x in [0, 1] m/s, w*_z in +-1 rad/s, no
# lateral command) instead of its uniform +-1 training range: under +-1 the response to v*_x grew by
# about 0.01 of slope per 250 iterations, here from 0.08 to 0.58 in 1400 (docs/paper_readings.md
# Sec. 4). The training push is held at its start value (+-1.8 m/s every 15 s) instead of the
# curriculum, the entropy bonus is small and the action std is capped: with a std near 1 the mean
# action learned to overshoot the command, because noise slows the robot (results/reference/).
defaults:
  - override /curriculum: none
  - override /algo: ppo_cpu  # the batch the stages were measured and the shipped policy trained with
env:
  task:
    vx_range: [0.0, 1.0]
    vy_range: [0.0, 0.0]
    wz_range: [-1.0, 1.0]
algo:
  entropy_coef: 0.001
  noise_std_max: 0.3
