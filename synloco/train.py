"""Residual PPO training, SYNLOCO phase 2 (Sec. IV): ``python -m synloco.train``.

Read top to bottom (CleanRL's order): build env, planner and networks; then each
iteration collects ``num_envs x steps_per_env`` frames with torchrl's
``Collector``, computes GAE, runs ``epochs x num_minibatches`` ``ClipPPOLoss``
updates with rsl_rl's adaptive learning rate, drives the impulse curriculum and
the recipe's phases (:mod:`synloco.recipe`), logs every reward term, and
checkpoints. ``train(cfg)`` is importable; the Hydra entry point at the bottom
only wraps it.
"""

from __future__ import annotations

import math
import os
import signal
import sys
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

if __name__ == "__main__":  # the entry point, before torch loads OpenMP (which reads it once); not on import
    # idle OpenMP threads spin 10 k rounds before they sleep, not libgomp's 300 k: on shared cores a spinning
    # thread takes the core from the one the others wait for (results/benchmarks/README.md)
    os.environ.setdefault("GOMP_SPINCOUNT", "10000")

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDict
from torchrl.collectors import Collector
from torchrl.envs import Compose, InitTracker, RewardSum, StepCounter, TransformedEnv
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from synloco import keys as K
from synloco.checkpoint import (CheckpointError, load_checkpoint, load_networks, read_checkpoint,
                               save_checkpoint, warm_start)
from synloco.config import model_config, policy_config, register_configs, task_config, validate
from synloco.envs.batched import Go1Env
from synloco.guards import check_update
from synloco.modules.cpg_config import CPGConfig
from synloco.modules.planner import GaitPlanner, load_planner
from synloco.modules.policy import (POLICY_INPUT, GaussianHead, PlannerReadout, input_layout, make_actor_critic,
                                     resolve_precision, set_precision)
from synloco.modules.symmetry import action_mirror, input_mirror, with_mirror
from synloco.recipe import Recipe, Running
from synloco.rewards import RewardComposer, make_reward_transform
from synloco.rundir import METRICS, claim_run_dir, logged_rows, resumes_last, start_run_files


# ---------------------------------------------------------------------------
# factories
# ---------------------------------------------------------------------------
def make_planner(cfg: DictConfig) -> GaitPlanner | None:
    """The frozen CPG planner of the config, or None for the no-CPG ablation."""
    if not cfg.planner.enabled:
        return None
    cpg = CPGConfig.from_mapping(OmegaConf.to_container(cfg.cpg, resolve=True))
    planner = load_planner(cfg.planner.weights, cpg)
    if cfg.planner.init == "default_pose":
        fit_default_pose(planner)
    if cfg.planner.get("symmetric", False):  # before the stance offsets, which read the cycle's mean pose
        planner.network.symmetrise()
    # .get: configs saved before the keys; config.validate refuses both at once
    if cfg.planner.get("stance_width") is not None:
        planner.network.set_stance_width(cfg.planner.stance_width)
    else:
        planner.network.set_hip_mean(cfg.planner.get("hip_mean"))
    planner.phase_rate = float(cfg.planner.get("phase_rate", 0.0))
    return planner


def fit_default_pose(planner: GaitPlanner) -> None:
    """Motor weights that play the default pose at every phase (least squares on the cycle)."""
    from synloco.envs.go1_model import DEFAULT_JOINT_POS

    net = planner.network
    with torch.no_grad():
        states = net.cycle_states(np.linspace(0.0, 1.0, 200, endpoint=False))
        feats = net.features(states).double()
        target = torch.as_tensor(DEFAULT_JOINT_POS).expand(len(states), -1)
        weight = torch.linalg.lstsq(feats, target).solution.T
        net.motor.weight.copy_(weight.float())


