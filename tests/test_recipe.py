"""Training recipes (synloco.recipe, conf/recipe/): checked at construction, put in force on the running
objects inside one run, logged, checkpointed and restored by resume=; the chain recipe is the
chain of resumed runs synloco/assets/policy_chain.pt was trained with."""

import math
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import TINY
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from torchrl.collectors import Collector

import synloco.train as T
from synloco.checkpoint import read_checkpoint
from synloco.modules.policy import GaussianHead, make_actor_critic
from synloco.policy_io import load_policy
from synloco.recipe import Recipe, RecipeError, Running, settable_keys

CONF = str(Path(__file__).resolve().parents[1] / "conf")


def _cfg(*overrides, phases=None):
    """The config with ``overrides``; on ``recipe=none`` (the paper's fixed values) unless they name a recipe."""
    base = [] if any(o.startswith("recipe=") for o in overrides) else ["recipe=none"]
    with initialize_config_dir(config_dir=CONF, version_base=None):
        cfg = compose("config", overrides=["+experiment=synloco", *base, *overrides])
    if phases is not None:
        cfg = OmegaConf.merge(cfg, {"recipe": {"name": "test", "phases": phases}})
    return cfg


def _history(cfg) -> list[dict]:
    return T.train(cfg)["history"]


# ---------------------------------------------------------------------------
# construction
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("phases, error", [
    ([{"name": "a", "at_iteration": 2, "set": {"algo.noise_std": 0.3}}],
     r"'algo.noise_std' cannot be set.*Did you mean 'algo.noise_std_max'.*Settable keys: \["),
    ([{"name": "a", "at_iteration": 2, "set": {"reward.terms.swing_contct": -1.0}}], r"Did you mean 'reward.terms.swing_contact'"),
    ([{"name": "a", "at_iteration": 2, "set": {"algo.lr": 1e-4}}], r"'algo.lr' cannot be set"),
    ([{"name": "a", "set": {"algo.noise_std_max": 0.3}}], r"phase 'a' needs one trigger"),
    ([{"name": "a", "at_iteration": 2, "when": {"metric": "train/kl", "above": 0.1}, "set": {"algo.noise_std_max": 0.3}}],
     r"phase 'a' needs one trigger"),
    ([{"name": "a", "at_iteration": 0, "set": {"algo.noise_std_max": 0.3}}], r"at_iteration must be an iteration >= 1, got 0"),
    ([{"name": "a", "at_iteration": "soon", "set": {"algo.noise_std_max": 0.3}}], r"at_iteration must be an iteration >= 1"),
    ([{"name": "a", "when": {"metric": "tracking", "above": 0.7}, "set": {"algo.noise_std_max": 0.3}}],
     r"when.metric must be a logged metric 'group/name' with group in \['reward', 'train', 'time'\]"),
    ([{"name": "a", "when": {"metric": "reward/tracking_lin", "above": 0.7}, "set": {"algo.noise_std_max": 0.3}}],
     r"no reward term's. Did you mean 'tracking_lin_vel'"),
    ([{"name": "a", "when": {"metric": "train/kl"}, "set": {"algo.noise_std_max": 0.3}}], r"one threshold, above or below"),
    ([{"name": "a", "when": {"metric": "train/kl", "above": 1, "below": 2}, "set": {"algo.noise_std_max": 0.3}}],
     r"one threshold, above or below"),
    ([{"name": "a", "when": {"metric": "train/kl", "above": 0.1, "for_iterations": 0}, "set": {"algo.noise_std_max": 0.3}}],
     r"for_iterations must be an integer >= 1, got 0"),
    ([{"name": "a", "when": {"metric": "train/kl", "above": 0.1, "over": 3}, "set": {"algo.noise_std_max": 0.3}}],
     r"unknown when key\(s\) \['over'\]"),
    ([{"name": "a", "at_iter": 2, "set": {"algo.noise_std_max": 0.3}}], r"unknown key\(s\) \['at_iter'\]"),
    ([{"at_iteration": 2, "set": {"algo.noise_std_max": 0.3}}], r"phase 1 needs a name"),
    ([{"name": "a", "at_iteration": 2, "set": {}}], r"set must name at least one key"),
    ([{"name": "a", "at_iteration": 5, "set": {"algo.noise_std_max": 0.3}},
      {"name": "b", "at_iteration": 3, "set": {"algo.noise_std_max": 0.2}}],
     r"phases out of order: 'b' at iteration 3 comes after 'a' at iteration 5"),
    ([{"name": "a", "at_iteration": 2, "set": {"algo.noise_std_max": 0.3}},
      {"name": "a", "at_iteration": 3, "set": {"algo.noise_std_max": 0.2}}], r"two phases are named 'a'"),
    # values: the config in force after each phase is checked as a run's config is
    ([{"name": "a", "at_iteration": 2, "set": {"algo.noise_std_max": -0.3}}],
     r"phase 'a' \(at iteration 2\).*algo.noise_std_max must be > 0 or null, got -0.3"),
    ([{"name": "a", "at_iteration": 2, "set": {"env.task.termination": "legs"}}],
     r"Unknown termination 'legs'; valid choices: \['trunk', 'non_foot'\]"),
    ([{"name": "a", "at_iteration": 2, "set": {"env.task.vx_range": [1.0, 0.0]}}], r"vx_range must be \(low, high\)"),
    ([{"name": "a", "at_iteration": 2, "set": {"curriculum.enabled": "maybe"}}], r"curriculum.enabled"),
    ([{"name": "a", "at_iteration": 2, "set": {"reward.tracking_sigma": 0.0}}], r"tracking_sigma must be > 0"),
    ([{"name": "a", "at_iteration": 2, "set": {"env.task.slope_prob": 0.5}}],
     r"slope_prob=0.5 draws a slope per episode.*set env.model.ground=tilted"),
    ([{"name": "a", "at_iteration": 2, "set": {"reward.terms.swing_contact": "strong"}}],
     r"reward term 'swing_contact': weight must be a number"),
])
def test_a_bad_recipe_is_an_error_naming_the_value_and_the_choices(phases, error):
    with pytest.raises(RecipeError, match=error):
        Recipe(phases, _cfg(), "test")


