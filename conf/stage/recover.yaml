# @package _global_
# A training stage (keeps the experiment's name, so a run resumes across it): the swing stage with a training
# episode ending, as an evaluation fall does, when the trunk, a hip or a thigh touches the ground
# (env.task.termination=non_foot; the paper's and legged_gym's training ends on the trunk only). A third of
# the evaluation falls of the session-9 default were a hip or thigh down with the trunk up, which training
# never ended on. The shipped policy (results/push_recovery/README.md, session 10): the session-9 default,
# 1000 iterations of +stage=swing env.task.push_interval_s=2.5, 1000 of +stage=recover
# env.task.push_interval_s=2.5, then 1000 of +stage=recover (falls 7.0 -> 3.5 %, held out 5.5 -> 2.0 %).
#   python -m synloco.train +experiment=synloco +stage=recover resume=runs/<run>/checkpoint_last.pt
defaults:
  - swing
env:
  task:
    termination: non_foot
