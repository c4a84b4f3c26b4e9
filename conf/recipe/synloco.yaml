# From random actor weights, in one run at the default batch (algo=ppo_paper): the paper's setting
# until the policy responds to the command, then the exploration noise narrows in two steps and the
# velocity reward sharpens. Each trigger is a measured threshold, so a slower seed changes phase later.
#   python -m synloco.train recipe=synloco
# Why each value (docs/paper_readings.md Sec. 4-6): with the std free it stays near its initial 1.0
# (1.03 after 18 M env steps), and the noise slows a robot walking to its command, so the mean action
# learns to overshoot; capped at 0.5 and then 0.3 both tracking terms rose (the shipped policy's chain,
# results/reference/). tracking_sigma 0.25 (the paper's) scores a 14 % overshoot at 0.25 m/s 0.995 of 1.
name: synloco
phases:
  - name: noise_half
    when: {metric: reward/tracking_lin_vel, above: 0.45, for_iterations: 10}
    set:
      algo.noise_std_max: 0.5
  - name: noise_low
    when: {metric: reward/tracking_lin_vel, above: 0.6, for_iterations: 10}
    set:
      algo.noise_std_max: 0.3
  - name: sharp_tracking
    when: {metric: reward/tracking_lin_vel, above: 0.75, for_iterations: 10}
    set:
      reward.tracking_sigma: 0.1
