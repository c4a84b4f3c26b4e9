# wandb, offline: no account or network needed; `wandb sync runs/<run>/wandb` uploads later.
mode: offline
project: synloco
entity: null
log_every: 1
progress: true
