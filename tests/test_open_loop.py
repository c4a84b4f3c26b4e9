"""The cloned planner alone drives the Go1: the protocol runs and reports physical numbers."""

import numpy as np

from synloco.eval.open_loop import plot_open_loop, run_open_loop
from synloco.modules.planner import load_default_planner


def test_open_loop_protocol(tmp_path):
    res = run_open_loop(load_default_planner(), robots=2, seconds=0.6)
    assert res["fall_time_s"].shape == (2,) and (res["fall_time_s"] <= 0.6 + 1e-9).all()
    assert np.isfinite(res["travel_xy_m"]).all()
    contact = res["trace"]["contact"]
    assert contact.shape == (30, 2, 4) and contact.any()  # it lands and steps
    assert plot_open_loop(res, tmp_path / "p.png").stat().st_size > 10_000
