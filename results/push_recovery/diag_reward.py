"""Per-step reward around pushes: do robots that are about to fall earn less than nothing per step?

256 robots under the training randomisation with the push every 5 s at every phase, 800 steps (16 s),
stochastic actions. For each push, the 1.2 s after it: the mean reward of the robots that fall (until the
fall) and of those that do not, and each term's weighted share (session 8, README.md).

    MUJOCO_GL=disable python results/push_recovery/diag_reward.py results/push_recovery/jitter_it2000_resume.pt.gz
"""
import sys, numpy as np, torch
from synloco.policy_io import load_policy, make_eval_env
pol = load_policy(sys.argv[1]); cfg, policy, critic = pol.cfg, pol.policy, pol.critic
env = make_eval_env(pol, 256, task={"push_interval_s": 5.0, "push_jitter_s": 1.0}, seed=123)
torch.manual_seed(1)
task = env.base_env.task
T = 800
R = np.zeros((T, env.batch_size[0])); D = np.zeros_like(R, bool); P = np.zeros_like(R, bool); V = np.zeros_like(R)
terms = {}
td = env.reset()
with torch.no_grad():
    for t in range(T):
        td = policy(td)
        critic(td)
        V[t] = td["state_value"].squeeze(-1).numpy()
        lp = task.last_push.copy()
        td, td_next = env.step_and_maybe_reset(td)
        R[t] = td["next", "reward"].squeeze(-1).numpy()
        D[t] = td["next", "terminated"].squeeze(-1).numpy()
        P[t] = (task.last_push != lp).any(1)
        for k in td["next", "reward_terms"].keys():
            terms.setdefault(k, []).append(td["next", "reward_terms", k].squeeze(-1).numpy().copy())
        td = td_next
# windows after each push: 60 steps (1.2 s)
fall, surv = [], []
for t, i in zip(*np.nonzero(P)):
    if t + 60 >= T: continue
    w = R[t:t + 60, i]; d = D[t:t + 60, i]
    if d.any():
        k = int(np.argmax(d)); fall.append((w[:k + 1].mean(), k, V[t, i], V[t + 1, i] if t+1<T else 0))
    else:
        surv.append((w.mean(), w.min(), V[t, i], V[t + 1, i]))
fall, surv = np.array(fall), np.array(surv)
print("steps per push window; falls", len(fall), "survived", len(surv))
print("mean step reward, unpushed steps:", R[~P].mean(), " frac<0:", (R < 0).mean())
print("falls: mean reward until fall %.4f, steps to fall %.1f, V before %.3f after %.3f" % tuple(fall.mean(0)))
print("survivors: mean reward 1.2 s %.4f, min %.4f, V before %.3f after %.3f" % tuple(surv.mean(0)))
print("fraction of fall windows with mean reward < 0:", (fall[:, 0] < 0).mean(), "survivor windows:", (surv[:, 0] < 0).mean())
W = dict(cfg.reward.terms); dt = 0.02
mask_f = np.zeros_like(R, bool)
for t, i in zip(*np.nonzero(P)):
    if t + 60 >= T: continue
    d = D[t:t + 60, i]
    if d.any():
        mask_f[t:t + int(np.argmax(d)) + 1, i] = True
print("term: weighted mean per step in fall windows | elsewhere")
for k, v in terms.items():
    v = np.stack(v); w = W.get(k, 0.0) * dt
    print(f"  {k:18s} {w * v[mask_f].mean():+.4f} | {w * v[~mask_f].mean():+.4f}")
