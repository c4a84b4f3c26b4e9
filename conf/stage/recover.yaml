# @package _global_
# A training stage (keeps the experiment's name, so a run resumes across it): the swing stage with a training
# episode ending, as an evaluation fall does, when the trunk, a hip or a thigh touches the ground
# (env.task.termination=non_foot; the paper's and legged_gym's training ends on the trunk only,
# docs/paper_readings.md Sec. 4). Trained on the trunk alone, a third of the evaluation falls were a hip or
# a thigh down with the trunk up. The shipped policy's last 3000 iterations (synloco/assets/README.md):
# 1000 of +stage=swing env.task.push_interval_s=2.5, 1000 of +stage=recover env.task.push_interval_s=2.5,
# then 1000 of +stage=recover (falls 7.0 -> 3.5 %; 2.0 % over three evaluation draws).
#   python -m synloco.train +experiment=synloco +stage=recover resume=runs/<run>/checkpoint_last.pt
defaults:
  - swing
env:
  task:
    termination: non_foot
