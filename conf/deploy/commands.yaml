# The default command script of python -m synloco.deploy (script=PATH for another).
# A command [v*_x, v*_y (m/s), w*_z (rad/s)] holds from its t_s until the next command;
# a push [dv_x, dv_y] (m/s, world frame) is added to the trunk velocity at its t_s.
duration_s: 27.0
events:
  - {t_s: 0.0, command: [0.0, 0.0, 0.0]}    # land from the spawn
  - {t_s: 1.0, command: [0.25, 0.0, 0.0]}   # the paper's fixed forward commands, 4 s each
  - {t_s: 5.0, command: [0.5, 0.0, 0.0]}
  - {t_s: 9.0, command: [0.75, 0.0, 0.0]}
  - {t_s: 13.0, command: [1.0, 0.0, 0.0]}
  - {t_s: 17.0, command: [0.5, 0.0, 0.5]}   # turning left while walking
  - {t_s: 20.0, command: [0.5, 0.0, -0.5]}  # and right
  - {t_s: 23.0, command: [0.5, 0.0, 0.0]}
  - {t_s: 24.5, push: [0.0, 1.0]}           # shoves of 1 m/s, as the evaluation's pushes
  - {t_s: 26.0, push: [-1.0, 0.0]}
