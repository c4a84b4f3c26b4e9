# PPO sized for a 2-core CPU (the README's default). The paper's values: algo=ppo_paper.
num_envs: 256
steps_per_env: 24
num_minibatches: 4
epochs: 5
iterations: 1500
lr: 1.0e-3
adaptive_lr: true
desired_kl: 0.01
gamma: 0.99
lmbda: 0.95
entropy_coef: 0.01
clip_epsilon: 0.2
value_coef: 1.0
max_grad_norm: 1.0
noise_std_max: null  # cap on the action std (None: free, as rsl_rl)