def make_env(cfg: DictConfig, planner: GaitPlanner | None, num_envs: int | None = None,
             seed: int | None = None, extra_terms: Sequence[str] = ()) -> TransformedEnv:
    """The batched Go1 env with InitTracker, the planner's primer and the reward stack.

    ``extra_terms`` join the reward stack at weight 0 (computed and logged, not added): the terms
    a recipe phase weighs later (:attr:`synloco.recipe.Recipe.reward_terms`).
    """
    base = Go1Env(num_envs=num_envs or cfg.algo.num_envs, model=model_config(cfg.env.model),
                  task=task_config(cfg.env.task), nthread=cfg.env.nthread,
                  seed=cfg.seed if seed is None else seed, action_clip=cfg.env.action_clip,
                  extra_actions=int(planner is not None and planner.phase_rate > 0),
                  obs_history=int(cfg.policy.get("obs_history", 0)))
    reward = reward_arguments(cfg, planner, base.control_dt, extra_terms)
    transforms = [InitTracker()]
    if planner is not None:
        transforms.append(planner.make_tensordict_primer())
    transforms += [make_reward_transform(**reward), RewardSum(), StepCounter()]
    return TransformedEnv(base, Compose(*transforms))


def reward_arguments(cfg: DictConfig, planner: GaitPlanner | None, dt: float, extra_terms: Sequence[str] = (),
                     default_swing_z: Sequence[float] | None = None) -> dict:
    """The arguments of :func:`~synloco.rewards.make_reward_transform` for ``cfg.reward`` at policy period ``dt``.

    ``extra_terms`` not in ``cfg.reward.terms`` get weight 0. The swing-contact term's heights are
    ``cfg.reward.swing_z``, else the planner's (``CPGNetwork.swing_heights``), else ``default_swing_z``.
    """
    reward = OmegaConf.to_container(cfg.reward, resolve=True)
    reward = {k: v for k, v in reward.items() if not k.startswith("_")}
    reward["terms"] = {**reward["terms"], **{n: 0.0 for n in extra_terms if n not in reward["terms"]}}
    reward["dt"] = dt
    if "swing_contact" in reward["terms"] and reward.get("swing_z") is None:
        if planner is None and default_swing_z is None:
            raise ValueError("reward term 'swing_contact' needs the planner's swing (planner.enabled=true) "
                             "or reward.swing_z, four body-frame heights [m]")
        reward["swing_z"] = planner.network.swing_heights() if planner is not None else list(default_swing_z)
    return reward


# ---------------------------------------------------------------------------
# PPO pieces that torchrl leaves to the user
# ---------------------------------------------------------------------------
def gaussian_kl(loc0, scale0, loc1, scale1) -> torch.Tensor:
    """KL(N0 || N1) of diagonal Gaussians, summed over action dims (rsl_rl's formula)."""
    return (torch.log(scale1 / scale0) + (scale0**2 + (loc0 - loc1) ** 2) / (2 * scale1**2) - 0.5).sum(-1)


def adapt_lr(lr: float, kl: float, algo) -> float:
    """rsl_rl's rule: lr / 1.5 when KL > 2 x desired, lr x 1.5 when 0 < KL < desired / 2.

    A KL of exactly 0 (the first mini-batch of an iteration, before any step) leaves lr as it is. The
    result lies in [lr_min, lr_max], so bounds a recipe phase moves hold from its first step.
    """
    if kl > 2.0 * algo.desired_kl:
        lr = lr / 1.5
    elif 0.0 < kl < 0.5 * algo.desired_kl:
        lr = lr * 1.5
    return min(algo.lr_max, max(algo.lr_min, lr))


def normalize_advantage(data: TensorDict) -> None:
    """Advantages to zero mean and unit std over the whole batch (rsl_rl's default), in place."""
    adv = data["advantage"]
    data["advantage"] = (adv - adv.mean()) / (adv.std() + 1e-8)


class PPOLoss(ClipPPOLoss):
    """torchrl's ``ClipPPOLoss`` that also returns the policy's ``loc`` and ``scale`` on the mini-batch.

    They are the distribution the loss itself computed, before the optimiser's step: the one
    rsl_rl's adaptive learning rate measures the KL on (:func:`gaussian_kl`), so the update
    needs no second actor forward pass for it.
    """

    def _log_weight(self, tensordict, adv_shape):
        log_weight, dist, kl_approx, log_is_weight = super()._log_weight(tensordict, adv_shape)
        self._dist = dist
        return log_weight, dist, kl_approx, log_is_weight

    def forward(self, tensordict: TensorDict) -> TensorDict:
        losses = super().forward(tensordict)
        normal = self.__dict__.pop("_dist").base_dist
        losses.set("loc", normal.loc.detach())
        losses.set("scale", normal.scale.detach())
        return losses


