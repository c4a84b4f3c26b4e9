"""rsl_rl's PPO (the PPO of legged_gym, whose hyper-parameters SYNLOCO Sec. IV uses) on synloco's Go1 env.

``RslRlGo1Env`` is rsl_rl's ``VecEnv`` over the same ``TransformedEnv`` that
``python -m synloco.train`` trains on: the same robots, reward transforms,
planner (stepped here, in front of rsl_rl's actor, as it is in synloco's policy
graph) and network inputs (``synloco.modules.policy.PolicyInput``). Only the
learner differs, so a comparison of the two loops on equal frames measures the
PPO implementations and nothing else.

``rsl_rl_config`` maps a synloco training config to rsl_rl's runner dict, and
``train_rsl_rl`` runs rsl_rl's own collection / ``compute_returns`` / ``update``
cycle (the body of ``OnPolicyRunner.learn``) and returns synloco's per-iteration
metrics (:func:`synloco.train.iteration_metrics`) so both loops log the same
figures. Given a checkpoint path it writes there everything an exact resume needs
(rsl_rl's networks and optimiser, the learning rate, torch's RNG, every robot's
physics and task state, the rows so far), and SIGINT / SIGTERM stop it after the
iteration in progress, as they stop ``python -m synloco.train``.
rsl_rl is an optional dependency: ``pip install -e '.[peer]'``.
"""

from __future__ import annotations

import time
from pathlib import Path

import torch
from omegaconf import DictConfig
from tensordict import TensorDict

try:
    from rsl_rl.algorithms import PPO
    from rsl_rl.env import VecEnv
except ImportError as e:  # pragma: no cover - exercised only without the extra
    raise ImportError("synloco.peers.rsl_rl needs rsl-rl-lib: pip install -e '.[peer]'") from e

from synloco import keys as K
from synloco.checkpoint import CheckpointError, pack_env_state, read_checkpoint, save_atomically, unpack_env_state
from synloco.config import policy_config
from synloco.modules.policy import CRITIC_INPUT, POLICY_INPUT, PolicyInput, critic_extra

#: what of each step's ``"next"`` the metrics read (synloco.train.iteration_metrics)
METRIC_KEYS = (K.REWARD_TERMS, "reward", "done", "terminated", "episode_reward", "step_count", K.COMMANDS,
               K.BASE_LIN_VEL, K.BASE_ANG_VEL, K.PHYSICS_UNSTABLE)
FORMAT = "synloco.peers.rsl_rl/1"  # a checkpoint of train_rsl_rl (not one python -m synloco.train resumes)


class RslRlGo1Env(VecEnv):
    """rsl_rl's ``VecEnv`` over a synloco env (``synloco.train.make_env``) and its planner (or None).

    Observations: ``{"policy": actor input, "critic": critic input}``, as synloco's
    actor and critic see them; ``extras["time_outs"]`` marks truncations (rsl_rl
    bootstraps them). ``self.last_next`` holds the latest step's ``"next"`` entry.
    """

    def __init__(self, env, planner, policy_cfg):
        self.env, self.planner = env, planner
        signals = policy_cfg.planner_signal if planner is not None else ()
        history = policy_cfg.obs_history > 0
        self.actor_input = PolicyInput(signals, policy_cfg.actor_privileged, history=history)
        self.critic_input = PolicyInput(signals, critic_extra(policy_cfg), out_key=CRITIC_INPUT,
                                        option="critic_privileged", history=history)
        self.num_envs = int(env.batch_size[0])
        self.num_actions = int(env.action_spec.shape[-1])
        self.max_episode_length = int(env.base_env.task.max_steps)
        self.device = torch.device("cpu")
        self.cfg = {}
        self.last_next = None
        self._td = env.reset()
        self._observe()

    def _observe(self) -> None:
        with torch.inference_mode():
            if self.planner is not None:
                self.planner(self._td)  # q_cpg for this step, ("next", cpg_state) for the env to carry
            self.actor_input(self._td)
            self.critic_input(self._td)
        self._pack()

    def _pack(self) -> None:
        self.episode_length_buf = self._td["step_count"].reshape(-1)
        self._obs = TensorDict({"policy": self._td[POLICY_INPUT], "critic": self._td[CRITIC_INPUT]},
                               batch_size=[self.num_envs])

    def carrier(self) -> dict:
        """What the next step starts from (the current observations and planner state), for a checkpoint."""
        return self._td.to_dict()

    def load_carrier(self, carrier: dict) -> None:
        """Continue from :meth:`carrier`'s output (with the base env's ``set_sim_state`` of the same moment)."""
        self._td = TensorDict(carrier, batch_size=[self.num_envs])
        self._pack()

    def get_observations(self) -> TensorDict:
        return self._obs

    def step(self, actions: torch.Tensor):
        self._td.set("action", actions)
        out, self._td = self.env.step_and_maybe_reset(self._td)
        nxt = out["next"]
        self.last_next = nxt.select(*METRIC_KEYS)
        self._observe()
        done = nxt["done"].reshape(-1)
        time_outs = done & ~nxt["terminated"].reshape(-1)
        return self._obs, nxt["reward"].reshape(-1), done, {"time_outs": time_outs}


