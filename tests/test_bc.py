"""Behaviour cloning of the planner from the dog trot (SYNLOCO Sec. III-B; docs/paper_readings.md Sec. 3)."""

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from synloco.bc import BCConfig, run_bc, split_indices
from synloco.modules import kinematics
from synloco.modules.checkpoint import DEFAULT_WEIGHTS, load_meta, load_network
from synloco.motion.data import default_clip_path

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"
CLIP = default_clip_path()
needs_clip = pytest.mark.skipif(not CLIP.is_file(), reason=f"reference clip {CLIP} absent (set SYNLOCO_DATA)")


def _cfg(*overrides):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        return compose(config_name="bc", overrides=list(overrides))


def test_split_is_seeded_7_to_3():
    train, val = split_indices(100, 0.3, seed=5)
    assert len(train) == 70 and len(val) == 30
    assert set(train.tolist()).isdisjoint(val.tolist()) and set(train.tolist()) | set(val.tolist()) == set(range(100))
    assert torch.equal(val, split_indices(100, 0.3, seed=5)[1]) and not torch.equal(val, split_indices(100, 0.3, seed=6)[1])


def test_config_errors_name_the_bad_key():
    with pytest.raises(ValueError, match=r"unknown bc config keys \['harmonix'\]"):
        BCConfig.from_mapping({"harmonix": 3})
    with pytest.raises(ValueError, match="val_fraction must lie in"):
        BCConfig(val_fraction=1.5)


@needs_clip
def test_quick_bc_reaches_val_rmse_below_1p5_cm_and_saves_weights_and_plots(tmp_path):
    result = run_bc(_cfg("adam.iterations=20"), output_dir=tmp_path)
    assert max(result.val_rmse_cm.values()) < 1.5
    assert max(result.train_rmse_cm.values()) < 1.5
    lower, upper = kinematics.joint_limits()
    assert all(lo >= l for lo, l in zip(result.joint_min, lower.tolist()))
    assert all(hi <= u for hi, u in zip(result.joint_max, upper.tolist()))
    assert sorted(p.name for p in result.plot_paths) == ["foot_paths.png", "joint_angles.png"]
    assert all(p.stat().st_size > 10_000 for p in result.plot_paths)
    saved = torch.load(result.weights_path, weights_only=True)
    assert saved["meta"]["val_rmse_cm"] == result.val_rmse_cm
    network = load_network(result.weights_path)
    torch.testing.assert_close(network.motor.weight, result.network.motor.weight)


@needs_clip
@pytest.mark.slow
def test_default_bc_run_reproduces_the_shipped_weights(tmp_path):
    """The command in synloco/assets/README.md, rerun: same fit numbers as the shipped file."""
    result = run_bc(_cfg("plots=false"), output_dir=tmp_path)
    shipped = load_meta(DEFAULT_WEIGHTS)
    for split in ("train_rmse_cm", "val_rmse_cm"):
        for leg, value in getattr(result, split).items():
            assert value == pytest.approx(shipped[split][leg], abs=1e-3)
    torch.testing.assert_close(load_network().motor.weight, result.network.motor.weight, rtol=0, atol=1e-4)
