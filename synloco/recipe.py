"""A training recipe: what changes during one run, and when (``conf/recipe/``).

A recipe is an ordered list of phases. Each phase names a trigger and the config values it
puts in force::

    phases:
      - name: joystick
        at_iteration: 2347              # in force from iteration 2347 on
        set: {env.task.vx_range: [0.0, 1.0], algo.entropy_coef: 0.001}
      - name: sharp_tracking
        when: {metric: reward/tracking_lin_vel, above: 0.7, for_iterations: 20}
        set: {reward.tracking_sigma: 0.05}

``at_iteration: N`` puts the phase in force for iterations N, N+1, ...; ``when`` from the
iteration after the mean of a logged metric (``synloco.train.iteration_metrics``:
``reward/<term>``, ``train/...``) over its last ``for_iterations`` values is above (or below)
the threshold, the values counted from the first iteration the phase before it was in force
(an iteration without a finite value adds none). Phases come into force in their order; a
value a phase sets holds until a later phase sets it again.

Only the keys of :func:`settable_keys` can be set: each one has a small function that puts
its value in force on the running objects (:class:`Running`: the env, the loss, the
planner, ...) in place: the env, the collector's trajectories, the optimiser and every robot's
state go on (a reward term whose parameters change is rebuilt and swapped in where it
stands). The config in force (:attr:`Recipe.config`) is the run's config with the sets of the
phases in force: the loop reads its PPO and curriculum settings from it, and checkpoints store
it, so an evaluation of a checkpoint builds the planner and env the policy trained with.
:meth:`Recipe.state_dict` (the phases in force, the trigger's window) goes into the checkpoint,
and a resumed run puts the same values in force on its freshly built objects.

``hold`` (``recipe.hold`` in the config) lists keys the run keeps at its config's values whatever a
phase sets: an ablation holds what it removes (``+experiment=ablation_no_cpg`` the planner's stance
and the terms that read the planner), so every arm runs the same schedule on everything else.

Every phase is checked when the recipe is built, before anything trains: each key must be
settable, each trigger well formed, the ``at_iteration`` phases in increasing order, and the
config in force after each phase must pass :func:`synloco.config.validate` and build its reward.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from omegaconf import DictConfig, OmegaConf, open_dict

from synloco.rewards import TERM_REGISTRY, RewardComposer, make_reward_transform, term_params
from synloco.rewards.registry import suggest


class RecipeError(ValueError):
    """A recipe that cannot run: an unknown key, a bad trigger, phases out of order, a bad value."""


# metrics that iteration_metrics writes only in iterations where an episode ended
EPISODE_METRICS = ("train/episode_return", "train/episode_length", "train/fall_fraction")
METRIC_GROUPS = ("reward", "train", "time")


@dataclasses.dataclass(frozen=True)
class AtIteration:
    """In force from iteration ``iteration`` (1 = the first) on."""

    iteration: int

    def __str__(self) -> str:
        return f"at iteration {self.iteration}"


@dataclasses.dataclass(frozen=True)
class WhenMetric:
    """In force once the mean of ``metric`` over ``for_iterations`` iterations is above ``above``
    (or below ``below``); iterations without a finite value of the metric do not count."""

    metric: str
    above: float | None = None
    below: float | None = None
    for_iterations: int = 1

    def passed(self, window: Sequence[float]) -> bool:
        if len(window) < self.for_iterations:
            return False
        mean = sum(window) / len(window)
        return mean > self.above if self.above is not None else mean < self.below

    def __str__(self) -> str:
        side = f"above {self.above:g}" if self.above is not None else f"below {self.below:g}"
        return f"when the mean {self.metric} over {self.for_iterations} iterations is {side}"


@dataclasses.dataclass(frozen=True)
class Phase:
    name: str
    trigger: AtIteration | WhenMetric
    set: Mapping[str, Any]

    def describe(self) -> str:
        values = ", ".join(f"{k}={_show(v)}" for k, v in self.set.items()) or "no values (the run holds its keys)"
        return f"{self.name!r} ({self.trigger}): {values}"


@dataclasses.dataclass
class Running:
    """The objects of a training run that a phase changes in place."""

    env: Any  # the TransformedEnv: the Go1Env and its reward stack
    loss: Any  # the PPO loss module (entropy coefficient)
    head: Any  # the actor's GaussianHead (std cap)
    planner: Any  # the GaitPlanner, shared by the collecting policy and the loss; None without one
    curriculum: Any  # the ImpulseCurriculum

    @property
    def task(self):
        return self.env.base_env.task

    @property
    def reward(self) -> RewardComposer:
        return next(t for t in self.env.transform if isinstance(t, RewardComposer))


# ---------------------------------------------------------------------------
# the settable keys and what puts each in force
# ---------------------------------------------------------------------------
def _command_ranges(run: Running, cfg) -> None:
    """Commands drawn from then on (at resets and every ``command_resample_s``) lie in the new ranges."""
    task = run.task
    for name in ("vx_range", "vy_range", "wz_range"):
        setattr(task.cfg, name, tuple(float(v) for v in cfg.env.task[name]))
    for name in ("heading_prob", "heading_gain"):  # .get: configs saved before the keys
        setattr(task.cfg, name, float(cfg.env.task.get(name, getattr(task.cfg, name))))
    task.cfg.validate()


def _termination(run: Running, cfg) -> None:
    run.task.cfg.termination = str(cfg.env.task.termination)
    run.task.cfg.validate()


def _push_jitter(run: Running, cfg) -> None:
    """Episodes starting from then on draw their push shift from the new jitter."""
    task = run.task
    task.cfg.push_jitter_s = float(cfg.env.task.push_jitter_s)
    task.cfg.validate()
    task.push_jitter_steps = int(round(task.cfg.push_jitter_s / task.dt))


def _slopes(run: Running, cfg) -> None:
    """Episodes starting from then on draw their floor's tilt from the new share and angles."""
    from synloco.envs.task import check_ground

    task = run.task
    task.cfg.slope_prob = float(cfg.env.task.slope_prob)
    task.cfg.slope_deg_range = tuple(float(v) for v in cfg.env.task.slope_deg_range)
    task.cfg.validate()
    check_ground(task.cfg, task.model_cfg)


