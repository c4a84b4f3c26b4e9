"""How pushed robots fall: falls per push by the push's direction in the body frame, roll and pitch
just before the fall, time from push to fall.

256 robots under the training randomisation and commands with the push every 5 s at every phase,
800 steps (16 s), deterministic actions (``--stochastic``: sampled). Session 8, README.md.

    MUJOCO_GL=disable python results/push_recovery/diag_falls.py CHECKPOINT [--stochastic]
"""
import sys, numpy as np, torch
from torchrl.envs.utils import ExplorationType, set_exploration_type
from synloco.eval.metrics import pitch_roll_from_quat
from synloco.policy_io import load_policy, make_eval_env
pol = load_policy(sys.argv[1]); policy = pol.policy
env = make_eval_env(pol, 256, task={"push_interval_s": 5.0, "push_jitter_s": 1.0}, seed=123)
torch.manual_seed(1)
task = env.base_env.task; b = env.base_env.task.backend
T = 800; td = env.reset(); events = []; pending = {}
def yaw(q):  # ZYX Euler yaw of wxyz quaternions (roll and pitch: synloco.eval.metrics)
    w, x, y, z = q.T
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM if "--stochastic" in sys.argv else ExplorationType.DETERMINISTIC):
    for t in range(T):
        td = policy(td); lp = task.last_push.copy()
        q_before = b.qpos[:, 3:7].copy()
        td, td_next = env.step_and_maybe_reset(td)
        term = td["next", "terminated"].squeeze(-1).numpy()
        p, r = pitch_roll_from_quat(q_before)
        for i in np.flatnonzero(term):
            if i in pending:
                t0, dvb = pending.pop(i); events.append((dvb[0], dvb[1], t - t0, np.degrees(r[i]), np.degrees(p[i]), 1))
        for i in np.flatnonzero((task.last_push != lp).any(1)):
            if i in pending: events.append((*pending.pop(i)[1], -1, 0, 0, 0))
            a = yaw(b.qpos[i, 3:7]); cy, sy = np.cos(a), np.sin(a)
            dv = task.last_push[i]; pending[i] = (t, np.array([cy * dv[0] + sy * dv[1], -sy * dv[0] + cy * dv[1]]))
        for i in np.flatnonzero(td["next", "truncated"].squeeze(-1).numpy()): pending.pop(i, None)
        td = td_next
e = np.array([x for x in events if x[5] == 1]); s = np.array([x for x in events if x[5] == 0])
print("falls", len(e), "survived", len(s))
print("time to fall (steps): median %.0f, p10 %.0f, p90 %.0f" % tuple(np.percentile(e[:, 2], [50, 10, 90])))
print("|roll| at fall: median %.0f deg; |pitch| median %.0f deg; roll>45: %.2f, pitch>45: %.2f" % (
    np.median(abs(e[:, 3])), np.median(abs(e[:, 4])), (abs(e[:, 3]) > 45).mean(), (abs(e[:, 4]) > 45).mean()))
def sector(v):
    a = np.degrees(np.arctan2(v[:, 1], v[:, 0])); return np.select([abs(a) < 45, abs(a) > 135, a > 0], ["fwd", "back", "left"], "right")
se, ss = sector(e[:, :2]), sector(np.array([x[:2] for x in events if x[5] == 0]))
for k in ("fwd", "back", "left", "right"):
    nf, ns = (se == k).sum(), (ss == k).sum(); print(f"  push {k:5s}: fall {nf}/{nf + ns} = {nf / max(nf + ns, 1):.2f}")
