# @package _global_
# A training stage (keeps the experiment's name, so a run resumes across it): the push stage with the
# planner's feet on the Go1's own stance width instead of the reward's (planner.stance_width), the foot
# term at twice the paper's weight, and the swing-contact term, which charges feet left on the ground
# while the planner lifts them (docs/paper_readings.md Sec. 5). From a push-trained policy whose rear
# feet stayed down through their planned swing, 1000 iterations brought the trot back at every speed
# and took the falls from 23.4 % to 9.4 %; 1500 more, to 7.0 %.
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