def test_a_recipe_that_sets_the_planner_of_a_run_without_one_is_an_error():
    with pytest.raises(RecipeError, match=r"planner.stance_width needs the planner"):
        Recipe.from_config(_cfg("planner=none", phases=[{"name": "a", "at_iteration": 2,
                                                         "set": {"planner.stance_width": 0.25}}]))


def test_a_typo_in_a_phase_field_fails_at_composition():
    with initialize_config_dir(config_dir=CONF, version_base=None):
        cfg = compose("config", overrides=["+experiment=synloco"])
    with pytest.raises(Exception, match="at_iter"):
        OmegaConf.merge(cfg, {"recipe": {"phases": [{"name": "a", "at_iter": 2}]}})


def test_every_settable_key_names_a_key_of_the_training_config():
    cfg = _cfg()
    for key in settable_keys():
        if key.startswith("reward.terms."):
            continue  # a term a recipe adds need not be in the reward config
        assert OmegaConf.select(cfg, key, default="missing") != "missing", key


def test_the_default_recipe_has_no_phases_and_changes_nothing(tmp_path):
    cfg = _cfg(*TINY, f"run_dir={tmp_path}")
    recipe = Recipe.from_config(cfg)
    assert cfg.recipe.name == "none" and recipe.phases == [] and recipe.config is cfg
    assert recipe.advance(10, {}) == [] and recipe.metrics() == {"train/phase": 0}


# ---------------------------------------------------------------------------
# a phase at an iteration, on the running objects
# ---------------------------------------------------------------------------
PHASE = {"name": "joystick", "at_iteration": 2, "set": {
    "env.task.vx_range": [0.5, 0.6], "env.task.vy_range": [0.0, 0.0], "env.task.wz_range": [-0.1, 0.1],
    "env.task.termination": "non_foot", "curriculum.enabled": False, "env.task.push_interval_s": 2.5,
    "env.task.push_max_vel": 0.7, "algo.noise_std_max": 0.2, "algo.entropy_coef": 0.5,
    "reward.tracking_sigma": 0.05, "reward.foot_position_stride_speed": 0.93, "reward.terms.swing_contact": -1.0,
    "planner.stance_width": 0.2535}}


