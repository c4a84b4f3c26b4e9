"""Typed schema of the training config (Hydra structured config, STYLE.md point 7).

``conf/config.yaml`` composes groups (``env``, ``cpg``, ``planner``, ``reward``,
``algo``, ``curriculum``, ``recipe``, ``logger``) over this schema, so a typo'd key or a
wrong type fails at composition with Hydra's own message naming it. Experiments
(``conf/experiment/``) are diffs over the defaults.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from synloco.envs.go1_model import ModelConfig
from synloco.envs.task import TaskConfig
from synloco.guards import check_train_config
from synloco.modules.policy import PRECISION_CHOICES, PolicyConfig

PLANNER_INITS = ("cloned", "default_pose")


@dataclass
class EnvConfig:
    nthread: int = 2  # threads of MuJoCo's batched stepping
    action_clip: float = 10.0  # |a| limit before the residual scale
    model: ModelConfig = field(default_factory=ModelConfig)
    task: TaskConfig = field(default_factory=TaskConfig)


@dataclass
class PlannerConfig:
    """The CPG planner in the policy graph (SYNLOCO Sec. III)."""

    enabled: bool = True  # False: the no-CPG ablation, q = q_default + scale * a
    weights: Optional[str] = None  # planner file; None: the shipped trot weights
    init: str = "cloned"  # "cloned": BC weights; "default_pose": motor layer plays the default pose
    hip_mean: Optional[float] = None  # [rad] each hip's mean over the cycle; None: the clone's (CPGNetwork.set_hip_mean)
    stance_width: Optional[float] = None  # [m] feet moved out to +-width/2; None: the clone's (set_stance_width)
    symmetric: bool = False  # True: the clone's left-right symmetric part (CPGNetwork.symmetrise); False: the clone
    # > 0: a 13th action sets the planner's rate to (1 + phase_rate clip(a, -1, 1)) times its own
    # (synloco.modules.planner.PhaseAdvance); 0: the paper's fixed rhythm and 12 actions
    phase_rate: float = 0.0


@dataclass
class PPOConfig:
    """PPO hyper-parameters (SYNLOCO Table II; rsl_rl's adaptive learning rate): ``conf/algo/ppo_paper.yaml``."""

    num_envs: int = 4096
    steps_per_env: int = 24  # rollout length per iteration
    num_minibatches: int = 4
    epochs: int = 5
    iterations: int = 300  # a total, counted from iteration 0
    lr: float = 1.0e-3
    adaptive_lr: bool = True
    desired_kl: float = 0.01
    lr_min: float = 1.0e-5
    lr_max: float = 1.0e-2
    gamma: float = 0.99
    lmbda: float = 0.95
    entropy_coef: float = 0.01
    clip_epsilon: float = 0.2
    value_coef: float = 1.0
    max_grad_norm: float = 1.0
    # Cap on the actor's state-independent std, applied after every optimiser step and on resume
    # (None: free, as rsl_rl). Training acts with the noise and deployment without it, so a large
    # std lets the mean drift from what the noiseless robot needs; a cap narrows that gap.
    noise_std_max: Optional[float] = None
    # rsl_rl's loss details (train.make_loss, train.clip_gradients): "minibatch" normalises the
    # advantages per mini-batch (torchrl's), "batch" over the whole batch (rsl_rl's), "none" not at all;
    # value_clip bounds the value change per update in a clipped value loss (rsl_rl: clip_epsilon; None: off);
    # grad_clip "joint" clips the norm over actor and critic together, "separate" each network (rsl_rl's)
    advantage_norm: str = "batch"
    value_clip: Optional[float] = 0.2
    grad_clip: str = "separate"
    # the mini-batches of an iteration's epochs (train.minibatches): "reshuffle" draws a new permutation
    # of the batch every epoch, "fixed" (rsl_rl's) one per iteration, the same mini-batches in every epoch
    minibatch_order: str = "fixed"
    # the dtype of the networks' hidden layers in collection and update (synloco.modules.policy.MLP):
    # float32, bfloat16 (float32 weights, gradients and outputs; several times faster on CPUs with AMX),
    # or auto: bfloat16 where the CPU multiplies it in hardware, else float32 (a run records which)
    precision: str = "auto"
    # weight of a mirror loss on the actor (train.symmetry_loss: its mean on the left-right mirrored
    # input against the mirror of its mean, synloco.modules.symmetry); 0: the paper's PPO, which has none.
    # train/asymmetry logs that gap whatever the weight.
    symmetry_coef: float = 0.0
    # rsl_rl's symmetry data augmentation: every PPO mini-batch also holds its frames' left-right mirror
    # images (synloco.modules.symmetry.with_mirror), so each update step sees twice the frames
    augment_symmetry: bool = False


@dataclass
class CurriculumConfig:
    """Impulse curriculum (docs/paper_readings.md Sec. 6): stronger, more frequent pushes as tracking improves."""

    enabled: bool = True
    start_interval_s: float = 15.0
    start_max_vel: float = 1.8  # m/s
    threshold: float = 0.7  # mean tracking_lin_vel term per step, in [0, 1]
    interval_factor: float = 0.9  # interval *= factor at each promotion
    vel_step: float = 0.1  # max |dv| += step at each promotion [m/s]
    min_interval_s: float = 5.0
    max_vel: float = 3.0  # m/s


@dataclass
class WhenConfig:
    """A phase's metric trigger (synloco.recipe.WhenMetric): the mean of ``metric`` over ``for_iterations``."""

    metric: str = MISSING  # a logged metric: reward/<term>, train/..., time/...
    above: Optional[float] = None
    below: Optional[float] = None
    for_iterations: int = 1


@dataclass
class PhaseConfig:
    """One phase of a recipe: its name, one trigger, and the config values it puts in force."""

    name: str = ""
    at_iteration: Optional[int] = None  # in force from this iteration (1 = the first) on
    when: Optional[WhenConfig] = None
    set: Dict[str, Any] = field(default_factory=dict)  # {dotted key: value}; keys: synloco.recipe.settable_keys


@dataclass
class RecipeConfig:
    """What changes during one run, and when (synloco.recipe; conf/recipe/). No phases: the config's values throughout."""

    name: str = "none"
    phases: List[PhaseConfig] = field(default_factory=list)
    hold: List[str] = field(default_factory=list)  # keys no phase changes in this run (an ablation's removals)


@dataclass
class LoggerConfig:
    mode: str = "offline"  # wandb mode: online | offline | disabled
    project: str = "synloco"
    entity: Optional[str] = None
    log_every: int = 1  # iterations
    progress: bool = True  # a tqdm progress bar


@dataclass
class TrainConfig:
    name: str = "synloco"  # experiment name, part of the run name
    seed: int = 0
    resume: Optional[str] = None  # checkpoint to continue from
    # checkpoint whose networks start a new run (fresh optimiser, iteration 0); inputs appended since
    # (e.g. policy.actor_privileged) start with zero weights: synloco.checkpoint.warm_start
    init_from: Optional[str] = None
    run_dir: Optional[str] = None  # None: Hydra's run directory
    checkpoint_every: int = 100  # iterations; 0 = only the final one
    torch_threads: int = 2
    env: EnvConfig = field(default_factory=EnvConfig)
    cpg: Any = None  # conf/cpg/*: fields of synloco.modules.cpg_config.CPGConfig (frozen, validated)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    reward: Any = None  # conf/reward/*: {terms: {name: weight}, dt, params...}
    algo: PPOConfig = field(default_factory=PPOConfig)
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    recipe: RecipeConfig = field(default_factory=RecipeConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)


def register_configs() -> None:
    """Register the schema (``train_schema``) in Hydra's ConfigStore."""
    ConfigStore.instance().store(name="train_schema", node=TrainConfig)


def validate(cfg) -> None:
    """Checks Hydra's schema cannot express: choices among strings, value ranges
    (:func:`synloco.guards.check_train_config`), keys that exclude each other."""
    if cfg.planner.init not in PLANNER_INITS:
        raise ValueError(f"Unknown planner.init {cfg.planner.init!r}; valid choices: {list(PLANNER_INITS)}")
    if cfg.logger.mode not in ("online", "offline", "disabled"):
        raise ValueError(f"Unknown logger.mode {cfg.logger.mode!r}; valid choices: ['online', 'offline', 'disabled']")
    if cfg.reward is None or "terms" not in cfg.reward:
        raise ValueError("reward config has no 'terms'; pick one of conf/reward/*.yaml, e.g. reward=synloco")
    if cfg.planner.get("hip_mean") is not None and cfg.planner.get("stance_width") is not None:
        raise ValueError(f"planner.hip_mean={cfg.planner.hip_mean} and planner.stance_width={cfg.planner.stance_width} "
                         "both set the planner's stance: give one of them")
    rate = cfg.planner.get("phase_rate", 0.0)
    if not 0.0 <= rate < 1.0:
        raise ValueError(f"planner.phase_rate must lie in [0, 1) (0: the paper's fixed rhythm), got {rate!r}")
    if rate > 0 and not cfg.planner.enabled:
        raise ValueError(f"planner.phase_rate={rate} sets the planner's rate: it needs the planner "
                         "(planner.enabled=true)")
    if cfg.get("resume") and cfg.get("init_from"):
        raise ValueError(f"resume={cfg.resume!r} continues a run, init_from={cfg.init_from!r} starts a new one "
                         "from its networks: give one of them")
    cap = cfg.algo.get("noise_std_max")
    if cap is not None and not cap > 0:
        raise ValueError(f"algo.noise_std_max must be > 0 or null, got {cap!r}")
    for key, choices in (("advantage_norm", ("batch", "minibatch", "none")), ("grad_clip", ("joint", "separate")),
                         ("minibatch_order", ("reshuffle", "fixed"))):
        if cfg.algo.get(key, choices[0]) not in choices:
            raise ValueError(f"Unknown algo.{key} {cfg.algo.get(key)!r}; valid choices: {list(choices)}")
    if cfg.algo.get("precision", "float32") not in PRECISION_CHOICES:
        raise ValueError(f"Unknown algo.precision {cfg.algo.get('precision')!r}; "
                         f"valid choices: {list(PRECISION_CHOICES)}")
    if not cfg.algo.get("symmetry_coef", 0.0) >= 0:
        raise ValueError(f"algo.symmetry_coef must be >= 0 (0: no mirror loss), got {cfg.algo.get('symmetry_coef')!r}")
    clip = cfg.algo.get("value_clip")
    if clip is not None and not clip > 0:
        raise ValueError(f"algo.value_clip must be > 0 or null, got {clip!r}")
    check_train_config(cfg)


def model_config(node) -> ModelConfig:
    """A ``ModelConfig`` from a config node or dict (structured or plain YAML)."""
    from omegaconf import OmegaConf

    from synloco.envs.go1_model import PayloadConfig

    values = OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else dict(node)
    values["payloads"] = tuple(p if isinstance(p, PayloadConfig) else PayloadConfig(**p)
                               for p in values.get("payloads", ()))
    return ModelConfig(**values)


def task_config(node) -> TaskConfig:
    """A ``TaskConfig`` from a config node or dict (structured or plain YAML)."""
    from omegaconf import OmegaConf

    values = OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else dict(node)
    return TaskConfig(**values)


def policy_config(node) -> PolicyConfig:
    """A ``PolicyConfig`` from a config node or dict."""
    from omegaconf import OmegaConf

    values = OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else dict(node)
    return PolicyConfig(**values)
