"""CPG gait planner: oscillator, RBF layer, network, presets (SYNLOCO Sec. III-A; docs/paper_readings.md Sec. 2)."""

import math
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir

from synloco.modules.cpg_config import CPGConfig
from synloco.modules.cpg_network import CPGNetwork
from synloco.modules.oscillator import SO2Oscillator, calibrate_phi, limit_cycle, simulate
from synloco.modules.rbf import RBFLayer

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"
PI_60 = math.pi / 60


def _zero_crossing_period(signal: np.ndarray) -> float:
    """Mean period (in samples) between upward zero crossings, linearly interpolated."""
    idx = np.nonzero((signal[:-1] < 0) & (signal[1:] >= 0))[0]
    crossings = idx + signal[idx] / (signal[idx] - signal[idx + 1])
    return float(np.diff(crossings).mean())


def _run_module(network: CPGNetwork, steps: int) -> np.ndarray:
    o = network.init_state.clone()
    out = [o]
    with torch.no_grad():
        for _ in range(steps):
            o = network.step(o)
            out.append(o)
    return torch.stack(out).numpy()


def test_paper_alpha_decays_to_zero():
    osc = SO2Oscillator(alpha=0.01, phi=PI_60)
    o = torch.tensor([[0.2, 0.0], [-0.9, 0.5]])
    for _ in range(10):
        o = osc(o)
    assert o.abs().max() < 1e-15  # each update shrinks the state by about alpha = 0.01
    with pytest.raises(ValueError, match=r"alpha=0.01 gives no limit cycle"):
        CPGNetwork(CPGConfig(alpha=0.01, frequency_hz=None, phi=PI_60))


@pytest.mark.parametrize("start", [(0.01, 0.0), (0.0, -0.05), (0.9, 0.9), (-0.6, 0.3)])
def test_alpha_101_reaches_stable_limit_cycle(start):
    cycle = limit_cycle(1.01, PI_60)
    assert 0.19 < cycle.amplitude < 0.21  # docs/paper_readings.md Sec. 2: "stable amplitude about 0.2"
    settled = simulate(1.01, PI_60, start, 4000)[-500:]
    off_cycle = np.linalg.norm(settled, axis=1) - cycle.radius(np.arctan2(settled[:, 1], settled[:, 0]))
    assert np.abs(off_cycle).max() < 1e-8
    kicked = simulate(1.01, PI_60, tuple(settled[-1] * 1.5), 3000)[-1]  # perturb and recover
    assert abs(np.linalg.norm(kicked) - cycle.radius(np.arctan2(kicked[1], kicked[0]))) < 1e-8


@pytest.mark.parametrize("frequency_hz", [1.0, 1.5, 1.875, 2.5])
def test_measured_period_matches_configured_frequency(frequency_hz):
    network = CPGNetwork(CPGConfig(frequency_hz=frequency_hz))
    states = _run_module(network, 12 * math.ceil(network.steps_per_cycle))  # the float32 torch module
    period_s = _zero_crossing_period(states[:, 1]) / network.cfg.update_rate_hz
    assert abs(period_s * frequency_hz - 1.0) < 0.02
    assert abs(network.period_s * frequency_hz - 1.0) < 1e-4


def test_uncorrected_phi_runs_slow_and_correction_fixes_it():
    target = 50.0 / 1.5  # updates per cycle
    naive = limit_cycle(1.01, 2 * math.pi / target).steps_per_cycle
    tuned = limit_cycle(1.01, calibrate_phi(1.01, target)).steps_per_cycle
    assert naive > target  # alpha > 1 slows the rotation (docs/paper_readings.md Sec. 2)
    assert abs(tuned / target - 1) < 1e-5 < abs(naive / target - 1)


def test_paper_phi_period_is_about_120_updates():
    network = CPGNetwork(CPGConfig(frequency_hz=None, phi=PI_60))
    assert 120.0 < network.steps_per_cycle < 121.0


def test_rbf_centres_lie_on_the_limit_cycle_uniformly_in_time():
    network = CPGNetwork(CPGConfig())
    cycle = network.cycle
    dense = simulate(cycle.alpha, cycle.phi, tuple(cycle.init_state), 20000)
    theta = np.arctan2(dense[:, 1], dense[:, 0])
    order = np.argsort(theta)
    centres = network.rbf.centres.double().numpy()
    expected_r = np.interp(np.arctan2(centres[:, 1], centres[:, 0]), theta[order], np.linalg.norm(dense, axis=1)[order])
    assert np.abs(np.linalg.norm(centres, axis=1) - expected_r).max() < 1e-6  # float32 centres
    assert np.allclose(centres[0], cycle.init_state, atol=1e-7)  # mu_0 = o(0), phase 0
    # mu_h = o(h T / H): with T = 33.33 updates, h = 3, 6, 9, 12 fall on whole updates 5, 10, 15, 20
    for h in (3, 6, 9, 12):
        k = h * cycle.steps_per_cycle / 20
        assert np.allclose(centres[h], dense[round(k)], atol=1e-5)
    gaps = np.diff(np.unwrap(np.arctan2(centres[:, 1], centres[:, 0])))
    assert np.allclose(gaps, gaps.mean(), rtol=0.05) and gaps.mean() == pytest.approx(-2 * np.pi / 20, rel=0.01)


def test_rbf_layer_values():
    layer = RBFLayer(torch.tensor([[0.0, 0.0], [0.1, 0.0]]), sigma=0.1)
    out = layer(torch.zeros(5, 3, 2))
    assert out.shape == (5, 3, 2)
    assert torch.allclose(out[0, 0], torch.tensor([1.0, math.exp(-1.0)]))


def test_network_shapes_and_motor_layer():
    network = CPGNetwork(CPGConfig())
    assert network.motor.in_features == 20 and network.motor.out_features == 12 and network.motor.bias is None
    q = network(torch.zeros(4, 7, 2))
    assert q.shape == (4, 7, 12)


@pytest.mark.parametrize(
    "preset, builds", [("synloco", True), ("clip_rate", True), ("paper_phi", True), ("paper", False)]
)
def test_hydra_cpg_presets(preset, builds):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose(config_name="bc", overrides=[f"cpg={preset}"])
    cpg = CPGConfig.from_mapping(cfg.cpg)
    if builds:
        assert CPGNetwork(cpg).steps_per_cycle > 2
    else:
        assert cpg.alpha == 0.01 and cpg.phi == pytest.approx(PI_60)
        with pytest.raises(ValueError, match="no limit cycle"):
            CPGNetwork(cpg)


def test_config_errors_name_the_bad_value():
    with pytest.raises(ValueError, match="exactly one of frequency_hz and phi"):
        CPGConfig(frequency_hz=1.5, phi=0.1)
    with pytest.raises(ValueError, match="frequency_hz must be a positive"):
        CPGConfig(frequency_hz=-1.0)
    with pytest.raises(ValueError, match=r"unknown CPG config keys \['frequncy_hz'\]"):
        CPGConfig.from_mapping({"frequncy_hz": 1.5})