def test_a_phase_changes_the_running_env_loss_planner_and_reward_without_rebuilding_them():
    """The real pieces of a run (env, reward stack, collector, loss) before and after a phase's step."""
    cfg = _cfg(*TINY, "env.task.command_resample_s=0.04", phases=[PHASE])  # commands redrawn every 2 steps
    recipe = Recipe.from_config(cfg)
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner, extra_terms=recipe.reward_terms)
    policy, actor, critic = make_actor_critic(env, T.policy_config(cfg.policy), planner)
    loss = T.make_loss(actor, critic, cfg.algo)
    head = next(m for m in actor.modules() if isinstance(m, GaussianHead))
    collector = Collector(env, policy, frames_per_batch=64, total_frames=-1, split_trajs=False)
    curriculum = T.ImpulseCurriculum(cfg.curriculum.start_interval_s, cfg.curriculum.start_max_vel)
    run = Running(env, loss, head, planner, curriculum)
    assert recipe.start(None, 0) == ["recipe 'test': no phase in force yet (the config's values)"]
    recipe.put_in_force(run)
    batches = iter(collector)
    before = next(batches)
    composer, task = run.reward, env.base_env.task
    assert composer.weights["swing_contact"] == 0.0  # in the stack from the start, not added
    assert "swing_contact" in before["next", "reward_terms"].keys()
    assert composer.terms["tracking_lin_vel"].sigma == 0.25 and composer.terms["foot_position"].stride_speed is None
    assert before["next", "commands"][..., 0].min() < 0.0
    old_terms, old_offset = dict(composer.terms), planner.network.joint_offset.clone()

    notes = recipe.step(1, T.iteration_metrics(before, composer.terms), run)
    assert notes[0].startswith("iteration 2: recipe 'test' phase 1/1 'joystick' (at iteration 2): env.task.vx_range=")
    assert env.transform[-3] is composer and env.base_env.task is task  # the same env, terms swapped in place
    # reward readings: rebuilt terms with the new parameters, the new weight
    assert composer.terms["tracking_lin_vel"] is not old_terms["tracking_lin_vel"]
    assert composer.terms["tracking_lin_vel"].sigma == composer.terms["tracking_ang_vel"].sigma == 0.05
    assert composer.terms["foot_position"].stride_speed == 0.93 and "commands" in composer.terms["foot_position"].in_keys
    assert composer.weights["swing_contact"] == -1.0
    # the planner: one network for collection and loss, its swing heights feed the rebuilt swing term
    assert not torch.equal(planner.network.joint_offset, old_offset)
    for name, tensor in loss.state_dict().items():
        if name.endswith("joint_offset"):
            assert torch.equal(tensor, planner.network.joint_offset), name
    assert composer.terms["swing_contact"].swing_z.tolist() == pytest.approx(planner.network.swing_heights())
    # PPO: the std cap holds at once, the loss's entropy coefficient
    assert float(head.log_std.detach().exp().max()) == pytest.approx(0.2)
    assert float(loss.entropy_coeff) == 0.5
    # the task: termination and pushes
    assert task.cfg.termination == "non_foot"
    assert (task.push_steps * task.dt, task.push_max_vel) == pytest.approx((2.5, 0.7))

    after = next(batches)
    cmd = after["next", "commands"][:, -1]  # every robot has drawn its command twice since the phase
    assert ((cmd[:, 0] >= 0.5) & (cmd[:, 0] <= 0.6)).all() and (cmd[:, 1] == 0.0).all()
    assert (cmd[:, 2].abs() <= 0.1).all()
    terms = after["next", "reward_terms"]
    expected = composer.dt * sum(w * terms[n] for n, w in composer.weights.items())
    assert torch.allclose(after["next", "reward"], expected)
    assert float(after["scale"].max()) == pytest.approx(0.2)  # the collecting policy acts with the capped std
    collector.shutdown()


def test_the_synloco_recipe_builds_on_the_floor_its_slopes_need():
    recipe = Recipe.from_config(_cfg("recipe=synloco"))
    assert recipe.config_after(0).env.model.ground == "tilted"
    assert [p.name for p in recipe.phases][0] == "commands" and recipe.phases[0].trigger.iteration == 1
    last = recipe.config_after(len(recipe.phases))
    assert last.env.task.slope_prob == 0.5 and list(last.env.task.vx_range) == [0.0, 1.0]
    assert recipe.config_after(len(recipe.phases) - 1).env.task.slope_prob == 0.0


@pytest.mark.parametrize("overrides, recipe", [([], "synloco"), (["+experiment=ablation_no_cpg"], "synloco"),
                                               (["+experiment=anchor_legged_gym"], "none"),
                                               (["+experiment=anchor_legged_gym", "recipe=synloco"], "synloco"),
                                               (["recipe=none"], "none")])
