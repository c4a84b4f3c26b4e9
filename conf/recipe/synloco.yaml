# From random actor weights, in one run at the default batch (algo=ppo_paper): the paper's setting
# until the policy walks to the commanded speed, then the exploration noise narrows in two steps and
# the velocity reward sharpens. Each trigger is a measured threshold, so a slower seed changes phase
# later. results/recipe/ has what one seed reached with it in 29.5 M env steps.
#   python -m synloco.train recipe=synloco
# Why each value (docs/paper_readings.md Sec. 4-6): with the std free it stays near its initial 1.0
# (1.04 at 21 M env steps), and the noise slows a robot walking to its command. Capped at 0.5 once
# tracking_lin_vel passes 0.45 (iteration 216 for seed 0), the v_x command slope rose from 0.59 to
# 0.73 and the yaw error fell from 0.42 to 0.30 rad/s within 10 iterations. Capped early instead
# (when the v_x slope first passed 0.1, iteration 32) the yaw error fell as fast but v_x stopped
# learning: slope 0.12 and lin-vel error 0.83 m/s at iteration 96, against 0.20 and 0.74 uncapped
# (results/recipe/early_cap/). tracking_sigma 0.25 (the paper's) scores a 14 % overshoot at
# 0.25 m/s 0.995 of 1.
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