def _contact_mix(run: Running, cfg) -> None:
    """Episodes starting from then on draw their contact preset from the new share."""
    task = run.task
    task.cfg.mix_contact = str(cfg.env.task.mix_contact)
    task.cfg.mix_contact_prob = float(cfg.env.task.mix_contact_prob)
    task.cfg.validate()


def _pushes(run: Running, cfg) -> None:
    """The loop's own rule (``synloco.train.set_pushes``): the curriculum's pushes when it is on, else the config's."""
    from synloco.train import set_pushes

    set_pushes(run.task, cfg, run.curriculum)


def _noise_cap(run: Running, cfg) -> None:
    """The std cap at once; the loop caps again after every optimiser step with the config in force."""
    from synloco.train import cap_std

    cap_std(run.head, cfg.algo.noise_std_max)


def _entropy(run: Running, cfg) -> None:
    if getattr(run.loss, "_entropy_coeff_map", None) is not None:
        raise RecipeError("algo.entropy_coef: the loss has one entropy coefficient per action head; "
                          "a recipe sets the scalar one only")
    run.loss.entropy_coeff.fill_(float(cfg.algo.entropy_coef))


def _stance_width(run: Running, cfg) -> None:
    """As ``synloco.train.make_planner`` sets it: the stance width, or without one the config's hip mean."""
    if run.planner is None:
        raise RecipeError("planner.stance_width: this run has no planner (planner.enabled=false)")
    if cfg.planner.stance_width is not None:
        run.planner.network.set_stance_width(cfg.planner.stance_width)
    else:
        run.planner.network.set_hip_mean(cfg.planner.get("hip_mean"))


def _reward(run: Running, cfg) -> None:
    """Every term rebuilt from the reward config in force and swapped in where it stands, and the weights.

    Terms keep no state, so a rebuilt term computes exactly what a term built with these
    parameters at the start would. A term the config in force does not weigh keeps weight 0.
    """
    from synloco.train import reward_arguments

    composer = run.reward
    args = reward_arguments(cfg, run.planner, composer.dt, extra_terms=composer.terms)
    rebuilt = make_reward_transform(**args)
    composer.replace_term(*(term.clone() for term in rebuilt.terms.values()))
    for name, weight in rebuilt.weights.items():
        composer.set_weight(name, weight)
    composer.weighted_sum.only_positive = rebuilt.only_positive