def symmetry_loss(head: GaussianHead, x: torch.Tensor, input_mirror: torch.Tensor,
                  action_mirror: torch.Tensor, loc: torch.Tensor | None = None) -> torch.Tensor:
    """Mean squared gap between the actor's mean on the mirrored input and the mirror of its mean on
    the input (``synloco.modules.symmetry``): 0 for a left-right symmetric policy. The target is
    detached, as in rsl_rl's mirror loss, so only the mirrored side moves. ``loc``: the actor's mean
    on ``x`` where the caller has it already (the PPO loss's own forward pass), which saves the
    actor one forward pass per mini-batch; None computes it."""
    with torch.no_grad():
        target = (head(x)[0] if loc is None else loc) @ action_mirror.T
    return ((head(x @ input_mirror.T)[0] - target) ** 2).mean()


def make_loss(actor, critic, algo) -> PPOLoss:
    """:class:`PPOLoss` (torchrl's ``ClipPPOLoss``) with the config's clip, entropy, value and advantage settings.

    ``algo.value_clip`` (None: plain squared error) is rsl_rl's clipped value loss;
    ``algo.advantage_norm`` "minibatch" normalises inside the loss, "batch" is done
    by :func:`normalize_advantage` before the epochs.
    """
    return PPOLoss(actor, critic, clip_epsilon=algo.clip_epsilon, entropy_coeff=algo.entropy_coef,
                   critic_coeff=algo.value_coef, loss_critic_type="l2",
                   normalize_advantage=algo.advantage_norm == "minibatch", clip_value=algo.value_clip)


def make_gae(critic, algo) -> GAE:
    """torchrl's ``GAE`` with the config's gamma and lambda, over the critic.

    deactivate_vmap: the critic on the batch and on its "next" as two plain calls (torch.vmap over
    the two is slower on CPU, the more so in bfloat16: 0.90 against 0.40 s at 98,304 frames).
    """
    return GAE(gamma=algo.gamma, lmbda=algo.lmbda, value_network=critic, average_gae=False, deactivate_vmap=True)


def clip_gradients(actor, critic, algo) -> None:
    """Gradient-norm clipping to ``algo.max_grad_norm``: over both networks ("joint") or each on its own
    ("separate", rsl_rl's: the critic's large gradients then never shrink the actor's step)."""
    if algo.grad_clip == "joint":
        torch.nn.utils.clip_grad_norm_(list(actor.parameters()) + critic_only_parameters(actor, critic),
                                       algo.max_grad_norm)
    else:
        torch.nn.utils.clip_grad_norm_(actor.parameters(), algo.max_grad_norm)
        torch.nn.utils.clip_grad_norm_(critic_only_parameters(actor, critic), algo.max_grad_norm)


def minibatches(frames: int, size: int, epochs: int, order: str = "reshuffle") -> Iterator[torch.Tensor]:
    """The frame indices of an iteration's optimiser steps: ``epochs`` passes over ``frames`` frames in
    mini-batches of ``size``. ``order`` "reshuffle" draws a new permutation every epoch; "fixed"
    (rsl_rl's ``mini_batch_generator``) one, so every epoch takes the same mini-batches in the same order."""
    perm = torch.randperm(frames)
    for epoch in range(epochs):
        if epoch and order == "reshuffle":
            perm = torch.randperm(frames)
        yield from perm.split(size)


