# @package _global_
# From random actor weights, in one run at the default batch (algo=ppo_paper): the commands a user drives
# with, then, once the policy follows v*_x, the exploration noise narrows in two steps, the gait readings
# and pushes at every gait phase come in, the velocity reward sharpens and a share of the episodes walk on
# slopes. Each trigger is a measured threshold, so a slower seed changes phase later. results/recipe/symmetry/
# has what seeds 0 and 1 reached with it, feet_clearance/ and seed1/ the same without the mirror loss, yaw_weight/
# also without the clearance cost, stance_floor/ also with the
# paper's yaw weight, results/recipe/ also without reward.foot_position_floor, and paper_commands/ its
# flat-ground version on the paper's commands.
#   python -m synloco.train recipe=synloco
# Why each value (docs/paper_readings.md Sec. 4-6):
# - The triggers read the v_x command slope (train/vx_command_slope: 0 standing, 1 following v*_x), which
#   does not move with the command ranges as the tracking term does. On the paper's +-1 commands, seed 0
#   passed 0.6 at iteration 216 and 0.72 at 284.
# - With the std free it stays near its initial 1.0 (1.04 at 21 M env steps), and the noise slows a robot
#   walking to its command: capped at 0.5 (seed 0, iteration 216) the slope rose from 0.59 to 0.73 and the
#   yaw error fell from 0.42 to 0.30 rad/s within 10 iterations. Capped early instead (iteration 32) the
#   yaw error fell as fast but v_x stopped learning: slope 0.12 and lin-vel error 0.83 m/s at iteration 96,
#   against 0.20 and 0.74 uncapped (results/recipe/paper_commands/early_cap/).
# - tracking_sigma 0.25 (the paper's) scores a 14 % overshoot at 0.25 m/s 0.995 of 1; 0.1 takes 1.2 % of
#   the term for it. With 0.25 the gait phase overshot slow commands (0.28 m/s at 0.25, 0.59 at 0.5).
recipe:
  name: synloco
  phases:
    # The evaluated envelope (forward 0-1 m/s, sideways +-0.5 m/s, turning +-1 rad/s) instead of the paper's
    # uniform +-1 m/s on both axes, half of which asks for walking backwards: seed 0's v_x command slope
    # passed 0.5 at 6.5 M env steps (iteration 66) where on the paper's commands it took 19.7 M.
    # The pushes stay the config's (1.8 m/s every 15 s) until the gait phase: the impulse curriculum's
    # trigger (the tracking term above 0.7) reads the paper's commands, and on this envelope, where standing
    # still already scores 0.33, the term passed 0.7 at iteration 59 and the curriculum climbed 9 levels in
    # 10 iterations (2.7 m/s every 5.8 s): 95 % of episodes then ended in a fall.
    - name: commands
      at_iteration: 1
      set:
        env.task.vx_range: [0.0, 1.0]
        env.task.vy_range: [-0.5, 0.5]
        curriculum.enabled: false
    - name: noise_half
      when: {metric: train/vx_command_slope, above: 0.55, for_iterations: 10}
      set:
        algo.noise_std_max: 0.5
    - name: noise_low
      when: {metric: train/vx_command_slope, above: 0.7, for_iterations: 10}
      set:
        algo.noise_std_max: 0.3
    # The gait: the readings that gave the shipped policy its trot (conf/recipe/shipped.yaml,
    # docs/paper_readings.md Sec. 4-5) and pushes every 5 s at every gait phase. From the 29.5 M-step policy
    # of the two std caps, 40 iterations of these values took the gait from "other" at every speed (rear
    # feet dragged 10-50 cm) to a trot at 0.75 and 1 m/s and at half the robots at 0.5 m/s, and the falls
    # under the training push from 41 % to 31 %. The trigger counts from the iteration after noise_low, so
    # it comes 10 later.
    # lr_min: the adaptive learning rate had fallen to 0.8-1.7e-4 under the std caps (a narrower Gaussian
    # turns the same change of the mean into a larger KL). 76 iterations into this phase (seed 0, iteration
    # 360) the floor at 3e-4 against none: diagonal correlation 0.14 / 0.39 / 0.64 / 0.67 against 0.06 /
    # 0.24 / 0.32 / 0.49 at 0.25-1 m/s, trot at 0.75 and 1 m/s against at 1 m/s for half the robots, yaw
    # drift 0.014-0.045 against 0.018-0.108 rad/s.
    # With heading commands (heading_prob 0.5) from the first phase, and the non-foot termination and
    # air_time_target 0.3 here, seed 0 drifted less straight ahead (0.04-0.11 against 0.05-0.15 rad/s)
    # but rolled more (std 2.7-3.1 against 1.8-2.2 deg) and fell more under the training push
    # (14.5 % against 10.5 %): results/recipe/heading_commands/. Heading commands alone rolled and fell
    # as much (std 2.5-3.4 deg, 18.0 % falls) and turned 29 deg in 10 s on the 10 deg uphill against
    # 119: results/recipe/heading_only/.
    - name: gait
      when: {metric: train/vx_command_slope, above: 0.65, for_iterations: 10}
      set:
        reward.foot_position_sigma: 0.002
        reward.foot_position_stride_speed: 0.93
        # turning and sideways commands move the foot targets too (seed 0: lateral joystick error
        # 0.17 -> 0.08 m/s against the forward stride with the clone, results/recipe/)
        reward.foot_position_stride: twist
        planner.stance_width: 0.2535
        reward.terms.foot_position: 0.6
        reward.terms.swing_contact: -1.0
        env.task.push_interval_s: 5.0  # 1.8 m/s, jitter 1 s
        algo.lr_min: 3.0e-4
        # the yaw term at the linear one's weight (the paper's 0.5 halves it): seed 0's joystick w_z error
        # 0.295-0.324 -> 0.128-0.164 rad/s, turning gain 0.65 -> 0.84-0.88 (results/recipe/yaw_weight/)
        reward.terms.tracking_ang_vel: 1.0
        # a cost on feet swept low over the ground (|h - 0.08 m| sqrt(|v_xy|) per foot): seed 0's rear feet
        # cleared 4.0-7.1 cm against 2.5-4.5 cm at 0.25, 0.75 and 1 m/s, the heading change after a push fell
        # from 32-44 to 8-18 deg and on the downhill from 15-27 to 4-6 deg, falls under menagerie 16.4 ->
        # 12.1 %; the roll std at 1 m/s rose from 1.9 to 2.2 deg under fast (results/recipe/feet_clearance/)
        reward.terms.feet_clearance: -1.0
        # a mirror loss on the actor (|mu(S x) - M mu(x)|^2, synloco.modules.symmetry): seed 1's falls after pushes
        # towards its left 40-45 -> 12-14 % (its right 0-7 -> 3-10 %), the diagonal correlation at 0.5 m/s
        # 0.13-0.42 -> 0.51-0.71 on both seeds, joystick errors 0.095-0.108 / 0.086-0.089 m/s, 0.105-0.138 rad/s;
        # at 0.25 m/s it overshoots more under fast (0.294-0.301 m/s) and seed 1 rolls 2.1-3.1 deg at 0.75-1 m/s
        # (results/recipe/symmetry/)
        algo.symmetry_coef: 1.0
        # reward.push_grace_s stays 0: both planner terms off for 1 s after each push raised seed 0's falls
        # under the training push to 9.4 / 17.2 % (fast / menagerie; 7.4 / 13.3 %) (results/recipe/push_grace/)
        # reward.air_time_target stays 0.5: 0.3 here kept seed 0's rear feet down in 75-78 % of their planned
        # swing at 0.5 m/s (48-50 %) and lost the trot at 0.25-0.5 m/s on both presets, though falls under fast
        # dropped 7.4 -> 4.3 % (menagerie 9.8 -> 10.2 %) (results/recipe/air_time_target/)
        # env.task.mix_contact_prob stays 0: half the episodes under the Menagerie contacts from here left seed
        # 0's falls under the training push at 8.5 / 14.9 % (fast / menagerie, three draws pooled), lost its
        # heading (22-27 deg on the 10 deg uphill, 29-30 deg after a push) and took 37 % longer (results/recipe/contact_mix/)
    # the gait phase sets the slope back (seed 0: 0.72 -> 0.58, back at 0.70 60 iterations later)
    - name: sharp_tracking
      when: {metric: train/vx_command_slope, above: 0.65, for_iterations: 20}
      set:
        reward.tracking_sigma: 0.1
    # half the episodes on a slope of up to 12 deg, rising towards any direction: the robot meets the
    # evaluated 10 deg uphill, downhill and across
    - name: slopes
      when: {metric: train/vx_command_slope, above: 0.65, for_iterations: 10}
      set:
        env.task.slope_prob: 0.5
        env.task.slope_deg_range: [0.0, 12.0]
    # The pushes stay at the evaluation's 1.8 m/s: 2.2 m/s from here halved seed 0's falls under fast (7.4 ->
    # 3.5 %; menagerie 9.8 -> 7.8 %) but lost its trot at 0.5 m/s (1-3 of 8 robots) and rolled 2.1-2.6 deg at
    # 1 m/s (results/recipe/push_max_vel/). On seed 1, from the gait phase, they left the falls at 6.2 / 12.2 %
    # (7.9 / 12.6 %; the strongest pushes toppled 10.7 % against 24.8 % under fast) and turned it 36 deg on the
    # 10 deg uphill against 14-18 (results/recipe/push_max_vel_s1/).
    # Over the last 60 iterations only (a phase at iteration 241) they left the falls at 7.4 / 12.9 % and
    # lost the trot at 0.25 m/s (results/recipe/late_push/).
    # No later phase: 150 iterations of the non-foot termination and pushes every 2.5 s after this one left
    # seed 0's falls under the training push at 7.4 / 12.1 % (fast / menagerie; 7.8 / 12.1 % without) and
    # slowed it on the 10 deg uphill to 36 / 68 % of the command (58 / 96 %): results/recipe/recover/.