def test_a_plain_run_trains_on_the_synloco_recipe(overrides, recipe):
    """``python -m synloco.train`` (and every arm) runs the from-scratch recipe; the legged_gym anchor keeps its
    fixed setting unless a recipe is named."""
    with initialize_config_dir(config_dir=CONF, version_base=None):
        cfg = compose("config", overrides=overrides)
    assert cfg.recipe.name == recipe
    assert (len(cfg.recipe.phases) > 0) == (recipe == "synloco")


@pytest.mark.parametrize("arm", ["ablation_no_cpg", "anchor_legged_gym", "reward_no_foot_position"])
def test_an_arm_runs_the_synloco_recipe_holding_only_what_it_removes(arm):
    full = Recipe.from_config(_cfg("recipe=synloco"))
    with initialize_config_dir(config_dir=CONF, version_base=None):
        cfg = compose("config", overrides=["recipe=synloco", f"+experiment={arm}"])
    held = Recipe.from_config(cfg)
    assert held.hold and set(held.hold) <= set(full.keys)
    assert [(p.name, p.trigger) for p in held.phases] == [(p.name, p.trigger) for p in full.phases]
    for mine, theirs in zip(held.phases, full.phases):
        assert mine.set == {k: v for k, v in theirs.set.items() if k not in held.hold}
    last = held.config_after(len(held.phases))
    for key in held.hold:  # the arm's own values throughout
        assert OmegaConf.select(last, key) == OmegaConf.select(cfg, key), key
    assert last.reward.terms.foot_position == 0.0
    assert any("holds planner.stance_width" in n or "holds reward.terms.foot_position" in n
               for n in held.start(None, 0))


def test_a_hold_of_a_key_no_phase_can_set_is_an_error():
    with pytest.raises(RecipeError, match=r"recipe.hold: 'planner.stance_widht' cannot be set.*Did you mean "
                                          r"'planner.stance_width'"):
        Recipe.from_config(_cfg("recipe=synloco", "recipe.hold=[planner.stance_widht]"))


def _one_phase_run(phase: dict, *overrides) -> tuple[Recipe, Running]:
    """A tiny run's recipe of the one ``phase`` and what it changes (env reset, no loss), before the phase."""
    cfg = _cfg(*TINY, *overrides, phases=[phase])
    planner = T.make_planner(cfg)
    env = T.make_env(cfg, planner)
    env.reset()
    return Recipe.from_config(cfg), Running(env, None, None, planner, None)


def test_a_phase_tilts_the_floors_of_the_episodes_that_start_after_it():
    slopes = {"name": "slopes", "at_iteration": 2, "set": {"env.task.slope_prob": 1.0,
                                                          "env.task.slope_deg_range": [4.0, 6.0]}}
    recipe, run = _one_phase_run(slopes, "env.model.ground=tilted")
    task = run.task
    assert (task.ground_grad == 0).all()  # the config's slope_prob 0: level floors
    recipe.step(1, {}, run)
    assert task.ground_grad.any(1).sum() == 0  # episodes under way keep their floor
    task.reset(np.arange(task.n))
    slope = np.degrees(np.arctan(np.linalg.norm(task.ground_grad, axis=1)))
    assert ((slope >= 4.0) & (slope <= 6.0)).all()


def test_a_phase_turns_heading_commands_on_for_the_next_draws():
    heading = {"name": "heading", "at_iteration": 2, "set": {"env.task.heading_prob": 1.0,
                                                            "env.task.heading_gain": 2.0}}
    recipe, run = _one_phase_run(heading)
    task = run.task
    assert not task.heading_mode.any()
    recipe.step(1, {}, run)
    assert (task.cfg.heading_prob, task.cfg.heading_gain) == (1.0, 2.0)
    task.reset(np.arange(task.n))
    assert task.heading_mode.all()
    error = np.angle(np.exp(1j * (task.heading_target - task.heading())))
    np.testing.assert_allclose(task.commands[:, 2], np.clip(2.0 * error, *task.cfg.wz_range))