def ppo_update(flat: TensorDict, batches: Iterable[torch.Tensor], loss_module: PPOLoss, optim, actor, critic,
               lr: float, algo, mirror: tuple[torch.Tensor, torch.Tensor]) -> tuple[float, dict, TensorDict]:
    """One iteration's PPO update on ``flat`` (the batch with its advantages, one frame per row), one
    optimiser step per index set of ``batches`` (:func:`minibatches`).

    Each step: the loss (on the mini-batch and, with ``algo.augment_symmetry``, its mirror image,
    ``synloco.modules.symmetry.with_mirror``; plus ``algo.symmetry_coef`` times the mirror loss,
    ``mirror`` = the input and action mirror matrices), gradient clipping (:func:`clip_gradients`), the KL of the loss's own
    distribution to the collecting one, and, with ``algo.adaptive_lr``, rsl_rl's lr rule
    (:func:`adapt_lr`) for this very step. Returns the lr after the last step, the means over the steps
    of the losses, the KL and the lr, and the last mini-batch.
    """
    head = next(m for m in actor.modules() if isinstance(m, GaussianHead))
    stats = {"loss_objective": 0.0, "loss_critic": 0.0, "loss_entropy": 0.0, "kl": 0.0, "lr_mean": 0.0}
    symmetry_coef = algo.get("symmetry_coef", 0.0)
    augment = algo.get("augment_symmetry", False)
    if augment:
        readout = next((m for m in actor.modules() if isinstance(m, PlannerReadout)), None)
        init_state = None if readout is None else readout.network.init_state
    mb, steps = None, 0
    for steps, idx in enumerate(batches, start=1):
        mb = flat[idx]
        both = with_mirror(mb, init_state) if augment else mb
        losses = loss_module(both)
        loss = losses["loss_objective"] + losses["loss_critic"] + losses["loss_entropy"]
        if symmetry_coef > 0:  # the loss's mean is the mini-batch's own unless the batch carries its mirror
            loss = loss + symmetry_coef * symmetry_loss(head, mb[POLICY_INPUT], *mirror,
                                                        loc=None if augment else losses["loc"])
        optim.zero_grad()
        loss.backward()
        clip_gradients(actor, critic, algo)
        with torch.no_grad():  # to the collecting policy, from the loss's own forward pass
            kl = float(gaussian_kl(both["loc"], both["scale"], losses["loc"], losses["scale"]).mean())
        if algo.adaptive_lr:
            lr = adapt_lr(lr, kl, algo)
            for g in optim.param_groups:
                g["lr"] = lr
        optim.step()
        cap_std(head, algo.noise_std_max)
        for k in ("loss_objective", "loss_critic", "loss_entropy"):
            stats[k] += float(losses[k].detach())
        stats["kl"] += kl
        stats["lr_mean"] += lr  # the lr each step used (train/lr is the last one)
    return lr, {k: v / max(steps, 1) for k, v in stats.items()}, mb


def critic_only_parameters(actor, critic) -> list:
    """The critic's parameters that are not the actor's (the planner network is shared by both)."""
    own = {id(p) for p in actor.parameters()}
    return [p for p in critic.parameters() if id(p) not in own]


@dataclass
class ImpulseCurriculum:
    """docs/paper_readings.md Sec. 6: promote (shorter interval, larger pushes) when tracking passes a threshold."""

    interval_s: float
    max_vel: float
    level: int = 0

    def update(self, mean_tracking: float, cfg) -> bool:
        if not cfg.enabled or mean_tracking < cfg.threshold:
            return False
        new_interval = max(cfg.min_interval_s, self.interval_s * cfg.interval_factor)
        new_vel = min(cfg.max_vel, self.max_vel + cfg.vel_step)
        if (new_interval, new_vel) == (self.interval_s, self.max_vel):
            return False
        self.interval_s, self.max_vel, self.level = new_interval, new_vel, self.level + 1
        return True


class GracefulStop:
    """SIGINT / SIGTERM finish the current iteration, write ``checkpoint_last.pt`` and stop.

    The first signal says so at once. A second Ctrl-C stops at once (``KeyboardInterrupt``;
    ``python -m synloco.train`` then exits with status 130 and no traceback): ``checkpoint``,
    written before the first iteration and at every checkpointed one, resumes the run.
    """

    def __init__(self, checkpoint: Path | str = "checkpoint_last.pt"):
        self.checkpoint = checkpoint
        self.requested = False
        self._old = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handle)
            except ValueError:  # not the main thread: no signal handling
                pass

    def _handle(self, signum, frame):
        if self.requested and signum == signal.SIGINT:
            self.restore()
            print(f"\nsecond Ctrl-C: stopping now; resume={self.checkpoint} continues from its iteration",
                  file=sys.stderr, flush=True)
            raise KeyboardInterrupt
        self.requested = True
        print(f"\n{signal.Signals(signum).name}: finishing this iteration, then writing {self.checkpoint} and "
              "stopping (Ctrl-C again stops at once)", file=sys.stderr, flush=True)

    def restore(self) -> None:
        for sig, handler in self._old.items():
            signal.signal(sig, handler)


