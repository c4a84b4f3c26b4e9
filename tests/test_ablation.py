"""The ablation tool reads real training runs and plots them at an equal budget."""

import json
from pathlib import Path

import numpy as np
import pytest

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


def test_the_ablation_sweep_runs_each_arm_on_its_seeds_with_the_same_recipe():
    """conf/ablation_arm/: one job per arm and seed of `+ablation_arm=glob(*)`; each composes with the recipe,
    which holds only what the arm removes."""
    from hydra import compose, initialize_config_dir

    import synloco.train  # noqa: F401  (registers the config schema)
    from synloco.recipe import Recipe

    conf = Path(__file__).resolve().parents[1] / "conf"
    jobs = []
    for path in sorted((conf / "ablation_arm").glob("*.yaml")):
        with initialize_config_dir(config_dir=str(conf), version_base=None):
            cfg = compose("config", overrides=["recipe=synloco", f"+ablation_arm={path.stem}"])
        assert path.stem == f"{cfg.name}_s{cfg.seed}"
        recipe = Recipe.from_config(cfg)
        assert [p.name for p in recipe.phases][-1] == "slopes"
        jobs.append((cfg.name, cfg.seed, cfg.planner.enabled))
    seeds = {name: sorted(s for n, s, _ in jobs if n == name) for name, _, _ in jobs}
    assert seeds == {"synloco": [0, 1, 2], "ablation_no_cpg": [0, 1, 2], "ablation_no_bc": [0, 1],
                     "reward_no_air_time": [0], "reward_no_foot_position": [0]}
    assert [e for n, _, e in jobs if n == "ablation_no_cpg"] == [False] * 3


REPORT = Path(__file__).resolve().parents[1] / "results" / "recipe" / "eval_fast" / "metrics.json"


def _run(root: Path, name: str, errors: list[float], report: dict | None = None) -> Path:
    """A run directory as training writes it: config.yaml, metrics.jsonl and, evaluated, eval_fast/metrics.json."""
    root.mkdir()
    (root / "config.yaml").write_text(f"name: {name}\n")
    rows = [{"train/iteration": i + 1, "train/frames": 1_000_000 * (i + 1), "train/lin_vel_error": e}
            for i, e in enumerate(errors)]
    (root / "metrics.jsonl").write_text("\n".join(json.dumps(r) for r in rows))
    if report is not None:
        (root / "eval_fast").mkdir()
        (root / "eval_fast" / "metrics.json").write_text(json.dumps(report))
    return root


def test_the_evaluation_table_gives_each_arms_mean_and_spread_and_its_steps_to_the_criterion(tmp_path):
    real = json.loads(REPORT.read_text())
    other = json.loads(REPORT.read_text())
    other["fixed"]["0.25"]["trunk"]["velocity_mean"] = 0.3
    vx = real["fixed"]["0.25"]["trunk"]["velocity_mean"]
    runs = [_run(tmp_path / "a0", "synloco", [0.5, 0.3, 0.2, 0.1], real),  # 10-iteration means 0.5, 0.4, 0.333
            _run(tmp_path / "a1", "synloco", [0.5, 0.5, 0.5, 0.5], other),
            _run(tmp_path / "b0", "ablation_no_cpg", [0.3, 0.3, 0.3, 0.3])]  # not evaluated
    summary = ablation(runs, tmp_path / "out", criterion=0.35)
    assert summary["experiments"]["synloco"]["steps_to_criterion"] == [3e6, None]
    assert summary["experiments"]["ablation_no_cpg"]["steps_to_criterion"] == [1e6]
    assert set(summary["tables"]) == {"eval_fast", "summary"}  # no run has an eval_menagerie folder
    lines = (tmp_path / "out" / "table_eval_fast.md").read_text().splitlines()
    assert lines[0] == "| metric | synloco (2 seeds) |"
    rows = {line.split(" | ")[0][2:]: line.split(" | ")[1].rstrip(" |") for line in lines[2:]}
    assert rows["env steps (M) to lin-vel error < 0.35 m/s"] == "3.0 (1 of 2 not reached)"
    assert rows["v_x (m/s) @ 0.25"] == f"{(vx + 0.3) / 2:.3f} ± {abs(vx - 0.3) / 2:.3f}"
    wz = format(real["joystick"]["wz"]["mae"], ".3f")
    assert rows["joystick wz MAE (rad/s)"] == f"{wz} ± 0.000"
    rear = format(real["fixed"]["0.5"]["gait"]["clearance_rear_m"], ".3f")
    assert rows["foot clearance, rear (m) @ 0.5"] == f"{rear} ± 0.000"
    summary_lines = (tmp_path / "out" / "table_summary.md").read_text().splitlines()
    assert summary_lines[2] == "| | `synloco` (2 seeds) | `ablation_no_cpg` (1 seed) |"
    cells = {c[0]: c[1:] for line in summary_lines if line.startswith("| ")
             for c in [[x.strip() for x in line.strip("|").split("|")]]}
    assert cells["env steps (M) to lin-vel error < 0.35 m/s"] == ["3.0 (1 of 2 not reached)", "1.0"]
    speeds = " / ".join(sorted(real["fixed"], key=float))
    v = [(real["fixed"][k]["trunk"]["velocity_mean"] + other["fixed"][k]["trunk"]["velocity_mean"]) / 2
         for k in sorted(real["fixed"], key=float)]
    assert cells[f"v_x (m/s), {speeds} m/s"] == [
        " / ".join(f"{x:.3f}" for x in v) + f" (std ≤ {abs(vx - 0.3) / 2:.3f})", "not evaluated"]
    falls = 100 * (1 - real["robustness"]["training_pushes"]["survival_rate"])
    assert cells["falls with the training pushes (%, 20 s)"][0] == f"{falls:.1f} ± 0.0"
    assert Path(summary["gait_plot"]).stat().st_size > 20_000
    # cut at a budget of 2 M steps, the first seed no longer reaches it
    assert ablation(runs, tmp_path / "cut", budget=2e6, criterion=0.35)["experiments"]["synloco"][
        "steps_to_criterion"] == [None, None]