def test_a_phase_in_a_tiny_training_is_logged_printed_and_checkpointed_in_force(tmp_path, capsys):
    cfg = _cfg(*TINY, "algo.iterations=3", f"run_dir={tmp_path}", phases=[PHASE])
    hist = _history(cfg)
    assert [h["train/phase"] for h in hist] == [0, 1, 1]
    assert [h["train/algo.noise_std_max"] for h in hist][1:] == [0.2, 0.2] and math.isnan(hist[0]["train/algo.noise_std_max"])
    assert [(h["train/env.task.vx_range.low"], h["train/env.task.vx_range.high"]) for h in hist] == [
        (-1.0, 1.0), (0.5, 0.6), (0.5, 0.6)]
    assert [h["train/env.task.termination"] for h in hist] == ["trunk", "non_foot", "non_foot"]
    assert hist[0]["train/action_std"] > 0.9 and [h["train/action_std"] for h in hist[1:]] == pytest.approx([0.2] * 2, abs=1e-3)
    assert [h["train/push_interval_s"] for h in hist] == pytest.approx([15.0, 2.5, 2.5])
    assert all("reward/swing_contact" in h for h in hist)
    assert "iteration 2: recipe 'test' phase 1/1 'joystick'" in capsys.readouterr().out
    # the checkpoint holds the config in force and its place in the recipe
    data = read_checkpoint(tmp_path / "checkpoint_last.pt")
    assert data["recipe"] == {"name": "test", "phases": ["joystick"], "index": 1, "window": []}
    saved = OmegaConf.create(data["config"])
    assert saved.planner.stance_width == 0.2535 and saved.env.task.termination == "non_foot"
    assert saved.reward.terms.swing_contact == -1.0 and saved.reward.tracking_sigma == 0.05
    assert float(data["loss_module"]["entropy_coeff"]) == 0.5
    vx = data["env_state"]["task"]["arrays"]["commands"]["__ndarray__"][:, 0]
    assert vx.min() < 0.0  # commands drawn before the phase hold until their next draw (every 10 s)
    # so an evaluation rebuilds the planner the policy trained with
    pol = load_policy(tmp_path / "checkpoint_last.pt")
    assert pol.planner.network.joint_offset.abs().max() > 0
    assert OmegaConf.load(tmp_path / "config.yaml").planner.stance_width is None  # the run's own config


# ---------------------------------------------------------------------------
# a metric threshold
# ---------------------------------------------------------------------------
def test_a_metric_trigger_waits_for_its_window_mean_and_skips_missing_values():
    recipe = Recipe.from_config(_cfg(phases=[
        {"name": "first", "at_iteration": 3, "set": {"algo.noise_std_max": 0.5}},
        {"name": "tracks", "when": {"metric": "reward/tracking_lin_vel", "above": 0.7, "for_iterations": 3},
         "set": {"algo.noise_std_max": 0.3}},
        {"name": "falls", "when": {"metric": "train/fall_fraction", "below": 0.2}, "set": {"algo.noise_std_max": 0.2}},
    ]))
    values = [0.9, 0.9, 0.9, 0.8, float("nan"), 0.1, 0.9, 1.0, 1.0]  # iterations 1..9
    entered = {it: [p.name for p in recipe.advance(it, {"reward/tracking_lin_vel": v})] for it, v in enumerate(values, 1)}
    # 'first' after iteration 2, whose value does not count for 'tracks'; NaN skipped; the means of three:
    # (0.9, 0.8, 0.1) 0.6, (0.8, 0.1, 0.9) 0.6, (0.1, 0.9, 1.0) 0.67, (0.9, 1.0, 1.0) 0.97 after iteration 9
    assert entered == {**{it: [] for it in range(1, 10)}, 2: ["first"], 9: ["tracks"]}
    assert recipe.index == 2 and recipe.config.algo.noise_std_max == 0.3
    assert recipe.advance(10, {"train/kl": 0.0}) == []  # no episode ended: no value, no error
    assert [p.name for p in recipe.advance(11, {"train/fall_fraction": 0.1})] == ["falls"]
    other = Recipe.from_config(_cfg(phases=[{"name": "t", "when": {"metric": "train/lin_vel_eror", "below": 0.1},
                                             "set": {"algo.noise_std_max": 0.3}}]))
    with pytest.raises(RecipeError, match=r"metric 'train/lin_vel_eror' is not logged; logged metrics: \['train/kl'\]"):
        other.advance(1, {"train/kl": 0.0})


def test_a_metric_trigger_in_a_tiny_training(tmp_path):
    phases = [{"name": "low_noise", "when": {"metric": "reward/total_per_step", "above": -1e9, "for_iterations": 2},
               "set": {"algo.noise_std_max": 0.25}}]
    hist = _history(_cfg(*TINY, "algo.iterations=4", f"run_dir={tmp_path}", phases=phases))
    assert [h["train/phase"] for h in hist] == [0, 0, 1, 1]
    assert [h["train/action_std"] for h in hist[2:]] == pytest.approx([0.25] * 2, abs=1e-3)
    assert hist[1]["train/action_std"] > 0.9