def cap_std(head: GaussianHead, std_max: float | None) -> None:
    """Clamp the state-independent action std to at most ``std_max`` (``algo.noise_std_max``; None: free)."""
    if std_max is not None:
        with torch.no_grad():
            head.log_std.clamp_(max=math.log(std_max))


def _mean(x: torch.Tensor) -> float:
    return float(x.float().mean()) if x.numel() else float("nan")


def iteration_metrics(data: TensorDict, term_names) -> dict[str, float]:
    """Per-term reward means, episode stats of finished episodes, tracking errors."""
    nxt = data["next"]
    m = {f"reward/{n}": _mean(nxt[K.REWARD_TERMS, n]) for n in term_names}
    m["reward/total_per_step"] = _mean(nxt["reward"])
    done = nxt["done"][..., 0]
    m["train/episodes_done"] = int(done.sum())
    if done.any():
        m["train/episode_return"] = _mean(nxt["episode_reward"][done])
        m["train/episode_length"] = _mean(nxt["step_count"][done])
        m["train/fall_fraction"] = _mean(nxt["terminated"][..., 0][done])
    cmd, vel = nxt[K.COMMANDS], nxt[K.BASE_LIN_VEL]
    m["train/lin_vel_error"] = _mean((cmd[..., :2] - vel[..., :2]).norm(dim=-1))
    m["train/ang_vel_error"] = _mean((cmd[..., 2] - nxt[K.BASE_ANG_VEL][..., 2]).abs())
    # command response: least-squares slope of v_x on v*_x over the batch (1 = follows, 0 = ignores)
    m["train/vx_command_slope"] = command_slope(cmd[..., 0], vel[..., 0])
    m["train/physics_unstable"] = int(nxt[K.PHYSICS_UNSTABLE].sum())
    return m


def command_slope(command: torch.Tensor, response: torch.Tensor) -> float:
    """Least-squares slope of ``response`` on ``command`` (NaN when the command does not vary)."""
    c, r = command.reshape(-1).double(), response.reshape(-1).double()
    c = c - c.mean()
    var = float((c * c).sum())
    return float((c * (r - r.mean())).sum()) / var if var > 0 else float("nan")


def progress_fields(metrics: dict, frames_per_s: float) -> dict[str, str]:
    """The progress bar's fields, from one iteration's ``metrics``; ``-`` where there is no value yet.

    - ``ret``: mean return of the episodes that ended in this iteration (``train/episode_return``);
    - ``len``: their mean length in policy steps, 1000 being the full 20 s (``train/episode_length``);
    - ``track``: the linear-velocity tracking term per step, 1 for perfect tracking
      (``reward/tracking_lin_vel``);
    - ``resp``: the command response, the slope of v_x on v*_x over the batch: 1 follows the
      command, 0 ignores it (``train/vx_command_slope``);
    - ``fps``: env frames per second over the whole iteration (``time/iteration_s``).

    ``ret`` and ``len`` stay ``-`` until the first episodes end (the first 20 s of simulated time
    without a fall), ``resp`` while the command does not vary.
    """
    def fmt(key: str, digits: int) -> str:
        value = metrics.get(key)
        return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"

    return {"ret": fmt("train/episode_return", 2), "len": fmt("train/episode_length", 0),
            "track": fmt("reward/tracking_lin_vel", 2), "resp": fmt("train/vx_command_slope", 2),
            "fps": f"{frames_per_s:.0f}"}


def run_name(cfg: DictConfig) -> str:
    """``task__experiment__seed__time`` (STYLE.md point 12)."""
    return f"go1__{cfg.name}__{cfg.seed}__{time.strftime('%Y%m%d-%H%M%S')}"


