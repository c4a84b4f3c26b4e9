"""The cloned planner alone drives the Go1 (residual zero): how long it stays up, how far it goes.

SYNLOCO Sec. I: open-loop CPGs produce rhythmic gaits but cannot balance; the
RL feedback controller is what makes them walk. This measures the baseline the
residual policy starts from::

    MUJOCO_GL=disable python -m synloco.eval.open_loop [--robots 16] [--seconds 20] [--out outputs/open_loop]

Flat ground, no domain randomisation, no pushes, no noise; each robot starts
from the planner's phase 0 with its own small spawn randomisation.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import numpy as np
import torch

from synloco import keys as K
from synloco.envs.batched import Go1Env
from synloco.envs.task import TaskConfig
from synloco.modules.planner import GaitPlanner, load_default_planner


def run_open_loop(planner: GaitPlanner, robots: int = 16, seconds: float = 20.0, seed: int = 0) -> dict:
    """Roll the planner's baseline with zero residual; per-robot fall time and travel."""
    task = TaskConfig(randomize=False, noise=False, push_interval_s=0.0, episode_length_s=seconds,
                      vx_range=(0.0, 0.0), vy_range=(0.0, 0.0), wz_range=(0.0, 0.0))
    env = Go1Env(num_envs=robots, task=task, seed=seed)
    env.reset()
    net = planner.network
    o = net.init_state.expand(robots, 2).clone()
    steps = int(round(seconds / env.control_dt))
    alive = np.ones(robots, bool)
    fall_step = np.full(robots, steps)
    xy0 = env.backend.qpos[:, 0:2].copy()
    trace = {"x": [], "y": [], "height": [], "foot_z": [], "contact": []}
    for t in range(steps):
        with torch.no_grad():
            q = net(o)
        td = env.step(_step_input(env, q))["next"]
        o = net.step(o)
        fell = td["terminated"][:, 0].numpy() & alive
        fall_step[fell] = t + 1
        alive &= ~fell
        trace["x"].append(env.backend.qpos[:, 0].copy())
        trace["y"].append(env.backend.qpos[:, 1].copy())
        trace["height"].append(td[K.BASE_HEIGHT][:, 0].numpy().copy())
        trace["foot_z"].append(env.backend.site_xpos[:, env.task.foot_sites, 2].copy())
        trace["contact"].append(td[K.FOOT_CONTACT].numpy().copy())
    trace = {k: np.asarray(v) for k, v in trace.items()}
    last = np.clip(fall_step - 1, 0, steps - 1)
    travel = np.stack([trace["x"][last, np.arange(robots)] - xy0[:, 0],
                       trace["y"][last, np.arange(robots)] - xy0[:, 1]], -1)
    return {"dt": env.control_dt, "fall_time_s": fall_step * env.control_dt, "survived": fall_step == steps,
            "travel_xy_m": travel, "trace": trace, "seconds": seconds}


def _step_input(env, q):
    from tensordict import TensorDict

    n = env.batch_size[0]
    return TensorDict({"action": torch.zeros(n, 12), K.Q_BASE_INPUT: q}, batch_size=env.batch_size)


def plot_open_loop(result: dict, path: Path) -> Path:
    from matplotlib.figure import Figure

    tr, dt = result["trace"], result["dt"]
    t = np.arange(len(tr["x"])) * dt
    fig = Figure(figsize=(10, 7), constrained_layout=True)
    ax = fig.subplots(3, 1, sharex=True)
    for i in range(tr["x"].shape[1]):
        end = int(round(result["fall_time_s"][i] / dt))
        ax[0].plot(t[:end], tr["x"][:end, i] - tr["x"][0, i], lw=0.8)
        ax[1].plot(t[:end], tr["height"][:end, i], lw=0.8)
    ax[0].set_ylabel("forward travel x [m]")
    ax[1].set_ylabel("trunk height [m]")
    end0 = int(round(result["fall_time_s"][0] / dt))
    for f, name in enumerate(K.LEG_NAMES):
        ax[2].plot(t[:end0], tr["foot_z"][:end0, 0, f], label=name, lw=0.9)
    ax[2].set_ylabel("foot height, robot 0 [m]")
    ax[2].set_xlim(0, max(1.0, float(result["fall_time_s"].max())))
    ax[2].set_xlabel("time [s]")
    ax[2].legend(ncol=4, fontsize=8)
    ax[0].set_title("Cloned CPG planner alone (residual zero), flat ground")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def main() -> None:
    os.environ.setdefault("MUJOCO_GL", "disable")
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robots", type=int, default=16)
    p.add_argument("--seconds", type=float, default=20.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="outputs/open_loop", help="folder (default outputs/open_loop, ignored by git)")
    args = p.parse_args()
    res = run_open_loop(load_default_planner(), args.robots, args.seconds, args.seed)
    out = Path(args.out)
    png = plot_open_loop(res, out / "open_loop.png")
    summary = {
        "command": f"python -m synloco.eval.open_loop --robots {args.robots} --seconds {args.seconds} "
                   f"--seed {args.seed} --out {args.out}",
        "robots": args.robots, "seconds": args.seconds,
        "fall_time_s_mean": float(res["fall_time_s"].mean()), "fall_time_s_min": float(res["fall_time_s"].min()),
        "fall_time_s_max": float(res["fall_time_s"].max()), "survived_fraction": float(res["survived"].mean()),
        "forward_travel_m_mean": float(res["travel_xy_m"][:, 0].mean()),
        "forward_travel_m_std": float(res["travel_xy_m"][:, 0].std()),
        "lateral_travel_m_mean": float(res["travel_xy_m"][:, 1].mean()),
        "fall_time_s": res["fall_time_s"].round(2).tolist(),
        "travel_x_m": res["travel_xy_m"][:, 0].round(3).tolist(),
    }
    (out / "open_loop.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps({k: v for k, v in summary.items() if not isinstance(v, list)}, indent=2))
    print(f"plot: {png}")


if __name__ == "__main__":
    main()
