"""Bad inputs and faults from outside: refused where they enter, named, and never written over a good run."""

import json
import os
import re
import select
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
import yaml
from conftest import HISTORY, TINY
from hydra import compose, initialize_config_dir

import synloco.train as T
from synloco import keys as K
from synloco.checkpoint import CheckpointError, read_checkpoint
from synloco.envs.batched import Go1Env
from synloco.export import export_policy
from synloco.guards import NonFiniteError
from synloco.policy_io import load_policy

REPO = Path(__file__).resolve().parents[1]
CONF = str(REPO / "conf")
ACTOR_MLP = "actor_network_params.module.0.module.2.module.net"


def _cfg(*overrides):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        return compose("config", overrides=[*TINY, *overrides])


def _edited(src, dst: Path, edit) -> Path:
    """A copy of checkpoint ``src`` whose network dict ``edit`` changed (in place or by returning a new one)."""
    data = torch.load(src, map_location="cpu", weights_only=True)
    data["loss_module"] = edit(data["loss_module"]) or data["loss_module"]
    torch.save(data, dst)
    return dst


# ---- 1. weights load strictly and completely ----------------------------------------------------------------
def test_a_checkpoint_without_its_networks_does_not_evaluate_or_export(tiny_policy, tmp_path):
    path = _edited(tiny_policy("synloco"), tmp_path / "no_actor.pt",
                   lambda nets: {k: v for k, v in nets.items() if not k.startswith("actor")})
    with pytest.raises(CheckpointError, match=r"missing \['actor_network_params"):
        load_policy(path)  # what evaluate, play and export load with
    out = subprocess.run([sys.executable, "-m", "synloco.export", f"checkpoint={path}", f"out={tmp_path / 'p.pt'}"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode != 0 and "missing ['actor_network_params" in out.stderr, out.stderr[-2000:]
    assert not (tmp_path / "p.pt").exists()


def test_resume_refuses_networks_saved_under_other_module_names(tiny_policy, tmp_path):
    """A reordered policy graph puts the same tensors under other keys: torchrl's loss loads them without a word."""
    moved = _edited(tiny_policy("synloco"), tmp_path / "moved.pt",
                    lambda nets: {k.replace("module.0.module.2", "module.1.module.2"): v for k, v in nets.items()})
    with pytest.raises(CheckpointError, match=r"missing \['actor_network_params.*extra \['actor_network_params"):
        T.train(_cfg("algo.iterations=2", f"resume={moved}", f"run_dir={tmp_path / 'run'}"))
    assert not (tmp_path / "run" / "checkpoint_last.pt").exists()


# ---- 2. NaN is caught where it enters -----------------------------------------------------------------------
def td_default(env):
    """The default pose for every robot of ``env``, (N, 12)."""
    return torch.as_tensor(env.task.default_q, dtype=torch.float32).expand(env.batch_size[0], 12).clone()


@pytest.mark.parametrize("key", ["action", K.Q_BASE_INPUT])
def test_the_env_refuses_a_non_finite_action_or_planner_baseline_by_name(key):
    env = Go1Env(num_envs=3, seed=0)
    td = env.reset().set("action", torch.zeros(3, 12)).set(K.Q_BASE_INPUT, td_default(env))
    bad = td.get(key).clone()
    bad[1, 4] = float("nan")
    with pytest.raises(NonFiniteError, match=rf"^{key}.* NaN or inf values for robots \[1\]"):
        env.step(td.set(key, bad))
    with pytest.raises(NonFiniteError, match=r"^commands .*robots \[2\]"):
        env.set_commands([[0.5, 0.0, 0.0], [0.5, 0.0, 0.0], [float("inf"), 0.0, 0.0]])
    nxt = env.step(td.set(key, torch.nan_to_num(bad)))["next"]  # the env is untouched by the refused inputs
    assert torch.isfinite(nxt[K.OBSERVATION]).all() and torch.isfinite(torch.as_tensor(env.task.filtered)).all()



def test_a_blow_up_on_the_first_step_of_an_episode_is_flagged():
    env = Go1Env(num_envs=3, seed=0)
    td = env.reset()
    env.backend.qvel[1, 6:] = 1e12  # MuJoCo resets that robot in the first substep and only warns
    nxt = env.step(td.set("action", torch.zeros(3, 12)))["next"]
    assert nxt[K.PHYSICS_UNSTABLE][:, 0].tolist() == [False, True, False]
    assert nxt["terminated"][:, 0].tolist() == [False, True, False] and env.num_unstable == 1


def test_a_checkpoint_with_nan_weights_neither_resumes_nor_evaluates(tiny_policy, tmp_path):
    def poison(nets):
        nets[f"{ACTOR_MLP}.6.bias"][0] = float("nan")

    run = tmp_path / "run"
    run.mkdir()
    last = _edited(tiny_policy("synloco"), run / "checkpoint_last.pt", poison)
    before = last.read_bytes()
    with pytest.raises(CheckpointError, match=r"net\.6\.bias holds NaN or inf"):
        load_policy(last)
    with pytest.raises(CheckpointError, match=r"net\.6\.bias holds NaN or inf"):
        T.train(_cfg("algo.iterations=3", f"resume={last}", f"run_dir={run}"))
    assert last.read_bytes() == before


def test_a_diverging_update_stops_before_it_is_logged_or_saved(tmp_path):
    with pytest.raises(NonFiniteError, match=r"iteration 1: .*not finite"):
        T.train(_cfg("algo.iterations=3", "algo.lr=1e30", "algo.adaptive_lr=false", f"run_dir={tmp_path}"))
    ckpt = read_checkpoint(tmp_path / "checkpoint_last.pt")  # the run's start, written before iteration 1
    assert ckpt["iteration"] == 0 and all(torch.isfinite(v).all() for v in ckpt["loss_module"].values())
    assert not (tmp_path / "metrics.jsonl").exists()


# ---- 3. the exported controller never emits a non-finite target ---------------------------------------------
def _standing(n: int = 2) -> list[torch.Tensor]:
    """Readings of robots standing still in the default pose, commanded forward."""
    q = torch.tensor([0.0, 0.9, -1.8] * 4)
    return [torch.tensor([[0.5, 0.0, 0.0]] * n), torch.zeros(n, 3), torch.tensor([[0.0, 0.0, -1.0]] * n),
            q.expand(n, 12).clone(), torch.zeros(n, 12), torch.ones(n, 4)]


@pytest.mark.parametrize("overrides", [(), HISTORY], ids=["plain", "history"])
def test_the_exported_controller_holds_its_last_finite_target_on_a_bad_reading(tiny_policy, overrides):
    """The held state includes the observation history: a faulty reading never enters it."""
    pol = load_policy(tiny_policy("synloco", *overrides))
    faulty, clean = export_policy(pol, batch_size=2), export_policy(pol, batch_size=2)
    faults = {2: (4, 1, 3, float("nan")), 4: (0, 0, 0, float("inf"))}  # step: (input, robot, column, value)
    out, ref, flags = [], [], []
    with torch.no_grad():
        for step in range(7):
            readings = _standing()
            if step in faults:
                i, robot, col, value = faults[step]
                readings[i][robot, col] = value
            out.append(faulty(*readings))
            ref.append(clean(*_standing()))
            flags.append(faulty.fault.tolist())
    assert all(torch.isfinite(o).all() for o in out)
    assert flags == [[False, False]] * 2 + [[False, True], [False, False], [True, False]] + [[False, False]] * 2
    torch.testing.assert_close(out[2][1], out[1][1])  # held
    torch.testing.assert_close(out[3][1], ref[2][1])  # then on from the held state, one step behind
    torch.testing.assert_close(out[4][0], out[3][0])  # an inf command: held too
    torch.testing.assert_close(out[6][0], ref[5][0])
    assert faulty.fault_count.tolist() == [1, 1]
    faulty.reset()
    assert faulty.fault_count.tolist() == [0, 0]


def test_the_exported_controller_names_an_input_of_the_wrong_size(tiny_policy):
    module = export_policy(load_policy(tiny_policy("synloco")), batch_size=2)
    readings = _standing()
    readings[4] = torch.zeros(2, 11)
    with pytest.raises(Exception, match=re.escape("input joint_vel has shape [2, 11], expected [2, 12]")):
        module(*readings)
    with pytest.raises(Exception, match=re.escape("input commands has shape [3, 3], expected [2, 3]")):
        module(*_standing(3))


# ---- 4. config values are checked at start-up ---------------------------------------------------------------
@pytest.mark.parametrize("override,message", [
    ("env.model.slope_deg=89", "env.model.slope_deg=89.0 is outside its valid range [-45, 45]"),
    ("env.model.slope_deg=nan", "env.model.slope_deg=nan is outside its valid range [-45, 45]"),
    ("env.model.foot_friction=nan", "env.model.foot_friction=nan is outside its valid range (0, inf)"),
    ("env.task.friction_range=[-0.5,0.5]", "env.task.friction_range=(-0.5, 0.5) is outside its valid range: 0 < low"),
    ("algo.gamma=1.5", "algo.gamma=1.5 is outside its valid range (0, 1]"),
    ("algo.gamma=0", "algo.gamma=0.0 is outside its valid range (0, 1]"),
    ("env.action_clip=0", "env.action_clip=0.0 is outside its valid range (0, inf)"),
    ("algo.num_minibatches=0", "algo.num_minibatches=0 is outside its valid range [1, inf)"),
    ("algo.num_minibatches=65", "algo.num_minibatches=65 is outside its valid range [1, 64]"),
    ("algo.steps_per_env=0", "algo.steps_per_env=0 is outside its valid range [1, inf)"),
    ("algo.epochs=0", "algo.epochs=0 is outside its valid range [1, inf)"),
])
def test_a_bad_config_value_fails_at_start_up_naming_its_key_and_range(override, message, tmp_path):
    with pytest.raises(ValueError, match=re.escape(message)):
        T.train(_cfg(override, f"run_dir={tmp_path}"))
    assert not list(tmp_path.iterdir())  # nothing written


# ---- 5. messages name the real problem ----------------------------------------------------------------------
class _Unsafe:
    """An object a weights_only load refuses."""


def test_messages_name_the_real_problem(tiny_policy, tmp_path):
    run = Path(tiny_policy("synloco")).parent
    with pytest.raises(CheckpointError, match=rf"{re.escape(repr(str(run)))} is a directory.*checkpoint_last\.pt"):
        load_policy(run)
    empty, unsafe = tmp_path / "empty.pt", tmp_path / "unsafe.pt"
    empty.write_bytes(b"")
    torch.save({"format": "synloco.planner/1", "state_dict": _Unsafe()}, unsafe)
    with pytest.raises(ValueError, match=rf"planner weights {re.escape(str(empty))} are corrupt"):
        T.make_planner(_cfg(f"planner.weights={empty}"))
    with pytest.raises(ValueError, match=rf"planner weights {re.escape(str(unsafe))} hold Python objects"):
        T.make_planner(_cfg(f"planner.weights={unsafe}"))
    planner = torch.load(REPO / "synloco" / "assets" / "planner_trot.pt", weights_only=True)
    planner["state_dict"]["motor.weight"][0, 0] = float("nan")
    torch.save(planner, tmp_path / "nan_planner.pt")
    with pytest.raises(ValueError, match=r"nan_planner\.pt: motor\.weight holds NaN or inf"):
        T.make_planner(_cfg(f"planner.weights={tmp_path / 'nan_planner.pt'}"))
    with pytest.raises(ValueError, match=re.escape("algo.iterations=0 is outside its valid range [1, inf)")):
        T.train(_cfg("algo.iterations=0", f"run_dir={tmp_path / 'zero'}"))


def test_an_unreachable_clip_names_its_frame_and_leg(data_dir, tmp_path):
    from synloco.motion.clip import MotionClipError
    from synloco.motion.demonstration import load_demonstration

    clip = json.loads((data_dir / "motions" / "dog_trot.txt").read_text())
    clip["Frames"][3][7:10] = [0.0, 1.5, 0.5]  # the FR leg stretched beyond the Go1's reach
    path = tmp_path / "stretched.txt"
    path.write_text(json.dumps(clip))
    with pytest.raises(MotionClipError, match=rf"{re.escape(str(path))}: .*frame 3, leg FR: foot out of the leg's reach"):
        load_demonstration(path)


# ---- 6. one run per folder, one row per iteration -----------------------------------------------------------
def test_resuming_into_the_same_run_dir_logs_each_iteration_once(tmp_path):
    T.train(_cfg("algo.iterations=2", "checkpoint_every=1", f"run_dir={tmp_path}"))
    (tmp_path / "checkpoint_last.pt.tmp").write_bytes(b"a write killed midway")
    with open(tmp_path / "metrics.jsonl", "a") as f:
        f.write('{"train/iteration": 3, "reward/tra')  # a row cut short by kill -9
    T.train(_cfg("algo.iterations=3", "checkpoint_every=1", f"run_dir={tmp_path}",
                 f"resume={tmp_path / 'checkpoint_000001.pt'}"))
    rows = [json.loads(line) for line in (tmp_path / "metrics.jsonl").read_text().splitlines()]
    assert [r["train/iteration"] for r in rows] == [1, 2, 3]
    assert not list(tmp_path.glob("*.tmp"))
    with pytest.raises(ValueError, match="already holds a run"):  # another run may not write into it
        T.train(_cfg("seed=1", f"run_dir={tmp_path}"))


def test_the_ablation_warns_about_repeated_iterations_and_uses_the_last(tiny_policy, tmp_path):
    from synloco.eval.ablation import read_run

    run = Path(tiny_policy("synloco")).parent
    shutil.copy(run / "config.yaml", tmp_path / "config.yaml")
    row = json.loads((run / "metrics.jsonl").read_text().splitlines()[0])
    rows = [row, {**row, "train/iteration": 2, "train/frames": 128}, {**row, "train/iteration": 2, "train/frames": 129}]
    (tmp_path / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    with pytest.warns(UserWarning, match=r"logs iterations \[2\] more than once"):
        _, history = read_run(tmp_path)
    assert [r["train/frames"] for r in history] == [64, 129]


# ---- 7. every job of a sweep gets its own folder ------------------------------------------------------------
def test_a_sweep_over_experiments_and_any_key_gives_each_job_its_own_folder(tmp_path):
    """The ablation sweep users type (``-m +experiment=...``) crossed with a key the folder name does not
    show: every job gets a folder of its own (the job number), with its own config, trained to the end."""
    cmd = [sys.executable, "-m", "synloco.train", "-m", "+experiment=synloco,ablation_no_cpg", "algo.lr=1e-3,3e-4",
           *TINY, "algo.iterations=1", f"hydra.sweep.dir={tmp_path}"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    runs = sorted(p for p in tmp_path.iterdir() if p.is_dir())  # task__experiment__seed__job
    assert sorted(int(p.name.rsplit("__", 1)[1]) for p in runs) == [0, 1, 2, 3], runs
    jobs = set()
    for p in runs:
        cfg = yaml.safe_load((p / "config.yaml").read_text())
        assert p.name.rsplit("__", 1)[0] == f"go1__{cfg['name']}__0"
        jobs.add((cfg["name"], cfg["algo"]["lr"], cfg["planner"]["enabled"]))
        assert json.loads((p / "metrics.jsonl").read_text().splitlines()[-1])["train/iteration"] == 1
    assert jobs == {(name, lr, name == "synloco") for name in ("synloco", "ablation_no_cpg") for lr in (1e-3, 3e-4)}


# ---- 8. Ctrl-C ----------------------------------------------------------------------------------------------
def _read_until(proc, text: str, timeout: float) -> str:
    """The child's stderr up to and including ``text`` (AssertionError after ``timeout`` s)."""
    seen, deadline = b"", time.time() + timeout
    while text.encode() not in seen:
        ready, _, _ = select.select([proc.stderr], [], [], max(0.0, deadline - time.time()))
        chunk = os.read(proc.stderr.fileno(), 65536) if ready else b""
        if not chunk:
            raise AssertionError(f"no {text!r} on stderr within {timeout} s: {seen.decode()[-2000:]}")
        seen += chunk
    return seen.decode()


def test_ctrl_c_says_at_once_and_a_second_one_stops_with_a_resumable_checkpoint(tmp_path):
    """Both Ctrl-Cs inside the first iteration (64 robot-steps per env make it last a few seconds), before any
    periodic checkpoint: the run still leaves one, from its start."""
    slow = ["algo.steps_per_env=64", "algo.iterations=1000"]
    cmd = [sys.executable, "-m", "synloco.train", *TINY, *slow, f"run_dir={tmp_path}"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while not (tmp_path / "checkpoint_last.pt").exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGINT)
    first = _read_until(proc, "finishing this iteration", timeout=60)
    assert f"SIGINT: finishing this iteration, then writing {tmp_path / 'checkpoint_last.pt'}" in first
    os.kill(proc.pid, signal.SIGINT)
    rest = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert proc.returncode == 130, rest[-2000:]
    assert "second Ctrl-C: stopping now" in rest and "Traceback" not in first + rest
    assert read_checkpoint(tmp_path / "checkpoint_last.pt")["iteration"] == 0
    hist = T.train(_cfg("algo.iterations=1", f"resume={tmp_path / 'checkpoint_last.pt'}", f"run_dir={tmp_path}"))["history"]
    assert [h["train/iteration"] for h in hist] == [1]