def test_a_phase_moves_the_learning_rate_bounds_from_its_first_step(tmp_path):
    """The adaptive rule reads lr_min and lr_max from the config in force: a floor above the running lr
    and a ceiling below it each pin every step of the phase."""
    phases = [{"name": "floor", "at_iteration": 2, "set": {"algo.lr_min": 5e-3}},
              {"name": "ceiling", "at_iteration": 3, "set": {"algo.lr_min": 1e-6, "algo.lr_max": 2e-6}}]
    hist = _history(_cfg(*TINY, "algo.iterations=3", "algo.lr=1e-4", f"run_dir={tmp_path}", phases=phases))
    assert hist[0]["train/lr"] < 5e-3 and hist[0]["train/algo.lr_min"] == 1e-5
    assert hist[1]["train/algo.lr_min"] == 5e-3 and min(hist[1]["train/lr_mean"], hist[1]["train/lr"]) >= 5e-3
    assert (hist[2]["train/lr_mean"], hist[2]["train/algo.lr_max"]) == (pytest.approx(2e-6), 2e-6)


def test_a_phase_turns_the_mirror_loss_on(tmp_path):
    """algo.symmetry_coef from a phase on: the actor's asymmetry falls where it rose without it."""
    phases = [{"name": "mirror", "at_iteration": 3, "set": {"algo.symmetry_coef": 100.0}}]
    hist = _history(_cfg(*TINY, "algo.iterations=4", "algo.epochs=4", f"run_dir={tmp_path}", phases=phases))
    assert [h["train/algo.symmetry_coef"] for h in hist] == [0.0, 0.0, 100.0, 100.0]
    assert hist[3]["train/asymmetry"] < 0.2 * hist[1]["train/asymmetry"]


# ---------------------------------------------------------------------------
# resume
# ---------------------------------------------------------------------------
RESUME_PHASE = {"name": "pushed", "at_iteration": 3, "set": {
    "curriculum.enabled": False, "env.task.push_interval_s": 0.1, "env.task.push_max_vel": 2.0,
    "algo.noise_std_max": 0.3, "reward.tracking_sigma": 0.05, "reward.terms.foot_position": 2.0,
    "env.task.termination": "non_foot"}}


def _same_rows(a: list[dict], b: list[dict]) -> None:
    for x, y in zip(a, b, strict=True):
        for key in x:
            if not key.startswith("time/"):
                assert x[key] == y[key] or (x[key] != x[key] and y[key] != y[key]), key


@pytest.mark.parametrize("stop_at", [1, 2])
def test_resume_restores_the_phase_and_trains_with_its_values(tmp_path, stop_at, capsys):
    """A run stopped before its phase (1) or just after the phase came into force (2) and resumed gives the
    rows of the uninterrupted run: the resumed objects, built from the run's own config, get the phase's
    values (pushes, std cap, reward reading and weight, termination)."""
    phases = [RESUME_PHASE]
    full = _history(_cfg(*TINY, "algo.iterations=5", f"run_dir={tmp_path / 'full'}", phases=phases))
    assert [h["train/phase"] for h in full] == [0, 0, 1, 1, 1]
    _history(_cfg(*TINY, f"algo.iterations={stop_at}", f"run_dir={tmp_path / 'a'}", phases=phases))
    capsys.readouterr()
    resume = f"resume={tmp_path / 'a' / 'checkpoint_last.pt'}"
    rest = _history(_cfg(*TINY, "algo.iterations=5", f"run_dir={tmp_path / 'b'}", resume, phases=phases))
    assert [h["train/iteration"] for h in rest] == list(range(stop_at + 1, 6))
    _same_rows(full[stop_at:], rest)
    assert all(h["train/push_interval_s"] == pytest.approx(0.1) and h["train/action_std"] <= 0.3 + 1e-6
               for h in rest if h["train/phase"] == 1)
    out = capsys.readouterr().out
    if stop_at == 2:
        assert "recipe 'test': phase 1/1 'pushed' in force: curriculum.enabled=False, env.task.push_interval_s=0.1" in out
    else:
        assert "iteration 3: recipe 'test' phase 1/1 'pushed'" in out


