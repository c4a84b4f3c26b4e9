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
figures. rsl_rl is an optional dependency: ``pip install -e '.[peer]'``.
"""

from __future__ import annotations

import time

import torch
from omegaconf import DictConfig
from tensordict import TensorDict

try:
    from rsl_rl.algorithms import PPO
    from rsl_rl.env import VecEnv
except ImportError as e:  # pragma: no cover - exercised only without the extra
    raise ImportError("synloco.peers.rsl_rl needs rsl-rl-lib: pip install -e '.[peer]'") from e

from synloco import keys as K
from synloco.config import policy_config
from synloco.modules.policy import CRITIC_INPUT, POLICY_INPUT, PolicyInput, critic_extra

#: what of each step's ``"next"`` the metrics read (synloco.train.iteration_metrics)
METRIC_KEYS = (K.REWARD_TERMS, "reward", "done", "terminated", "episode_reward", "step_count", K.COMMANDS,
               K.BASE_LIN_VEL, K.BASE_ANG_VEL, K.PHYSICS_UNSTABLE)


class RslRlGo1Env(VecEnv):
    """rsl_rl's ``VecEnv`` over a synloco env (``synloco.train.make_env``) and its planner (or None).

    Observations: ``{"policy": actor input, "critic": critic input}``, as synloco's
    actor and critic see them; ``extras["time_outs"]`` marks truncations (rsl_rl
    bootstraps them). ``self.last_next`` holds the latest step's ``"next"`` entry.
    """

    def __init__(self, env, planner, policy_cfg):
        self.env, self.planner = env, planner
        signals = policy_cfg.planner_signal if planner is not None else ()
        self.actor_input = PolicyInput(signals, policy_cfg.actor_privileged)
        self.critic_input = PolicyInput(signals, critic_extra(policy_cfg), out_key=CRITIC_INPUT,
                                        option="critic_privileged")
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
        self.episode_length_buf = self._td["step_count"].reshape(-1)
        self._obs = TensorDict({"policy": self._td[POLICY_INPUT], "critic": self._td[CRITIC_INPUT]},
                               batch_size=[self.num_envs])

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


def rsl_rl_config(cfg: DictConfig) -> dict:
    """rsl_rl's runner config with synloco's PPO settings (``cfg.algo``) and network sizes (``cfg.policy``)."""
    a, p = cfg.algo, policy_config(cfg.policy)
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


def train_rsl_rl(cfg: DictConfig, iterations: int | None = None, on_iteration=None) -> list[dict]:
    """Train with rsl_rl's PPO on ``cfg``'s env for ``iterations`` (default ``cfg.algo.iterations``).

    Returns one dict of synloco's metrics per iteration (plus ``train/lr``, the last step's, and
    ``train/lr_mean``, the mean over the iteration's steps, as synloco's loop logs them, and ``time/*``);
    ``on_iteration(metrics)`` is called after each.
    """
    from synloco.rewards import RewardComposer
    from synloco.train import iteration_metrics, make_env, make_planner

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.torch_threads)
    planner = make_planner(cfg)
    env = make_env(cfg, planner)
    vec = RslRlGo1Env(env, planner, policy_config(cfg.policy))
    run_cfg = rsl_rl_config(cfg)
    obs = vec.get_observations()
    alg = PPO.construct_algorithm(obs, vec, run_cfg, "cpu")
    alg.train_mode()
    step_lrs: list[float] = []  # the lr of every optimiser step (rsl_rl adapts it per mini-batch)
    alg.optimizer.register_step_pre_hook(lambda opt, args, kwargs: step_lrs.append(opt.param_groups[0]["lr"]))
    term_names = next(t for t in env.transform if isinstance(t, RewardComposer)).terms
    frames_per_batch = vec.num_envs * run_cfg["num_steps_per_env"]
    history = []
    for it in range(1, (iterations or cfg.algo.iterations) + 1):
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
    return history
