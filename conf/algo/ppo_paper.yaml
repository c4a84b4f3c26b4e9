# The default: SYNLOCO Table II, which is legged_gym's PPO (rsl_rl): 4096 robots x 24 steps = 98,304
# frames per iteration, 4 mini-batches of 24,576, 5 epochs, adaptive lr with desired KL 0.01, and
# rsl_rl's loss details (advantages normalised over the batch, clipped value loss, gradient norm
# clipped per network). Measured on 2 cores (results/learning_efficiency/): with this batch the
# adaptive lr runs at 0.7-3.4e-3 as in legged_gym, the no-planner anchor's lin-vel error passes 0.5 m/s
# at 9.0 M env steps, and an iteration runs about 9 k env frames/s (bfloat16 hidden layers); at 256 robots
# the lr sits at 1-2e-4 and neither this loop nor rsl_rl's learns to walk to a command in 1.8 M steps.
# With rsl_rl's mini-batch order, over seeds 0 and 1 the linear-velocity error passes 0.5 m/s at 15.7 M
# env steps, 0.97 of rsl_rl's 16.3 M (reshuffled every epoch: 18.0 M, 1.11).
num_envs: 4096
steps_per_env: 24
num_minibatches: 4
epochs: 5
iterations: 300  # 29.5 M env steps, legged_gym's flat-ground budget
lr: 1.0e-3
adaptive_lr: true
desired_kl: 0.01
gamma: 0.99  # 0.995 (a 4 s horizon): seed 1's falls under the training push 7.9 -> 5.2 % (fast), 12.6 -> 10.7 % (menagerie),
             # but no trot at 0.25-0.5 m/s and a joystick yaw error of 0.146 / 0.171 rad/s (results/recipe/gamma/)
lmbda: 0.95
entropy_coef: 0.01
clip_epsilon: 0.2
value_coef: 1.0
max_grad_norm: 1.0
noise_std_max: null  # cap on the action std (None: free, as rsl_rl)
advantage_norm: batch
value_clip: 0.2
grad_clip: separate
minibatch_order: fixed  # rsl_rl's: one permutation per iteration, the same mini-batches every epoch (reshuffle: a new one each epoch)
precision: auto  # bfloat16 where the CPU multiplies it in hardware, else float32 (synloco.modules.policy.MLP)