def init_networks(cfg: DictConfig, loss_module, has_planner: bool) -> list[str]:
    """``cfg.init_from``'s networks into ``loss_module`` (:func:`synloco.checkpoint.warm_start`)."""
    data = read_checkpoint(cfg.init_from)
    old = OmegaConf.create(data["config"])
    old_planner = bool(old.planner.enabled)
    if old_planner != has_planner:
        raise CheckpointError(f"checkpoint {cfg.init_from!r} was trained with the planner "
                              f"{'on' if old_planner else 'off'}, this config has it {'on' if has_planner else 'off'}")
    old_h, new_h = int(old.policy.get("obs_history", 0)), int(cfg.policy.obs_history)
    if old_h and old_h != new_h:
        raise CheckpointError(f"checkpoint {cfg.init_from!r} reads {old_h} past observations "
                              f"(policy.obs_history), this config {new_h}; a warm start can add a history, not resize it")
    return warm_start(data, loss_module, input_layout(policy_config(old.policy), old_planner),
                      input_layout(policy_config(cfg.policy), has_planner), cfg.init_from)


# ---------------------------------------------------------------------------
# the training loop
# ---------------------------------------------------------------------------
def set_pushes(task, cfg: DictConfig, curriculum: ImpulseCurriculum, resumed: bool = False) -> None:
    """Puts the pushes in force: the curriculum's when it is on, else the config's.

    A checkpoint's env state carries the push interval and size it was saved
    with; a resumed run (with new overrides, e.g. ``env.task.push_interval_s=...`` on the
    command line) must train with the ones it asks for, so they are set after
    the state is loaded. A change is printed.
    """
    if cfg.curriculum.enabled:
        interval_s, max_vel = curriculum.interval_s, curriculum.max_vel
    else:
        interval_s, max_vel = float(cfg.env.task.push_interval_s), float(cfg.env.task.push_max_vel)
    before = (task.push_steps * task.dt, task.push_max_vel)
    task.set_push(interval_s, max_vel)
    after = (task.push_steps * task.dt, task.push_max_vel)
    if resumed and not all(math.isclose(a, b) for a, b in zip(before, after)):
        print(f"pushes: every {after[0]:g} s up to {after[1]:g} m/s "
              f"(the checkpoint's env trained with every {before[0]:g} s up to {before[1]:g} m/s)")