#: synloco's PPO options that rsl_rl's loop has no counterpart for -> the value that turns each off
NOT_IN_RSL_RL = {"noise_std_max": None, "symmetry_coef": 0.0, "augment_symmetry": False}


def rsl_rl_config(cfg: DictConfig) -> dict:
    """rsl_rl's runner config with synloco's PPO settings (``cfg.algo``) and network sizes (``cfg.policy``).

    Refuses an option of synloco's loop that rsl_rl's would silently leave out (:data:`NOT_IN_RSL_RL`).
    """
    a, p = cfg.algo, policy_config(cfg.policy)
    for key, off in NOT_IN_RSL_RL.items():
        if a.get(key, off) != off:
            raise ValueError(f"algo.{key}={a.get(key)!r} has no counterpart in rsl_rl's loop, so only synloco's "
                             f"would train with it; set it to {off!r} to compare the two loops")
    if cfg.planner.get("phase_rate", 0.0):
        raise ValueError(f"planner.phase_rate={cfg.planner.phase_rate} needs the planner to read the policy's "
                         "action, which this wrapper's planner does not; set it to 0 to compare the two loops")
    model = {"class_name": "MLPModel", "activation": p.activation, "obs_normalization": False}
    return {
        "num_steps_per_env": int(a.steps_per_env),
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "multi_gpu": None,
        "algorithm": {
            "class_name": "PPO", "num_learning_epochs": int(a.epochs), "num_mini_batches": int(a.num_minibatches),
            "clip_param": float(a.clip_epsilon), "gamma": float(a.gamma), "lam": float(a.lmbda),
            "value_loss_coef": float(a.value_coef), "entropy_coef": float(a.entropy_coef),
            "learning_rate": float(a.lr), "max_grad_norm": float(a.max_grad_norm),
            "use_clipped_value_loss": True, "schedule": "adaptive" if a.adaptive_lr else "fixed",
            "desired_kl": float(a.desired_kl)},
        "actor": {**model, "hidden_dims": list(p.actor_hidden),
                  "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": float(p.init_noise_std)}},
        "critic": {**model, "hidden_dims": list(p.critic_hidden)},
    }


def save_state(path, cfg: DictConfig, alg, vec: RslRlGo1Env, history: list[dict]) -> Path:
    """Write ``train_rsl_rl``'s state after ``len(history)`` iterations, atomically."""
    return save_atomically({
        "format": FORMAT, "experiment": str(cfg.name), "seed": int(cfg.seed), "num_envs": vec.num_envs,
        "iteration": len(history), "history": history, "algorithm": alg.save(),
        "learning_rate": float(alg.learning_rate), "torch_rng": torch.get_rng_state(),
        "env_state": pack_env_state(vec.env.base_env), "carrier": vec.carrier()}, path)


def load_state(path, cfg: DictConfig) -> dict:
    """Read a :func:`save_state` file and check it fits ``cfg`` (experiment, seed, robots), or say what differs."""
    data = read_checkpoint(path, FORMAT, "a checkpoint of synloco.peers.rsl_rl.train_rsl_rl")
    for key, want in (("experiment", str(cfg.name)), ("seed", int(cfg.seed)), ("num_envs", int(cfg.algo.num_envs))):
        if data[key] != want:
            raise CheckpointError(f"rsl_rl checkpoint {str(path)!r} has {key} {data[key]!r}; the config asks for "
                                  f"{want!r}")
    data["env_state"] = unpack_env_state(data["env_state"])
    return data


