"""The ablation tool reads real training runs and plots them at an equal budget."""

import json
from pathlib import Path

from synloco.eval.ablation import ablation


def test_ablation_of_two_experiments(tiny_policy, tmp_path):
    runs = [Path(tiny_policy(e)).parent for e in ("synloco", "ablation_no_cpg")]
    summary = ablation(runs, tmp_path)
    assert set(summary["experiments"]) == {"synloco", "ablation_no_cpg"}
    assert summary["budget_frames"] == 64.0  # one iteration of 8 robots x 8 steps
    assert Path(summary["plot"]).stat().st_size > 20_000  # one figure, a panel per metric
    for key in ("reward/tracking_lin_vel", "train/episode_length", "train/vx_command_slope"):
        assert key in summary["experiments"]["ablation_no_cpg"], key
    assert json.loads((tmp_path / "ablation.json").read_text())["experiments"]["synloco"]["seeds"] == 1
