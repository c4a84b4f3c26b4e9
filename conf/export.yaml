# One deployable TorchScript module: python -m synloco.export [checkpoint=PATH] [out=policy.pt]
# Schema: synloco.export.ExportConfig (checkpoint null: the shipped policy).
defaults:
  - export_schema
  - override hydra/job_logging: stdout
  - _self_

# Hydra writes nothing of its own (no run folder, no log file): the output is the module at out.
hydra:
  output_subdir: null
  run:
    dir: .
  job:
    chdir: false