# the slopes phase tilts each robot's own floor: a plane on a mocap body, level until a slope is drawn
# (the flat ground's physics bit for bit until then)
env:
  model:
    ground: tilted
# reward.base_height_target stays the config's 0.27 m, where the planner's lowest feet lie 3-4.4 cm under
# the floor. At 0.307 m they stand on it: seed 0 then held its heading (drift 0.007-0.016 rad/s up to
# 0.75 m/s, 18-22 deg after pushes) but rolled more at 0.75-1 m/s (std 2.6-3.7 deg) and fell more under
# menagerie's contacts (20.7 % against 15.6 %): results/recipe/stance_height/.
# The clone's stance dips 2.5-4.5 cm under a foot on the floor below the 0.27 m trunk (a front foot at the
# end of its stance, a rear one at its start); its targets there are raised to the floor. Seed 0 against
# the same recipe without it: roll std 0.9-1.8 against 1.5-2.3 deg up to 0.75 m/s, straight-ahead drift
# 0.02-0.05 against 0.05-0.20 rad/s, joystick w_z error 0.295-0.324 against 0.345-0.354 rad/s
# (results/recipe/stance_floor/).
reward:
  foot_position_floor: -0.247
# the clone's left-right symmetric part (its dog swings the left thighs 6-10 % wider, and a policy on
# the clone drifts clockwise when asked to walk straight; docs/paper_readings.md Sec. 3)
planner:
  symmetric: true
