# A small batch for quick runs: 256 robots x 24 steps = 6144 frames per iteration (4 mini-batches of
# 1536), with torchrl's loss details (advantages normalised per mini-batch, plain value loss, one
# gradient-norm clip over both networks, a new mini-batch permutation every epoch). The shipped policy
# and results/reference/ trained with it; it learns far slower per env step than the default
# (results/learning_efficiency/).
defaults:
  - ppo_paper
  - _self_
num_envs: 256
iterations: 1500
advantage_norm: minibatch
value_clip: null
grad_clip: joint
minibatch_order: reshuffle
precision: auto  # bfloat16 where the CPU multiplies it in hardware, else float32 (synloco.modules.policy.MLP)