def test_the_gait_panels_hold_each_seeds_values_against_the_commanded_speed():
    from synloco.eval.ablation import gait_panels

    real = json.loads(REPORT.read_text())
    sliding = json.loads(REPORT.read_text())
    sliding["fixed"]["0.5"]["gait"]["frequency_hz"] = None  # no foot lifted at 0.5 m/s
    panels = gait_panels({"eval_fast": {"synloco": [real, sliding]}}, ["synloco"])
    speeds, ratio = panels["v_x / commanded v_x"][("synloco", "fast")]
    assert list(speeds) == sorted(float(k) for k in real["fixed"])
    assert ratio[0, 0] == pytest.approx(real["fixed"]["0.25"]["trunk"]["velocity_mean"] / 0.25)
    _, freq = panels["gait frequency (Hz)"][("synloco", "fast")]
    assert freq.shape == (2, len(speeds)) and np.isnan(freq[1, 1]) and freq[0, 1] == real["fixed"]["0.5"]["gait"]["frequency_hz"]
    _, clearance = panels["foot clearance, front (cm)"][("synloco", "fast")]
    assert clearance[0, 1] == pytest.approx(100 * real["fixed"]["0.5"]["gait"]["clearance_front_m"])


def test_training_facts_are_the_last_iterations_tracking_falls_per_finished_episode_and_phase_starts():
    from synloco.eval.ablation import training_facts

    rows = [{"train/iteration": i, "train/lin_vel_error": 1.0, "train/ang_vel_error": 2.0, "train/phase": 1,
             "time/iteration_s": 36.0} for i in range(1, 41)]
    for r in rows[10:]:
        r["train/phase"] = 2 if r["train/iteration"] < 25 else 3
    for r in rows[-10:]:
        r["train/lin_vel_error"], r["train/ang_vel_error"] = 0.2, 0.4
    rows[-1].update({"train/fall_fraction": 0.5, "train/episodes_done": 30})  # 15 falls
    rows[-2].update({"train/fall_fraction": 0.0, "train/episodes_done": 10})
    rows[5].update({"train/fall_fraction": 1.0, "train/episodes_done": 100})  # before the last 30
    facts = training_facts(rows)
    assert facts["lin_vel_error"] == pytest.approx(0.2) and facts["ang_vel_error"] == pytest.approx(0.4)
    assert facts["fall_fraction"] == pytest.approx(15 / 40)
    assert facts["phase_starts"] == [11, 25]
    assert facts["hours"] == pytest.approx(40 * 36 / 3600)


STUDY = Path(__file__).resolve().parents[1] / "results" / "ablation"


def test_the_committed_ablation_tables_are_what_the_tool_makes_of_the_committed_jobs(tmp_path):
    """results/ablation/: every number of its tables comes from the jobs' committed config, metrics
    and evaluations (``python -m synloco.eval.ablation results/ablation/*_s[0-9] --out ...``)."""
    jobs = sorted(STUDY.glob("*_s[0-9]"))
    assert all(p.is_dir() for p in jobs), jobs
    assert {p.name for p in jobs} >= {"synloco_s0", "synloco_s1", "ablation_no_cpg_s0", "ablation_no_cpg_s1",
                                      "ablation_no_bc_s0"}
    summary = ablation(jobs, tmp_path, criterion=0.25)
    for table in ("table_eval_fast.md", "table_eval_menagerie.md", "table_summary.md"):
        assert (tmp_path / table).read_text() == (STUDY / table).read_text(), table
    committed = json.loads((STUDY / "ablation.json").read_text())
    for name, exp in summary["experiments"].items():
        assert exp["steps_to_criterion"] == committed["experiments"][name]["steps_to_criterion"], name
    assert summary["budget_frames"] == committed["budget_frames"] == 300 * 4096 * 24
    readme = (STUDY / "README.md").read_text()
    begin, end = "<!-- table_summary.md (the ablation tool writes it) -->\n", "<!-- end of table_summary.md -->"
    assert begin in readme and end in readme, "the README embeds table_summary.md between its markers"
    assert readme.split(begin)[1].split(end)[0] == (STUDY / "table_summary.md").read_text()


def test_a_path_that_is_not_a_run_is_refused_with_its_name(tmp_path):
    table = tmp_path / "table_summary.md"
    table.write_text("| |\n")
    with pytest.raises(FileNotFoundError, match="table_summary.md is not a training run's folder"):
        ablation([table], tmp_path / "out")
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.yaml").write_text("name: synloco\n")
    with pytest.raises(FileNotFoundError, match="has no metrics.jsonl or metrics.jsonl.gz"):
        ablation([run], tmp_path / "out")