def train(cfg: DictConfig) -> dict:
    """Train one residual policy for ``cfg.algo.iterations`` iterations; returns a summary."""
    validate(cfg)
    if cfg.algo.get("precision") == "auto":  # the run's config.yaml and checkpoints record what it computed in
        cfg.algo.precision = resolve_precision("auto")
        print(f"algo.precision=auto: the networks' hidden layers compute in {cfg.algo.precision}")
    recipe = Recipe.from_config(cfg)  # every phase checked before anything is built
    torch.set_num_threads(cfg.torch_threads)
    torch.manual_seed(cfg.seed)
    algo = cfg.algo
    run_dir = Path(cfg.run_dir or _hydra_run_dir() or f"runs/{run_name(cfg)}")
    claim_run_dir(run_dir, cfg.resume)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    ckpt = load_checkpoint(cfg.resume, cfg) if cfg.resume else None

    planner = make_planner(cfg)
    env = make_env(cfg, planner, extra_terms=recipe.reward_terms)
    policy, actor, critic = make_actor_critic(env, policy_config(cfg.policy), planner)
    for net in (actor, critic):  # the collector's policy holds the same actor
        set_precision(net, algo.get("precision", "float32"))
    loss_module = make_loss(actor, critic, algo)
    gae = make_gae(critic, algo)
    optim = torch.optim.Adam(loss_module.parameters(), lr=algo.lr)
    lr = algo.lr
    curriculum = ImpulseCurriculum(cfg.curriculum.start_interval_s, cfg.curriculum.start_max_vel)
    start_iter, frames = 0, 0
    if ckpt is not None:
        load_networks(ckpt, loss_module, cfg.resume)
        optim.load_state_dict(ckpt["optimizer"])
        lr, start_iter, frames = ckpt["lr"], ckpt["iteration"], ckpt["frames"]
        curriculum = ImpulseCurriculum(**ckpt["curriculum"])
    elif cfg.init_from:
        padded = init_networks(cfg, loss_module, planner is not None)
        print(f"networks from {cfg.init_from}" + (f"; zero weights for the new inputs of {padded}" if padded else ""))
    head = next(m for m in actor.modules() if isinstance(m, GaussianHead))
    cap_std(head, algo.noise_std_max)  # before the first collection (a resumed run may start above the cap)
    mirror_in = input_mirror(input_layout(policy_config(cfg.policy), planner is not None)["actor"],
                             obs_history=int(cfg.policy.obs_history))
    mirror_act = action_mirror(env.action_spec.shape[-1])

    frames_per_batch = algo.num_envs * algo.steps_per_env
    remaining = algo.iterations - start_iter
    if remaining <= 0:
        raise CheckpointError(f"checkpoint {cfg.resume} is at iteration {start_iter}; "
                              f"algo.iterations={algo.iterations} leaves nothing to train: algo.iterations is "
                              f"the total to reach, counted from iteration 0, so set it above {start_iter}, "
                              f"e.g. algo.iterations={start_iter + 1000} for 1000 more")
    rows = logged_rows(Path(cfg.resume).parent / METRICS, start_iter) if ckpt else None  # the checkpoint's run
    for note in recipe.start(ckpt.get("recipe") if ckpt else None, start_iter, rows):  # the phases in force next
        print(note)
    running = Running(env, loss_module, head, planner, curriculum)
    recipe.put_in_force(running)  # before the first reset; a resumed run trains with its phase's values
    algo = recipe.config.algo  # the PPO settings in force (a phase may cap the noise)
    collector = Collector(env, policy, frames_per_batch=frames_per_batch,
                          total_frames=remaining * frames_per_batch, split_trajs=False)
    if ckpt is not None:  # continue the interrupted trajectories exactly
        env.base_env.set_sim_state(ckpt["env_state"])
        collector._carrier.update(TensorDict(ckpt["carrier"], batch_size=env.batch_size))
        torch.set_rng_state(ckpt["torch_rng"])
    set_pushes(env.base_env.task, recipe.config, curriculum, resumed=ckpt is not None)
    for note in start_run_files(run_dir, start_iter):
        print(note)

    term_names = next(t for t in env.transform if isinstance(t, RewardComposer)).terms
    logger = _make_logger(cfg, run_dir)
    history: list[dict] = []
    progress = _progress(cfg, start_iter, algo.iterations)
    minibatch = frames_per_batch // algo.num_minibatches
    stop = GracefulStop(run_dir / "checkpoint_last.pt")
    if not resumes_last(cfg.resume, run_dir):  # so that a run stopped at any moment leaves a checkpoint to resume
        save_checkpoint(run_dir / "checkpoint_last.pt", recipe.config, env, loss_module, optim, lr, start_iter,
                        frames, curriculum, collector, recipe)
    torch.set_num_threads(1)  # collection: the actor's small batches leave both cores to MuJoCo's threads
    t_last = time.perf_counter()
    for it, data in enumerate(collector, start=start_iter + 1):
        t_collect = time.perf_counter() - t_last
        torch.set_num_threads(cfg.torch_threads)  # advantage and update: large batches
        # ---- advantage ------------------------------------------------------
        with torch.no_grad():
            gae(data)
            if algo.advantage_norm == "batch":
                normalize_advantage(data)
        flat = data.exclude("next").reshape(-1)  # the loss reads no "next" entry: mini-batches leave them out
        # ---- PPO update -----------------------------------------------------
        t0 = time.perf_counter()
        batches = minibatches(frames_per_batch, minibatch, algo.epochs, algo.get("minibatch_order", "reshuffle"))
        lr, stats, mb = ppo_update(flat, batches, loss_module, optim, actor, critic, lr, algo, (mirror_in, mirror_act))
        with torch.no_grad():  # how far from left-right symmetric the updated actor is, on the last mini-batch
            asymmetry = float(symmetry_loss(head, mb[POLICY_INPUT], mirror_in, mirror_act))
        t_update = time.perf_counter() - t0
        check_update(stats, loss_module, it)  # before anything of a diverged update is logged or saved
        collector.update_policy_weights_()
        frames += frames_per_batch
        # ---- curriculum, logging, checkpoint --------------------------------
        metrics = iteration_metrics(data, term_names)
        if curriculum.update(metrics.get("reward/tracking_lin_vel", 0.0), recipe.config.curriculum):
            env.base_env.task.set_push(curriculum.interval_s, curriculum.max_vel)
        metrics.update({f"train/{k}": v for k, v in stats.items()})
        metrics.update({
            "train/lr": lr, "train/action_std": float(head.log_std.detach().exp().mean()), "train/asymmetry": asymmetry,
            "train/curriculum_level": curriculum.level,  # the pushes in force (the curriculum's when it is on)
            "train/push_interval_s": env.base_env.task.push_steps * env.base_env.task.dt,
            "train/push_max_vel": env.base_env.task.push_max_vel, "time/collect_fps": frames_per_batch / t_collect,
            "time/update_fps": frames_per_batch * algo.epochs / t_update,
            "time/iteration_s": time.perf_counter() - t_last,  # wall: collection, advantage, update, metrics
            "train/frames": frames, "train/iteration": it})
        metrics.update(recipe.metrics())  # train/phase and the recipe's values in force in this iteration
        notes = recipe.step(it, metrics, running)  # the phases due next, put in force on the running objects
        if notes:
            algo = recipe.config.algo
            for note in notes:
                progress.write(note)
        history.append(metrics)
        if it % cfg.logger.log_every == 0:
            logger.log_metrics(metrics, step=frames)
        _write_jsonl(run_dir / "metrics.jsonl", metrics)
        progress.set_postfix(progress_fields(metrics, frames_per_batch / metrics["time/iteration_s"]))
        progress.update(1)
        periodic = cfg.checkpoint_every and it % cfg.checkpoint_every == 0
        if periodic or it == algo.iterations or stop.requested:
            if periodic:
                save_checkpoint(run_dir / f"checkpoint_{it:06d}.pt", recipe.config, env, loss_module, optim, lr,
                                it, frames, curriculum, collector, recipe)
            save_checkpoint(run_dir / "checkpoint_last.pt", recipe.config, env, loss_module, optim, lr, it,
                            frames, curriculum, collector, recipe)
        if stop.requested:
            progress.write(f"stopped at iteration {it}; resume={run_dir / 'checkpoint_last.pt'} continues exactly")
            break
        torch.set_num_threads(1)
        t_last = time.perf_counter()
    torch.set_num_threads(cfg.torch_threads)
    stop.restore()
    progress.close()
    collector.shutdown()
    logger_finish(logger)
    return {"run_dir": str(run_dir), "history": history, "frames": frames,
            "checkpoint": str(run_dir / "checkpoint_last.pt")}