def test_resume_with_another_recipe_starts_it_at_the_checkpoint_iteration(tmp_path, capsys):
    T.train(_cfg(*TINY, "algo.iterations=2", f"run_dir={tmp_path / 'a'}"))
    phases = [{"name": "early", "at_iteration": 2, "set": {"algo.noise_std_max": 0.4}},
              {"name": "late", "at_iteration": 4, "set": {"algo.noise_std_max": 0.3}}]
    capsys.readouterr()
    hist = _history(_cfg(*TINY, "algo.iterations=4", f"run_dir={tmp_path / 'b'}",
                         f"resume={tmp_path / 'a' / 'checkpoint_last.pt'}", phases=phases))
    assert [h["train/phase"] for h in hist] == [1, 2]
    assert [h["train/action_std"] for h in hist] == pytest.approx([0.4, 0.3], abs=1e-3)
    assert ("the checkpoint was trained with recipe 'none' with 0 of its phases [] in force; this run's recipe "
            "'test' starts from iteration 3") in capsys.readouterr().out
    back = _history(_cfg(*TINY, "algo.iterations=5", f"run_dir={tmp_path / 'c'}",
                         f"resume={tmp_path / 'b' / 'checkpoint_last.pt'}"))
    assert back[0]["train/phase"] == 0
    data = read_checkpoint(tmp_path / "c" / "checkpoint_last.pt")
    assert OmegaConf.create(data["config"]).algo.noise_std_max is None and data["recipe"]["name"] == "none"
    assert ("the checkpoint was trained with recipe 'test' with 2 of its phases ['early', 'late'] in force; "
            "this run's recipe 'none' has no phases: the config's values hold from iteration 5") in capsys.readouterr().out


@pytest.mark.parametrize("logged", [True, False])
def test_resume_with_a_recipe_that_appends_a_phase_goes_on_as_a_run_with_it_from_the_start(tmp_path, logged, capsys):
    """A phase appended to the checkpoint's recipe: replayed over the run's metrics.jsonl, its trigger window
    holds iteration 2's value, so the resumed rows are a run's with both phases from iteration 1 (the second
    phase in force from iteration 4). Without the metrics the recipe starts over: the window counts from 3."""
    first = {"name": "first", "at_iteration": 2, "set": {"algo.noise_std_max": 0.4}}
    second = {"name": "second", "when": {"metric": "train/frames", "above": 0.0, "for_iterations": 2},
              "set": {"algo.noise_std_max": 0.3}}
    full = _history(_cfg(*TINY, "algo.iterations=5", f"run_dir={tmp_path / 'full'}", phases=[first, second]))
    assert [h["train/phase"] for h in full] == [0, 1, 1, 2, 2]
    T.train(_cfg(*TINY, "algo.iterations=2", f"run_dir={tmp_path / 'a'}", phases=[first]))
    if not logged:
        (tmp_path / "a" / "metrics.jsonl").unlink()
    capsys.readouterr()
    rest = _history(_cfg(*TINY, "algo.iterations=5", f"run_dir={tmp_path / 'b'}",
                         f"resume={tmp_path / 'a' / 'checkpoint_last.pt'}", phases=[first, second]))
    out = capsys.readouterr().out
    if logged:
        _same_rows(full[2:], rest)
        assert ("the checkpoint was trained with recipe 'test' and its phases ['first']; this run's recipe 'test' "
                "had them in force at the same iterations (replayed over the run's metrics)") in out
    else:
        assert [h["train/phase"] for h in rest] == [1, 1, 2]
        assert "this run's recipe 'test' starts from iteration 3" in out


def test_the_logged_rows_stop_at_the_checkpoint_and_skip_a_cut_short_line(tmp_path):
    from synloco.rundir import logged_rows

    path = tmp_path / "metrics.jsonl"
    assert logged_rows(path, 3) == []
    path.write_text('{"train/iteration": 1}\n{"train/iteration": 2}\n{"train/iteration": 3}\n{"train/itera')
    assert [r["train/iteration"] for r in logged_rows(path, 2)] == [1, 2]


def test_a_replay_is_refused_when_the_run_had_other_phases_in_force():
    recipe = Recipe([{"name": "a", "at_iteration": 2, "set": {"algo.noise_std_max": 0.4}}], _cfg(), "test")
    rows = [{"train/iteration": i, "train/phase": p} for i, p in [(1, 0), (2, 1), (3, 1)]]
    assert recipe.replayed(rows, 3) == (1, [])
    assert recipe.replayed(rows[:2], 3) is None  # iteration 3 not logged
    assert recipe.replayed([{**r, "train/phase": 0} for r in rows], 3) is None  # the run never entered 'a'
    assert recipe.index == 0