_KEYS: dict[str, tuple[Callable, ...]] = {
    **{f"env.task.{n}": (_command_ranges,) for n in ("vx_range", "vy_range", "wz_range", "heading_prob",
                                                     "heading_gain")},
    "env.task.termination": (_termination,),
    "env.task.push_interval_s": (_pushes,),
    "env.task.push_max_vel": (_pushes,),
    "env.task.push_jitter_s": (_push_jitter,),
    "env.task.slope_prob": (_slopes,),
    "env.task.slope_deg_range": (_slopes,),
    "env.task.mix_contact": (_contact_mix,),
    "env.task.mix_contact_prob": (_contact_mix,),
    # the loop's impulse curriculum reads its settings from the config in force
    **{f"curriculum.{n}": (_pushes,) for n in ("enabled", "threshold", "interval_factor", "vel_step",
                                               "min_interval_s", "max_vel")},
    "algo.noise_std_max": (_noise_cap,),
    # the adaptive learning rate's rule, the mirror loss and the augmentation read them from the config in force
    # at their next step
    **{f"algo.{n}": () for n in ("desired_kl", "lr_min", "lr_max", "symmetry_coef", "augment_symmetry")},
    "algo.entropy_coef": (_entropy,),
    "planner.stance_width": (_stance_width, _reward),  # the swing-contact term's heights follow the planner
    "reward.only_positive": (_reward,),
}
# the order in which a step's changes are put in force: the planner before the reward it feeds
_ORDER = (_stance_width, _reward, _command_ranges, _termination, _push_jitter, _slopes, _contact_mix, _pushes,
          _noise_cap, _entropy)


def _reward_parameters() -> set[str]:
    return {p for cls in TERM_REGISTRY.values() for p in term_params(cls)}


def settable_keys() -> list[str]:
    """Every key a phase may set: the task, curriculum, PPO and planner keys above, ``reward.terms.<name>``
    for every registered term, and ``reward.<parameter>`` for every parameter a registered term takes."""
    return sorted([*_KEYS, *(f"reward.terms.{n}" for n in TERM_REGISTRY),
                   *(f"reward.{p}" for p in _reward_parameters())])


def _appliers(key: str) -> tuple[Callable, ...]:
    if key in _KEYS:
        return _KEYS[key]
    if key.startswith("reward.terms.") and key.removeprefix("reward.terms.") in TERM_REGISTRY:
        return (_reward,)
    if key.startswith("reward.") and key.removeprefix("reward.") in _reward_parameters():
        return (_reward,)
    valid = settable_keys()
    raise RecipeError(f"{key!r} cannot be set by a recipe phase.{suggest(key, valid)} Settable keys: {valid}")


# ---------------------------------------------------------------------------
# building and checking
# ---------------------------------------------------------------------------
def _trigger(name: str, at_iteration, when) -> AtIteration | WhenMetric:
    where = f"recipe phase {name!r}"
    if (at_iteration is None) == (when is None):
        raise RecipeError(f"{where} needs one trigger: at_iteration: N or when: {{metric, above|below, "
                          f"for_iterations}}, got at_iteration={at_iteration!r}, when={when!r}")
    if at_iteration is not None:
        if isinstance(at_iteration, bool) or not isinstance(at_iteration, int) or at_iteration < 1:
            raise RecipeError(f"{where}: at_iteration must be an iteration >= 1, got {at_iteration!r}")
        return AtIteration(at_iteration)
    when = dict(when)
    unknown = set(when) - {"metric", "above", "below", "for_iterations"}
    if unknown:
        raise RecipeError(f"{where}: unknown when key(s) {sorted(unknown)}; valid: ['above', 'below', "
                          "'for_iterations', 'metric']")
    metric = when.get("metric")
    group, _, rest = str(metric).partition("/")
    if not isinstance(metric, str) or group not in METRIC_GROUPS or not rest:
        raise RecipeError(f"{where}: when.metric must be a logged metric 'group/name' with group in "
                          f"{list(METRIC_GROUPS)}, e.g. 'reward/tracking_lin_vel', got {metric!r}")
    if group == "reward" and rest not in TERM_REGISTRY and rest != "total_per_step":
        valid = sorted(TERM_REGISTRY) + ["total_per_step"]
        raise RecipeError(f"{where}: when.metric {metric!r} is no reward term's.{suggest(rest, valid)} "
                          f"Valid: {['reward/' + n for n in valid]}")
    above, below = when.get("above"), when.get("below")
    if (above is None) == (below is None):
        raise RecipeError(f"{where}: when needs one threshold, above or below, got above={above!r}, below={below!r}")
    threshold = above if above is not None else below
    if isinstance(threshold, bool) or not isinstance(threshold, (int, float)) or not math.isfinite(threshold):
        raise RecipeError(f"{where}: the when threshold must be a finite number, got {threshold!r}")
    n = when.get("for_iterations", 1)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise RecipeError(f"{where}: when.for_iterations must be an integer >= 1, got {n!r}")
    return WhenMetric(metric, None if above is None else float(above), None if below is None else float(below), n)