# ---------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------
def _hydra_run_dir() -> str | None:
    """Hydra's job folder in a multirun sweep (``hydra.sweep.subdir`` under ``multirun/<time>/``), else None.

    A single run's folder is ``run_dir`` or ``runs/<run name>``; Hydra's own run folder is the
    working directory (``conf/config.yaml``), so Hydra leaves nothing of its own beside it.
    """
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    if not HydraConfig.initialized():
        return None
    hydra_cfg = HydraConfig.get()
    return hydra_cfg.runtime.output_dir if hydra_cfg.mode == RunMode.MULTIRUN else None


def _progress(cfg, start, total):
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=start, disable=not cfg.logger.progress, desc=f"train {cfg.name}",
                unit="it", dynamic_ncols=True)


def _make_logger(cfg, run_dir: Path):
    from torchrl.record.loggers import WandbLogger

    os.environ.setdefault("WANDB_SILENT", "true")
    return WandbLogger(exp_name=run_dir.name, offline=cfg.logger.mode == "offline", save_dir=str(run_dir),
                       project=cfg.logger.project, entity=cfg.logger.entity, mode=cfg.logger.mode,
                       config=OmegaConf.to_container(cfg, resolve=True), log_env_packages=False)


def logger_finish(logger) -> None:
    try:
        logger.experiment.finish()
    except AttributeError:
        pass


def _write_jsonl(path: Path, metrics: dict) -> None:
    import json

    clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in metrics.items()}
    with open(path, "a") as f:
        f.write(json.dumps(clean) + "\n")


register_configs()


def main() -> None:
    import hydra

    os.environ.setdefault("MUJOCO_GL", "disable")

    @hydra.main(config_path="../conf", config_name="config", version_base=None)
    def _main(cfg: DictConfig) -> None:
        summary = train(cfg)
        print(f"run: {summary['run_dir']}  frames: {summary['frames']}  checkpoint: {summary['checkpoint']}")

    try:
        _main()
    except KeyboardInterrupt:  # a second Ctrl-C: GracefulStop has said what resumes the run
        sys.exit(130)


if __name__ == "__main__":
    main()
