"""The exported module reproduces the env's PD targets from raw readings, state included."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from torchrl.envs.utils import step_mdp

from synloco import keys as K
from synloco.evaluate import act
from synloco.export import INPUTS, DeployablePolicy, export_policy, load_exported, save_exported
from synloco.policy_io import load_policy, make_eval_env

from conftest import HISTORY

REPO = Path(__file__).resolve().parents[1]
READINGS = (K.COMMANDS, K.BASE_ANG_VEL, K.PROJECTED_GRAVITY, K.JOINT_POS, K.JOINT_VEL, K.FOOT_CONTACT)
COMMANDS = torch.tensor([[0.5, 0.0, 0.0], [1.0, 0.0, 0.5], [0.0, 0.3, -0.5]])


def readings(td):
    return [td.get(k) for k in READINGS]


def env_sequence(pol, steps: int):
    """(readings per step, the env's filtered PD targets after each step), 3 robots, no sensor noise."""
    env = make_eval_env(pol, len(COMMANDS), task={"noise": False, "command_resample_s": 1e6}, seed=3)
    td = env.reset()
    env.base_env.set_commands(COMMANDS, td)
    seq, targets, observations = [], [], []
    for _ in range(steps):
        seq.append([r.clone() for r in readings(td)])
        observations.append(td.get(K.OBSERVATION).clone())
        td = env.step(act(pol, td))
        targets.append(torch.as_tensor(env.base_env.task.filtered, dtype=torch.float32))
        td = step_mdp(td)
    return seq, targets, observations


@pytest.fixture(scope="session")
def checkpoints(tiny_policy):
    """One-iteration policies of the real trainer: ``{"synloco": path, "ablation_no_cpg": path, ...}``."""
    paths = {exp: tiny_policy(exp) for exp in ("synloco", "ablation_no_cpg")}
    paths["synloco_stance"] = tiny_policy("synloco", "planner.stance_width=0.2535")  # the planner's joint offset
    paths["synloco_history"] = tiny_policy("synloco", *HISTORY)  # the actor reads 3 past observations
    return paths


@pytest.mark.parametrize("experiment", ["synloco", "ablation_no_cpg", "synloco_stance", "synloco_history"])
def test_exported_reproduces_env_targets_over_steps(checkpoints, experiment):
    pol = load_policy(checkpoints[experiment])
    seq, targets, observations = env_sequence(pol, steps=25)
    eager = DeployablePolicy.from_loaded(pol, batch_size=len(COMMANDS))
    scripted = export_policy(pol, batch_size=len(COMMANDS))
    assert eager.has_planner == (experiment != "ablation_no_cpg")
    with torch.no_grad():
        for r, target, obs in zip(seq, targets, observations):
            torch.testing.assert_close(scripted.observation(*r), obs, atol=1e-6, rtol=0)
            out_s, out_e = scripted(*r), eager(*r)
            torch.testing.assert_close(out_s, out_e, atol=1e-6, rtol=0)
            torch.testing.assert_close(out_s, target, atol=1e-5, rtol=0)  # the env's own PD targets


def test_state_is_carried_and_reset_restores_first_output(checkpoints):
    pol = load_policy(checkpoints["synloco"])
    seq, _, _ = env_sequence(pol, steps=10)
    module = export_policy(pol, batch_size=len(COMMANDS))
    with torch.no_grad():
        first = module(*seq[0])
        for r in seq[1:]:
            module(*r)
        again_without_reset = module(*seq[0])
        module.reset()
        after_reset = module(*seq[0])
    assert not torch.allclose(again_without_reset, first, atol=1e-4)  # oscillator, filter, last action carried
    torch.testing.assert_close(after_reset, first, atol=0, rtol=0)


def test_saved_module_runs_one_robot_with_metadata(checkpoints, tmp_path):
    pol = load_policy(checkpoints["synloco"])
    path = save_exported(pol, tmp_path / "policy.pt")
    loaded, meta = load_exported(path)
    assert meta["planner"] is True and meta["control_dt_s"] == pytest.approx(0.02)
    assert [i["name"] for i in meta["inputs"]] == [n for n, _, _ in INPUTS]
    seq, targets, _ = env_sequence(pol, steps=3)
    eager = DeployablePolicy.from_loaded(pol, batch_size=1)
    with torch.no_grad():
        for r in seq:
            one = [x[0] for x in r]  # robot 0, 1-D inputs
            out = loaded(*one)
            assert out.shape == (12,)
            torch.testing.assert_close(out, eager(*one), atol=1e-6, rtol=0)
    torch.testing.assert_close(out, targets[-1][0], atol=1e-5, rtol=0)


def test_cli_writes_a_loadable_module(checkpoints, tmp_path):
    out = tmp_path / "cli.pt"
    proc = subprocess.run([sys.executable, "-m", "synloco.export", f"checkpoint={checkpoints['ablation_no_cpg']}",
                           f"out={out}", f"hydra.run.dir={tmp_path / 'hydra'}"], cwd=REPO,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    module, meta = load_exported(out)
    assert meta["planner"] is False and json.dumps(meta)
    targets = module(*[torch.zeros(n) for _, n, _ in INPUTS])
    assert targets.shape == (12,) and torch.isfinite(targets).all()


def test_unknown_signal_is_rejected():
    with pytest.raises(ValueError, match="Unknown planner_signal"):
        DeployablePolicy(None, torch.nn.Identity(), ("phase",))
    with pytest.raises(ValueError, match="need a planner"):
        DeployablePolicy(None, torch.nn.Identity(), ("oscillator",))


def test_simulator_only_actor_inputs_are_refused_with_the_keys_named(tiny_policy):
    pol = load_policy(tiny_policy("synloco_linvel"))
    assert pol.cfg.policy.actor_privileged == ["base_lin_vel"]
    with pytest.raises(ValueError, match=r"reads \['base_lin_vel'\] \(policy.actor_privileged\), which the deployable"):
        DeployablePolicy.from_loaded(pol)
