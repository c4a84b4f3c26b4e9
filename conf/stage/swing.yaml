# @package _global_
# A training stage (keeps the experiment's name, so a run resumes across it): the push stage with the
# planner's feet on the Go1's own stance width instead of the reward's (planner.stance_width), the foot
# term at twice the paper's weight, and the swing-contact term, which charges feet left on the ground
# while the planner lifts them. 1000 iterations of it resumed from the push-trained run at 2000 (a trot at
# every speed, falls 23.4 -> 9.4 %), then 1500 more (7.0 %; results/push_recovery/README.md, session 9:
# asked with env.task.push_interval_s=2.5, which the resume ignored until session 10) made the default of
# session 9; +stage=recover continues it (session 10).
#   python -m synloco.train +experiment=synloco +stage=swing resume=runs/<run>/checkpoint_last.pt
defaults:
  - push
planner:
  stance_width: 0.2535
reward:
  foot_position_width: null
  terms:
    foot_position: 0.6
    swing_contact: -1.0
