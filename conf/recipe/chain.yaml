# The training of synloco/assets/policy_chain.pt (synloco/assets/README.md, results/reference/,
# results/chain_policy/) as one run of 17,000 iterations on the CPU preset (256 robots x 24 steps):
#   python -m synloco.train +experiment=synloco recipe=chain algo=ppo_cpu algo.iterations=17000
# Each phase is one change of the chain of resumed runs it was trained in, at the iteration it was
# made; the reason beside each value is what the run measured before and after it
# (docs/paper_readings.md Sec. 4-6). tests/test_recipe.py checks each phase's
# values against the overrides of the chain's runs.
#
# Where one run differs from that chain: from iteration 9501 the chain was a new run started from
# the networks (init_from: a fresh Adam optimiser starting at algo.lr=1e-5, new episodes for every
# robot, torch's RNG reseeded); here the optimiser, its adaptive learning rate, the robots'
# episodes and the RNG go on.
name: chain
phases:
  # The reference run's pushes landed at fixed times of each episode: the planner restarts at phase 0
  # with every episode, so every push came at one of two gait phases (env.task.push_jitter_s).
  - name: pushes_at_fixed_times
    at_iteration: 1
    set:
      env.task.push_jitter_s: 0.0
  # The paper's joystick range (SYNLOCO Sec. V) instead of its uniform +-1 training range: under +-1 the
  # slope of v_x on v*_x grew by about 0.01 per 250 iterations (0.074 at 2346); here from 0.08 to 0.58 in
  # 1400. The push held at its start value (+-1.8 m/s every 15 s, the env's) instead of the impulse
  # curriculum, and a small entropy bonus (asked for; the resumed chain trained on with 0.01, since a
  # resume then loaded the checkpoint's loss coefficients over the config's).
  - name: joystick
    at_iteration: 2347
    set:
      env.task.vx_range: [0.0, 1.0]
      env.task.vy_range: [0.0, 0.0]
      curriculum.enabled: false
      algo.entropy_coef: 0.001
  # With the std near 1 (0.974 at 3749) the mean action learned to overshoot the command, because
  # noise slows the robot: capped at 0.5, both tracking terms rose within 40 iterations.
  - name: std_cap_half
    at_iteration: 3750
    set:
      algo.noise_std_max: 0.5
  # The cap at 0.3: |v* - v|_xy from 0.167 to 0.139 m/s, falls per finished episode 0.31 to 0.24.
  - name: std_cap
    at_iteration: 4856
    set:
      algo.noise_std_max: 0.3
  # tracking_sigma 0.05 (paper 0.25): at 0.25 a 14 % overshoot at 0.25 m/s still scored 0.995 of 1;
  # at 0.05, 0.977. Within 400 iterations v_x was within 6 % at every speed.
  - name: tracking_sigma
    at_iteration: 5401
    set:
      reward.tracking_sigma: 0.05
  # The planner's planted feet sweep back at 0.93 m/s whatever the command, so below that speed the
  # foot-position term paid for sliding feet: the target's stride scaled by v*_x / 0.93 m/s.
  - name: stride_speed
    at_iteration: 6001
    set:
      reward.foot_position_stride_speed: 0.93
  # foot_position_sigma 0.002 m^2 (paper 0.02): at 0.02 a rear foot dragged 3 cm under its planned swing
  # kept 0.96 of the term, less than the air-time term charges for stepping; at 0.002, 0.64. The rear
  # feet came off the ground within 200 iterations.
  - name: foot_sigma
    at_iteration: 6501
    set:
      reward.foot_position_sigma: 0.002
  # At 9500 the policy fell in 55.5 % of 20 s episodes with the push at any gait phase: the push every
  # 5 s at every phase (jitter 1 s) took that to 23.4 % in 2000 iterations.
  - name: push_any_phase
    at_iteration: 9501
    set:
      env.task.push_interval_s: 5.0
      env.task.push_jitter_s: 1.0
  # The push-trained policy's rear feet stayed down through their planned swing: the planner's feet on
  # the Go1's own stance width (0.2535 m), the foot term at twice the paper's weight, and the
  # swing-contact term. 1000 iterations brought the trot back at every speed and took the falls from
  # 23.4 % to 9.4 %; 1500 more, to 7.0 %.
  - name: swing
    at_iteration: 11501
    set:
      planner.stance_width: 0.2535
      reward.terms.foot_position: 0.6
      reward.terms.swing_contact: -1.0
  # Pushes every 2.5 s, twice as often, for the next 2000 iterations (this phase and the next; with the
  # last one they took the falls from 7.0 % to 3.5 %, no measurement of this phase alone).
  - name: push_2_5_s
    at_iteration: 14001
    set:
      env.task.push_interval_s: 2.5
  # A training episode ends, as an evaluation fall does, when the trunk, a hip or a thigh touches the
  # ground (the paper's and legged_gym's training ends on the trunk only): trained on the trunk alone,
  # a third of the evaluation falls were a hip or a thigh down with the trunk up.
  - name: recover
    at_iteration: 15001
    set:
      env.task.termination: non_foot
  # Back to the push every 5 s for the last 1000 iterations: falls 7.0 -> 3.5 % (2.0 % over three
  # evaluation draws, results/chain_policy/).
  - name: push_5_s
    at_iteration: 16001
    set:
      env.task.push_interval_s: 5.0
