"""How a policy with planner.phase_rate uses its rate action around the training push.

    python results/recipe/phase_rate/rate_use.py CHECKPOINT CONTACT ROBOTS > rate_use_<contact>.json

Runs the evaluation's training_pushes scenario (evaluation seed 0) and prints the mean and std of the
clipped rate action u while walking before the push, and its mean over the robots still standing from
25 steps before to 49 after each robot's push (keys: steps from the push, every 5th), for all robots and
for those pushed within about 45 deg of their heading ("forward"). The rhythm runs at 1 + r u times the
planner's own.
"""
import sys, json, numpy as np, torch
from torchrl.envs.utils import step_mdp
from hydra import compose, initialize_config_dir
from synloco import evaluate as E
from synloco.policy_io import load_policy
ckpt, contact, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
torch.set_num_threads(2)
with initialize_config_dir(config_dir="/work/main/conf", version_base=None):
    cfg = compose("evaluate", overrides=[f"checkpoint={ckpt}", f"contact={contact}", "nthread=2"])
pol = E._with_nthread(load_policy(ckpt), 2)
sc = E.robustness_scenarios(cfg, selected=False)["training_pushes"]
env = E.make_protocol_env(pol, cfg, n, model=sc.model, task=sc.task)
base = env.base_env; task = base.task; dt = base.control_dt; d = E.durations(cfg)
settle, steps = int(round(d.settle / dt)), int(round(sc.duration_s / dt))
td = env.reset(); U = []; alive = np.ones(n, bool); A = []
for k in range(settle + steps):
    cmd = np.zeros((n, 3)) if k < settle else np.tile([sc.vx, 0, 0], (n, 1))
    base.set_commands(cmd.copy(), td)
    td = env.step(E.act(pol, td))
    U.append(td["action"][:, 12].clamp(-1, 1).numpy().copy())
    alive &= ~td["next"]["terminated"].reshape(n).numpy(); A.append(alive.copy())
    td = step_mdp(td)
U = np.stack(U); A = np.stack(A); kp = task.push_step - 1
rel = np.arange(-25, 50)
win = np.stack([U[kp + r, np.arange(n)] for r in rel])  # (R, N)
ok = np.stack([A[kp + r, np.arange(n)] for r in rel])
fwd = np.cos(np.arctan2(task.last_push[:, 1], task.last_push[:, 0]) - task.last_push_heading) > 0.7
out = {"mean_u_walking": float(U[settle:kp.min() - 5].mean()), "std_u_walking": float(U[settle:kp.min() - 5].std())}
for name, m in (("all", np.ones(n, bool)), ("forward", fwd)):
    mu = [float(np.nanmean(np.where(ok[i] & m, win[i], np.nan))) for i in range(len(rel))]
    out[name] = {int(r): round(v, 3) for r, v in zip(rel, mu) if r % 5 == 0}
print(json.dumps(out))
