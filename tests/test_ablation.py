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
