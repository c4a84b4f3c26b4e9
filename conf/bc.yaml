# Behaviour cloning of the gait planner (SYNLOCO Sec. III-B; docs/paper_readings.md Sec. 3): python -m synloco.bc
defaults:
  - cpg: synloco
  - override hydra/job_logging: stdout
  - _self_

data_dir: null               # null: $SYNLOCO_DATA, else ../shared/data next to the repo
clip: motions/dog_trot.txt   # relative to data_dir, or absolute
leg_scale: null              # null: Go1 / Laikago sagittal leg length, 0.426 / 0.5032 = 0.8466
foot_raise: 0.064            # raise every foot, i.e. lower the body, so the mean pose ~ Go1 home [m]
harmonics: 6                 # Fourier harmonics of the periodic (seam-free) demo fit
samples_per_cycle: 128       # demo samples over one cycle, split train / validation
val_fraction: 0.3            # 7:3 split (paper)
seed: 0
ridge: 1.0e-4                # closed-form warm start regulariser
adam:
  lr: 1.0e-3
  iterations: 2000
  joint_limit_weight: 100.0  # penalty per rad^2 outside the Go1 joint ranges
output_dir: null             # null: Hydra's run directory, outputs/bc/<time>
weights_path: null           # null: <output_dir>/planner.pt
plots: true

hydra:
  run:
    dir: outputs/bc/${now:%Y%m%d-%H%M%S}  # the weights, plots and the run's config (.hydra/); logs to the terminal
