# @package _global_
# A training stage (keeps the experiment's name, so a run resumes across it): the joystick stage
# plus three reward readings that are not the paper's values (docs/paper_readings.md Sec. 5;
# results/reference/ adds them one at a time):
# - tracking_sigma 0.05 (paper 0.25): at 0.25 m/s a 14 % overshoot still scored 0.995 of 1;
# - foot_position_stride_speed 0.93 m/s: the foot target's stride follows v*_x (the planner alone
#   sweeps its planted feet at 0.93 m/s whatever the command);
# - foot_position_sigma 0.002 m^2 (paper 0.02): at 0.02 a rear foot dragged 3 cm under its planned
#   swing kept 0.96 of the term, less than the air-time term charges for stepping.
#   python -m synloco.train +experiment=synloco +stage=trot resume=runs/<run>/checkpoint_last.pt
defaults:
  - joystick
reward:
  tracking_sigma: 0.05
  foot_position_stride_speed: 0.93
  foot_position_sigma: 0.002
