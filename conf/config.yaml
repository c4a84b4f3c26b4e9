# Training (SYNLOCO phase 2): python -m synloco.train [+experiment=NAME] [key=value ...]
# Groups over the typed schema synloco.config.TrainConfig; experiments are diffs.
defaults:
  - train_schema
  - env: go1
  - cpg: synloco
  - planner: cloned
  - reward: synloco
  - algo: ppo_paper
  - curriculum: impulse
  - recipe: synloco   # what changes during the run, and when: from scratch to tracking (none: the paper's fixed values)
  - logger: wandb_offline
  - override hydra/job_logging: stdout
  - _self_
# experiments are added on the command line: +experiment=NAME (conf/experiment/)

name: synloco
seed: 0
resume: null
init_from: null  # a checkpoint whose networks start a new run (see synloco.checkpoint.warm_start)
run_dir: null
checkpoint_every: 100
torch_threads: 2

policy:
  # Asymmetric actor-critic (not in the paper, which does not say what its critic sees):
  # the critic also reads the trunk velocity the actor lacks, so it can value velocity
  # tracking. [] = the symmetric critic. Valid keys: synloco.modules.policy.PRIVILEGED.
  critic_privileged: [base_lin_vel]
  # Both networks also read the H observations before the current one (not in the paper, whose
  # actor sees one observation): the env's observation_history. 0 = the paper's actor.
  # 5 on seed 1 of recipe=synloco: falls 6.4 / 12.2 % against 7.9 / 12.6 %, no trot at 0.25-0.5 m/s,
  # 1.3 times the training time (results/recipe/obs_history/)
  obs_history: 0

# Hydra writes nothing of its own: a run's folder is run_dir, else runs/go1__<name>__<seed>__<time>
# (task__experiment__seed__time), holding config.yaml, metrics.jsonl, checkpoints and the wandb run;
# a sweep job's folder is hydra.sweep.subdir under multirun/<time>/. Logs go to the terminal only.
hydra:
  output_subdir: null
  run:
    dir: .
  sweep:
    dir: multirun/${now:%Y%m%d-%H%M%S}
    subdir: go1__${name}__${seed}__${hydra.job.num}  # the job number: one folder per job, whatever is swept
  job:
    chdir: false