# ---------------------------------------------------------------------------
# the chain recipe
# ---------------------------------------------------------------------------
# policy_chain.pt's chain (results/reference/README.md, synloco/assets/README.md): the overrides each
# resumed run trained with from the iteration after the one before it ended
REFERENCE = ["env.task.push_jitter_s=0.0"]
JOYSTICK_RANGE = ["env.task.vx_range=[0.0,1.0]", "env.task.vy_range=[0.0,0.0]", "curriculum=none",
                  "algo.entropy_coef=0.001"]
JOYSTICK = [*JOYSTICK_RANGE, "algo.noise_std_max=0.3"]
TROT = [*JOYSTICK, "reward.tracking_sigma=0.05", "reward.foot_position_stride_speed=0.93",
        "reward.foot_position_sigma=0.002"]
SWING = [*TROT, "env.task.push_interval_s=5.0", "planner.stance_width=0.2535", "reward.terms.foot_position=0.6",
         "+reward.terms.swing_contact=-1.0"]
RECOVER = [*SWING, "env.task.termination=non_foot"]
CHAIN = [
    (1, REFERENCE),
    (2347, [*REFERENCE, *JOYSTICK_RANGE]),
    (3750, [*REFERENCE, *JOYSTICK_RANGE, "algo.noise_std_max=0.5"]),
    (4856, [*REFERENCE, *JOYSTICK]),
    (5401, [*REFERENCE, *JOYSTICK, "reward.tracking_sigma=0.05"]),
    (6001, [*REFERENCE, *JOYSTICK, "reward.tracking_sigma=0.05", "reward.foot_position_stride_speed=0.93"]),
    (6501, [*REFERENCE, *TROT]),
    (9501, [*TROT, "env.task.push_interval_s=5.0"]),
    (11501, SWING),
    (14001, [*SWING, "env.task.push_interval_s=2.5"]),
    (15001, [*RECOVER, "env.task.push_interval_s=2.5"]),
    (16001, RECOVER),
]
SECTIONS = ("env", "planner", "reward", "algo", "curriculum", "policy", "cpg")


def test_the_chain_recipe_is_the_chain_of_resumed_runs_at_its_iterations():
    cfg = _cfg("recipe=chain", "algo=ppo_cpu")
    recipe = Recipe.from_config(cfg)
    assert [p.trigger.iteration for p in recipe.phases] == [it for it, _ in CHAIN]
    for k, (iteration, overrides) in enumerate(CHAIN, 1):
        chain = _cfg("algo=ppo_cpu", *overrides)
        in_force = recipe.config_after(k)
        for section in SECTIONS:
            assert OmegaConf.to_container(in_force[section]) == OmegaConf.to_container(chain[section]), (iteration, section)
    assert recipe.reward_terms == ["foot_position", "swing_contact"]


def test_the_chain_recipe_trains(tmp_path):
    hist = _history(_cfg("recipe=chain", *TINY, "algo.iterations=2", f"run_dir={tmp_path}"))
    assert [h["train/phase"] for h in hist] == [1, 1]
    assert hist[0]["train/env.task.push_jitter_s"] == 0.0
    # in force before the first reset: no robot's first episode drew a push shift
    offsets = read_checkpoint(tmp_path / "checkpoint_last.pt")["env_state"]["task"]["arrays"]["push_offset"]
    assert not offsets["__ndarray__"].any()
    assert hist[0]["train/reward.terms.swing_contact"] == 0.0 and math.isfinite(hist[0]["reward/swing_contact"])


def test_a_phase_puts_the_episodes_that_start_after_it_under_the_contact_mix():
    mix = {"name": "mix", "at_iteration": 2, "set": {"env.task.mix_contact_prob": 1.0}}
    recipe, run = _one_phase_run(mix)
    task = run.task
    assert not task.mixed_contact.any()
    recipe.step(1, {}, run)
    assert task.cfg.mix_contact_prob == 1.0 and not task.mixed_contact.any()  # episodes under way keep theirs
    task.reset(np.arange(task.n))
    assert task.mixed_contact.all()
    assert (run.env.base_env.backend.batch.expanded("opt.impratio") == 100.0).all()
