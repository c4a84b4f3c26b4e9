# @package _global_
# A training stage (keeps the experiment's name, so a run resumes across it): the trot stage with the
# push every 5 s at every gait phase, and the foot-position targets on the Go1's natural stance width
# (0.253 m, hips at zero) instead of the cloned dog's narrow one (docs/paper_readings.md Sec. 5, 6).
# Pushes at every phase took the falls over every phase from 55.5 % to 23.4 % in 2000 iterations; the
# wider targets, with reward.terms.foot_position=0.6, to 7.4 %, but the trot was lost (+stage=swing
# keeps it).
#   python -m synloco.train +experiment=synloco +stage=push resume=runs/<run>/checkpoint_last.pt
defaults:
  - trot
env:
  task:
    push_interval_s: 5.0
    push_jitter_s: 1.0
reward:
  foot_position_width: 0.253