def train_rsl_rl(cfg: DictConfig, iterations: int | None = None, on_iteration=None, checkpoint=None,
                 checkpoint_every: int = 0, resume=None) -> list[dict]:
    """Train with rsl_rl's PPO on ``cfg``'s env up to iteration ``iterations`` (default ``cfg.algo.iterations``).

    Returns one dict of synloco's metrics per iteration (plus ``train/lr``, the last step's, and
    ``train/lr_mean``, the mean over the iteration's steps, as synloco's loop logs them, and ``time/*``);
    ``on_iteration(metrics)`` is called after each. With ``checkpoint`` (a path) the state goes there
    every ``checkpoint_every`` iterations (0: never), after the last one, and when SIGINT / SIGTERM
    stop the run after the iteration in progress (it then returns fewer rows). ``resume``: such a
    file, whose rows come first; the run continues as if it had never stopped.
    """
    from synloco.rewards import RewardComposer
    from synloco.train import GracefulStop, iteration_metrics, make_env, make_planner

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.torch_threads)
    saved = load_state(resume, cfg) if resume is not None else None  # before the env: a bad file costs nothing
    planner = make_planner(cfg)
    env = make_env(cfg, planner)
    vec = RslRlGo1Env(env, planner, policy_config(cfg.policy))
    run_cfg = rsl_rl_config(cfg)
    obs = vec.get_observations()
    alg = PPO.construct_algorithm(obs, vec, run_cfg, "cpu")
    alg.train_mode()
    history = []
    if saved is not None:
        alg.load(saved["algorithm"], None, strict=True)
        alg.learning_rate = saved["learning_rate"]
        env.base_env.set_sim_state(saved["env_state"])
        vec.load_carrier(saved["carrier"])
        obs = vec.get_observations()
        torch.set_rng_state(saved["torch_rng"])
        history = list(saved["history"])
    step_lrs: list[float] = []  # the lr of every optimiser step (rsl_rl adapts it per mini-batch)
    alg.optimizer.register_step_pre_hook(lambda opt, args, kwargs: step_lrs.append(opt.param_groups[0]["lr"]))
    term_names = next(t for t in env.transform if isinstance(t, RewardComposer)).terms
    frames_per_batch = vec.num_envs * run_cfg["num_steps_per_env"]
    last = iterations or cfg.algo.iterations
    stop = GracefulStop(checkpoint) if checkpoint is not None else None
    try:
        for it in range(len(history) + 1, last + 1):
            t0 = time.perf_counter()
            steps = []
            with torch.inference_mode():
                for _ in range(run_cfg["num_steps_per_env"]):
                    actions = alg.act(obs)
                    obs, rewards, dones, extras = vec.step(actions)
                    alg.process_env_step(obs, rewards, dones, extras)
                    steps.append(vec.last_next)
                alg.compute_returns(obs)
            t1 = time.perf_counter()
            losses = alg.update()
            t2 = time.perf_counter()
            metrics = iteration_metrics(TensorDict({"next": torch.stack(steps, dim=1)}, batch_size=[vec.num_envs]),
                                        term_names)
            metrics.update({"train/lr": alg.learning_rate, "train/lr_mean": sum(step_lrs) / len(step_lrs),
                            "train/loss_critic": losses["value"],
                            "train/loss_objective": losses["surrogate"],
                            "train/action_std": float(alg.get_policy().output_std.detach().mean()),
                            "train/frames": it * frames_per_batch, "train/iteration": it,
                            "time/iteration_s": t2 - t0, "time/collect_fps": frames_per_batch / (t1 - t0)})
            history.append(metrics)
            step_lrs.clear()
            if on_iteration is not None:
                on_iteration(metrics)
            if checkpoint is not None and (stop.requested or it == last
                                           or (checkpoint_every and it % checkpoint_every == 0)):
                save_state(checkpoint, cfg, alg, vec, history)
            if stop is not None and stop.requested:
                break
    finally:
        if stop is not None:
            stop.restore()
    return history