def _plain(value):
    return OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value


def _show(value) -> str:
    return "null" if value is None else str(value)


class Recipe:
    """The phases of one run and where the run is in them (the phases in force, the next trigger's window).

    Args:
        phases: mappings with ``name``, one trigger (``at_iteration`` or ``when``) and ``set``
            (``{dotted key: value}``), in order.
        cfg: the run's config; every phase's config in force is checked against it.
        name: the recipe's name, for messages.
        hold: settable keys no phase changes in this run (their sets are dropped; a phase left with
            none still comes into force at its trigger, the next one's window counting from it).
    """

    def __init__(self, phases: Sequence[Mapping], cfg: DictConfig, name: str = "recipe", hold: Sequence[str] = ()):
        self.name, self._base = name, cfg
        self.hold = list(dict.fromkeys(_plain(hold) or []))
        for key in self.hold:
            try:
                _appliers(key)
            except RecipeError as e:
                raise RecipeError(f"recipe {name!r}: recipe.hold: {e}") from None
        self.phases: list[Phase] = []
        for i, raw in enumerate(phases):
            raw = dict(_plain(raw))
            unknown = set(raw) - {"name", "at_iteration", "when", "set"}
            pname = raw.get("name")
            if not isinstance(pname, str) or not pname:
                raise RecipeError(f"recipe {name!r}: phase {i + 1} needs a name, got {pname!r}")
            if unknown:
                raise RecipeError(f"recipe phase {pname!r}: unknown key(s) {sorted(unknown)}; valid: "
                                  "['at_iteration', 'name', 'set', 'when']")
            if pname in (p.name for p in self.phases):
                raise RecipeError(f"recipe {name!r}: two phases are named {pname!r}")
            values = raw.get("set") or {}
            if not isinstance(values, Mapping) or not values:
                raise RecipeError(f"recipe phase {pname!r}: set must name at least one key, got {values!r}")
            for key in values:
                _appliers(key)
            values = {k: v for k, v in values.items() if k not in self.hold}
            self.phases.append(Phase(pname, _trigger(pname, raw.get("at_iteration"), raw.get("when")), values))
        at = [(p.name, p.trigger.iteration) for p in self.phases if isinstance(p.trigger, AtIteration)]
        for (a, ia), (b, ib) in zip(at, at[1:]):
            if ib <= ia:
                raise RecipeError(f"recipe {name!r}: phases out of order: {b!r} at iteration {ib} comes after "
                                  f"{a!r} at iteration {ia}; list the phases in the order they come into force")
        self.index = 0  # phases in force
        self.window: list[float] = []  # the next phase's metric values, when it has a metric trigger
        self._configs: dict[int, DictConfig] = {}
        for k in range(1, len(self.phases) + 1):
            self._check(k)

    @classmethod
    def from_config(cls, cfg: DictConfig) -> Recipe:
        """The recipe of ``cfg.recipe`` (none: no phases)."""
        node = cfg.get("recipe")
        if node is None:
            return cls([], cfg, "none")
        return cls(list(node.get("phases") or []), cfg, str(node.get("name") or "recipe"), node.get("hold") or [])

    # ---- what is in force -----------------------------------------------------
    @property
    def keys(self) -> list[str]:
        """Every key some phase sets, in the order they first appear."""
        return list(dict.fromkeys(k for p in self.phases for k in p.set))

    @property
    def reward_terms(self) -> list[str]:
        """The reward terms some phase weighs: the reward stack holds them from the start."""
        return [k.removeprefix("reward.terms.") for k in self.keys if k.startswith("reward.terms.")]

    @property
    def config(self) -> DictConfig:
        """The config in force (read-only): the run's with the sets of the phases in force."""
        return self.config_after(self.index)

    def config_after(self, k: int) -> DictConfig:
        """The config with the sets of the first ``k`` phases (read-only)."""
        if k == 0:
            return self._base
        if k not in self._configs:
            cfg = self._base.copy()
            OmegaConf.set_readonly(cfg, False)
            with open_dict(cfg):
                for phase in self.phases[:k]:
                    for key, value in phase.set.items():
                        OmegaConf.update(cfg, key, value, merge=False, force_add=True)
            OmegaConf.set_readonly(cfg, True)
            self._configs[k] = cfg
        return self._configs[k]

    def _check(self, k: int) -> None:
        from synloco.config import validate
        from synloco.train import reward_arguments

        phase = self.phases[k - 1]
        try:
            cfg = self.config_after(k)
            validate(cfg)
            if cfg.planner.get("stance_width") is not None and not cfg.planner.enabled:
                raise ValueError("planner.stance_width needs the planner (planner.enabled=true)")
            # the swing-contact term's heights come from the planner when the env is built; any four check the rest
            args = reward_arguments(cfg, None, 0.02, extra_terms=self.reward_terms, default_swing_z=[0.0] * 4)
            make_reward_transform(**args)
        except RecipeError:
            raise
        except Exception as e:  # Hydra's type errors, validate's and the reward's messages
            raise RecipeError(f"recipe {self.name!r}, phase {phase.describe()}: {e}") from e

    def values(self) -> dict[str, Any]:
        """The value in force of every key some phase sets."""
        cfg = self.config
        # a term no phase in force weighs yet is in the reward stack at weight 0
        return {key: _plain(OmegaConf.select(cfg, key, default=0.0 if key.startswith("reward.terms.") else None))
                for key in self.keys}

    def metrics(self) -> dict[str, Any]:
        """``train/phase`` (the number of phases in force, 0: the config's own values) and ``train/<key>``
        for every key some phase sets (a range as ``.low`` and ``.high``, null as NaN)."""
        out: dict[str, Any] = {"train/phase": self.index}
        for key, value in self.values().items():
            if isinstance(value, (list, tuple)):
                out.update({f"train/{key}.low": float(value[0]), f"train/{key}.high": float(value[1])})
            elif isinstance(value, bool):
                out[f"train/{key}"] = float(value)
            elif value is None or isinstance(value, (int, float)):
                out[f"train/{key}"] = float("nan") if value is None else float(value)
            else:
                out[f"train/{key}"] = value
        return out

    def summary(self) -> str:
        """One line: the phase in force and the values in force."""
        if self.index == 0:
            return f"recipe {self.name!r}: no phase in force yet (the config's values)"
        values = ", ".join(f"{k}={_show(v)}" for k, v in self.values().items())
        return f"recipe {self.name!r}: phase {self.index}/{len(self.phases)} {self.phases[self.index - 1].name!r} " \
               f"in force: {values}"

    # ---- advancing --------------------------------------------------------------
    def advance(self, iteration: int, metrics: Mapping[str, float] | None = None) -> list[Phase]:
        """After iteration ``iteration`` (0: before the first) with its ``metrics``: the phases that come
        into force for the next one, in order (none, one, or several when several are due)."""
        entered = []
        while self.index < len(self.phases):
            phase = self.phases[self.index]
            trigger = phase.trigger
            if isinstance(trigger, AtIteration):
                due = iteration + 1 >= trigger.iteration
            else:
                if metrics is None or entered:
                    break  # a metric counts from the iteration after the phase before it came into force
                value = metrics.get(trigger.metric)
                if value is None and trigger.metric not in EPISODE_METRICS:
                    raise RecipeError(f"recipe phase {phase.name!r}: metric {trigger.metric!r} is not logged; "
                                      f"logged metrics: {sorted(metrics)}")
                if value is not None and math.isfinite(value):
                    self.window = [*self.window, float(value)][-trigger.for_iterations:]
                due = trigger.passed(self.window)
            if not due:
                break
            self.index += 1
            self.window = []
            entered.append(phase)
        return entered

    def put_in_force(self, run: Running, keys: Sequence[str] | None = None) -> None:
        """The config in force's values of ``keys`` (default: every key some phase sets) on ``run``'s objects."""
        keys = self.keys if keys is None else keys
        todo = {fn for key in keys for fn in _appliers(key)}
        for fn in _ORDER:
            if fn in todo:
                fn(run, self.config)

    def step(self, iteration: int, metrics: Mapping[str, float], run: Running) -> list[str]:
        """:meth:`advance`, then the entered phases' values in force on ``run``; a line for each phase."""
        entered = self.advance(iteration, metrics)
        self.put_in_force(run, [k for p in entered for k in p.set])
        return [f"iteration {iteration + 1}: recipe {self.name!r} phase {self.index - len(entered) + i + 1}/"
                f"{len(self.phases)} {p.describe()}" for i, p in enumerate(entered)]

    def replayed(self, rows: Sequence[Mapping], iteration: int) -> tuple[int, list[float]] | None:
        """Where this recipe would be after ``iteration``, advanced from a new run over a run's logged
        ``rows`` (one per iteration, with ``train/iteration``, ``train/phase`` and the trigger metrics):
        the phases in force and the next trigger's window. None when a row is missing or the run had
        another number of phases in force than this recipe would in some iteration. Leaves the recipe as
        it is."""
        by_it = {int(r["train/iteration"]): r for r in rows if "train/iteration" in r}
        if any(i not in by_it or "train/phase" not in by_it[i] for i in range(1, iteration + 1)):
            return None
        saved = self.index, self.window
        self.index, self.window = 0, []
        try:
            self.advance(0)
            for i in range(1, iteration + 1):
                row = by_it[i]
                if row["train/phase"] != self.index:
                    return None
                self.advance(i, {k: math.nan if v is None else v for k, v in row.items()})  # logged NaN is null
            return self.index, list(self.window)
        except RecipeError:  # a trigger's metric the run did not log
            return None
        finally:
            self.index, self.window = saved

    # ---- checkpoints --------------------------------------------------------------
    def state_dict(self) -> dict:
        return {"name": self.name, "phases": [p.name for p in self.phases], "index": self.index,
                "window": list(self.window)}

    def start(self, state: dict | None, iteration: int, rows: Sequence[Mapping] | None = None) -> list[str]:
        """Before the first iteration after ``iteration``: the checkpoint's place in the recipe (``state``;
        None for a new run) and the phases due; lines saying so. :meth:`put_in_force` then puts the
        values in force on the run's fresh objects.

        A checkpoint whose recipe had other phases (or none) goes on where this recipe would be had the
        run trained with it, when its logged ``rows`` (its ``metrics.jsonl``) show that: this recipe,
        replayed over them (:meth:`replayed`), has the checkpoint's phases in force at every iteration.
        That holds for a recipe that appends phases to the checkpoint's: a late phase is tried from a
        checkpoint before it exactly as in a run from the first iteration. Otherwise this recipe starts
        over at ``iteration``: its ``at_iteration`` phases up to the next iteration come into force at
        once, its metric triggers count from here.
        """
        notes = []
        had = list(state.get("phases", [])) if state else []
        names = [p.name for p in self.phases]
        k = int(state["index"]) if state else 0  # the checkpoint's phases in force
        if state is not None and had == names:
            self.index, self.window = k, [float(v) for v in state["window"]]
        elif state is not None and rows is not None and names[:k] == had[:k] \
                and (place := self.replayed(rows, iteration)) is not None and place[0] >= k:
            self.index, self.window = place
            notes.append(f"the checkpoint was trained with recipe {state.get('name')!r} and its phases {had}; "
                         f"this run's recipe {self.name!r} had them in force at the same iterations (replayed "
                         f"over the run's metrics) and goes on from its place there")
        elif (self.phases or had) and iteration > 0:
            old = f"recipe {state.get('name')!r} with {state['index']} of its phases {had} in force" if state else \
                "no recipe"
            now = "starts" if self.phases else "has no phases: the config's values hold"
            notes.append(f"the checkpoint was trained with {old}; this run's recipe {self.name!r} {now} "
                         f"from iteration {iteration + 1}")
        self.advance(iteration)
        if self.phases:
            if self.hold:
                notes.append(f"recipe {self.name!r} holds {', '.join(self.hold)} at the config's values")
            notes.append(self.summary())
        return notes
