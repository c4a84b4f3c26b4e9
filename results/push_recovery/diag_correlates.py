"""What the falls after the training push depend on: friction, trunk mass, push size and direction in the
body frame, the planner's phase at the push. One push per robot at 5 s +- 1 s, v*_x = 0.5 m/s, 10 s,
the training randomisation, deterministic actions. Session 10, README.md.

    MUJOCO_GL=disable python results/push_recovery/diag_correlates.py CHECKPOINT [NUM_ROBOTS] [SEED]
"""
import sys, numpy as np, torch
from torchrl.envs.utils import ExplorationType, set_exploration_type
from synloco import keys as K
from synloco.policy_io import load_policy, make_eval_env
pol = load_policy(sys.argv[1]); policy = pol.policy
n = int(sys.argv[2]) if len(sys.argv) > 2 else 512; seed = int(sys.argv[3]) if len(sys.argv) > 3 else 7
env = make_eval_env(pol, n, task={"push_interval_s": 5.0, "push_max_vel": 1.8, "push_jitter_s": 1.0,
                                  "vx_range": [0.5, 0.5], "vy_range": [0.0, 0.0], "wz_range": [0.0, 0.0],
                                  "episode_length_s": 100.0}, seed=seed)
torch.manual_seed(seed)
task = env.base_env.task; b = task.backend
T = 500; td = env.reset()
fric = b._friction[:, task.foot_geoms[0], 0].copy()  # this episode's draws (after the reset)
mass = b._mass[:, task.trunk_body].copy() - task.trunk_mass0
pushed = np.full(n, -1); dvb = np.zeros((n, 2)); phase = np.zeros(n)
fell = np.zeros(n, bool); alive = np.ones(n, bool)
def yaw(q):
    w, x, y, z = q.T
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
    for t in range(T):
        td = policy(td); lp = task.last_push.copy()
        td, td_next = env.step_and_maybe_reset(td)
        term = td["next", "terminated"].squeeze(-1).numpy()
        fell |= term & alive & (pushed >= 0); alive &= ~term
        new = np.flatnonzero((task.last_push != lp).any(1) & (pushed < 0) & alive)
        a = yaw(b.qpos[new, 3:7]); cy, sy = np.cos(a), np.sin(a); dv = task.last_push[new]
        dvb[new] = np.stack([cy * dv[:, 0] + sy * dv[:, 1], -sy * dv[:, 0] + cy * dv[:, 1]], -1)
        pushed[new] = t
        if K.CPG_STATE in td["next"].keys():
            st = td["next", K.CPG_STATE][new].numpy(); phase[new] = np.arctan2(st[:, 1], st[:, 0])
        td = td_next
ok = pushed >= 0; print(f"robots pushed {ok.sum()} of {n}; fell after the push {fell[ok].sum()} "
                        f"({fell[ok].mean():.1%}); fell before {(~alive & ~fell).sum()}")
f, s = fell[ok], np.linalg.norm(dvb[ok], axis=1)
def table(name, x, edges):
    print(f"{name}:"); idx = np.digitize(x, edges[1:-1])
    for i in range(len(edges) - 1):
        m = idx == i; print(f"  {edges[i]:6.2f}-{edges[i + 1]:6.2f}: {f[m].sum():3d}/{m.sum():3d} = {f[m].mean() if m.any() else 0:.2f}")
table("push size |dv| (m/s)", s, [0, 0.6, 1.2, 1.8, 2.2, 2.6])
ang = np.degrees(np.arctan2(dvb[ok, 1], dvb[ok, 0]))
table("push direction (deg, 0 fwd, 90 left)", ang, [-180, -135, -45, 45, 135, 180])
big = s > 1.8
print("pushes > 1.8 m/s by direction:")
for lo, hi, k in [(-45, 45, "fwd"), (45, 135, "left"), (-135, -45, "right")]:
    m = big & (ang >= lo) & (ang < hi); print(f"  {k}: {f[m].sum()}/{m.sum()}")
m = big & (abs(ang) >= 135); print(f"  back: {f[m].sum()}/{m.sum()}")
table("foot friction", fric[ok], [0.5, 0.75, 1.0, 1.25])
table("trunk mass offset (kg)", mass[ok], [-1, -0.33, 0.33, 1])
table("lateral |dv_y| (m/s)", abs(dvb[ok, 1]), [0, 0.6, 1.2, 1.5, 1.8])
if phase.any(): table("planner phase at push (rad)", phase[ok], list(np.linspace(-np.pi, np.pi, 7)))
