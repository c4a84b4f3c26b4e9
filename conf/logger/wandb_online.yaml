defaults: [wandb_offline, _self_]
mode: online
