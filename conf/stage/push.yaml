# @package _global_
# A training stage (keeps the experiment's name, so a run resumes across it): the trot stage with the
# push every 5 s at every gait phase (stages 8-9 of results/reference/README.md and
# results/push_recovery/README.md) and the foot-position targets on the Go1's natural stance width
# (0.253 m, hips at zero) instead of the cloned dog's narrow one (session 8 there: with
# reward.terms.foot_position=0.6 as well, falls over every phase 25.6 % -> 7.4 %, but no trot).
#   python -m synloco.train +experiment=synloco +stage=push resume=runs/<run>/checkpoint_last.pt
defaults:
  - trot
env:
  task:
    push_interval_s: 5.0
    push_jitter_s: 1.0
reward:
  foot_position_width: 0.253
