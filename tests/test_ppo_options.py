"""The PPO update's options (synloco.train): the adaptive lr rule, advantage normalisation, gradient clipping,
the mini-batch order."""

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tensordict import TensorDict
from torch import nn

import synloco.train as T
from conftest import TINY as SMALLEST

CONF = str(Path(__file__).resolve().parents[1] / "conf")
#: conftest's smallest run, with two epochs (the adaptive lr then sees a KL above 0) and two iterations
TINY = [o for o in SMALLEST if not o.startswith(("algo.epochs=", "algo.iterations="))] + \
    ["algo.epochs=2", "algo.iterations=2"]


def _cfg(*overrides):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        return compose("config", overrides=list(overrides))


ALGO = OmegaConf.create({"desired_kl": 0.01, "lr_min": 1e-5, "lr_max": 1e-2})


@pytest.mark.parametrize("kl, expected", [(0.0, 1e-3), (0.004, 1.5e-3), (0.01, 1e-3), (0.021, 1e-3 / 1.5)])
def test_adapt_lr_is_rsl_rls_rule(kl, expected):
    assert T.adapt_lr(1e-3, kl, ALGO) == pytest.approx(expected)  # KL 0 (no step yet) leaves lr alone


def test_adapt_lr_stays_within_its_bounds():
    assert T.adapt_lr(1e-5, 1.0, ALGO) == 1e-5 and T.adapt_lr(1e-2, 1e-4, ALGO) == 1e-2
    # bounds raised or lowered under a running lr (a recipe phase) hold at the next step, whatever the KL
    raised = OmegaConf.merge(ALGO, {"lr_min": 3e-4})
    assert T.adapt_lr(1e-4, 0.01, raised) == 3e-4 and T.adapt_lr(1e-4, 0.004, raised) == 3e-4
    lowered = OmegaConf.merge(ALGO, {"lr_max": 1e-3})
    assert T.adapt_lr(2e-3, 0.01, lowered) == 1e-3


def test_batch_advantage_normalisation_by_hand():
    data = TensorDict({"advantage": torch.tensor([[1.0], [2.0], [3.0], [6.0]])}, batch_size=[4])
    T.normalize_advantage(data)
    # mean 3, sample std sqrt((4 + 1 + 0 + 9) / 3)
    std = (14 / 3) ** 0.5
    assert torch.allclose(data["advantage"].squeeze(-1), torch.tensor([-2.0, -1.0, 0.0, 3.0]) / std, atol=1e-6)


def _grads(actor, critic, actor_grad, critic_grad):
    for p, g in ((actor.weight, actor_grad), (critic.weight, critic_grad)):
        p.grad = torch.full_like(p, g)


def test_separate_clipping_keeps_the_actors_gradient_whatever_the_critics():
    actor, critic = nn.Linear(2, 2, bias=False), nn.Linear(2, 2, bias=False)  # 4 weights each
    algo = OmegaConf.create({"max_grad_norm": 1.0, "grad_clip": "separate"})
    _grads(actor, critic, 0.1, 100.0)  # actor norm 0.2 (under the limit), critic norm 200
    T.clip_gradients(actor, critic, algo)
    assert torch.allclose(actor.weight.grad, torch.full((2, 2), 0.1))
    assert float(critic.weight.grad.norm()) == pytest.approx(1.0, rel=1e-5)
    _grads(actor, critic, 0.1, 100.0)
    T.clip_gradients(actor, critic, OmegaConf.create({"max_grad_norm": 1.0, "grad_clip": "joint"}))
    total = (0.2 ** 2 + 200.0 ** 2) ** 0.5
    assert torch.allclose(actor.weight.grad, torch.full((2, 2), 0.1 / total), rtol=1e-4)  # shrunk by the critic


def test_shared_parameters_are_clipped_once():
    shared = nn.Linear(2, 2)
    actor, critic = nn.Sequential(shared, nn.Linear(2, 1)), nn.Sequential(shared, nn.Linear(2, 1))
    assert len(T.critic_only_parameters(actor, critic)) == 2  # the critic's own weight and bias


def test_minibatch_orders_cover_the_batch_every_epoch_and_fixed_repeats_its_minibatches():
    torch.manual_seed(0)
    fixed = list(T.minibatches(10, 4, 3, "fixed"))  # 4 + 4 + 2 frames per epoch
    torch.manual_seed(0)
    reshuffled = list(T.minibatches(10, 4, 3, "reshuffle"))
    for batches in (fixed, reshuffled):
        assert [len(b) for b in batches] == [4, 4, 2] * 3
        for e in range(3):
            assert sorted(torch.cat(batches[3 * e:3 * e + 3]).tolist()) == list(range(10))
    assert all(torch.equal(fixed[i], fixed[i % 3]) for i in range(9))
    assert torch.equal(reshuffled[0], fixed[0])  # the first epoch draws the same permutation
    assert not all(torch.equal(reshuffled[i], reshuffled[i % 3]) for i in range(9))


@pytest.mark.parametrize("overrides", [
    ["algo.minibatch_order=reshuffle"],
    ["algo.advantage_norm=batch", "algo.value_clip=0.2", "algo.grad_clip=separate"],
    ["algo.advantage_norm=none"],
])
def test_options_train(overrides, tmp_path):
    hist = T.train(_cfg(*TINY, *overrides, f"run_dir={tmp_path}"))["history"]
    assert len(hist) == 2
    for key in ("train/loss_critic", "train/kl", "train/lr_mean"):
        assert torch.isfinite(torch.tensor(hist[-1][key])), key


@pytest.mark.parametrize("key, value", [("advantage_norm", "global"), ("grad_clip", "both"), ("value_clip", "0"),
                                        ("minibatch_order", "shuffled")])
def test_bad_options_are_refused_naming_the_key(key, value, tmp_path):
    with pytest.raises(ValueError, match=f"algo.{key}"):
        T.train(_cfg(*TINY, f"algo.{key}={value}", f"run_dir={tmp_path}"))


def test_a_policy_trained_with_any_loss_options_loads_and_resume_keeps_the_configs_coefficients(tmp_path,
                                                                                                  monkeypatch):
    from synloco.policy_io import load_policy

    run = tmp_path / "run"
    ckpt = T.train(_cfg(*TINY, "algo.value_clip=0.3", "algo.entropy_coef=0.01", f"run_dir={run}"))["checkpoint"]
    assert load_policy(ckpt).iteration == 2  # the evaluation's loss has no clip_value 0.3: only networks count
    cfg = _cfg(*TINY, "algo.iterations=3", "algo.entropy_coef=0.05", "algo.value_clip=null", f"resume={ckpt}",
               f"run_dir={run}")
    captured = {}
    real = T.make_loss

    def spy(actor, critic, algo):
        captured["loss"] = real(actor, critic, algo)
        return captured["loss"]

    monkeypatch.setattr(T, "make_loss", spy)  # keeps the real loss: only remembers it
    T.train(cfg)
    assert float(captured["loss"].entropy_coeff) == pytest.approx(0.05)  # not the checkpoint's 0.01
    assert captured["loss"].clip_value is None
    T.train(_cfg(*TINY, "algo.entropy_coef=0.02", f"init_from={ckpt}", f"run_dir={tmp_path / 'warm'}"))
    assert float(captured["loss"].entropy_coeff) == pytest.approx(0.02)  # a warm start: the same


# ---- algo.precision: the hidden layers in bfloat16 ---------------------------------------------
def _pair():
    from torchrl.modules import MLP as TorchRLMLP

    from synloco.modules.policy import MLP
    torch.manual_seed(0)
    ours, theirs = MLP(out_features=3, num_cells=[64, 32], activation_class=nn.ELU), \
        TorchRLMLP(out_features=3, num_cells=[64, 32], activation_class=nn.ELU)
    x = torch.randn(256, 10)
    ours(x), theirs(x)  # materialise the lazy first layers
    theirs.load_state_dict(ours.state_dict())  # the same parameter names: checkpoints do not depend on precision
    return ours, theirs, x


def test_float32_mlp_is_torchrls_bit_for_bit_and_bfloat16_stays_close_in_float32_output():
    from synloco.modules.policy import set_precision
    ours, theirs, x = _pair()
    assert torch.equal(ours(x), theirs(x))
    set_precision(ours, "bfloat16")
    y = ours(x)
    assert y.dtype == torch.float32  # the output layer computes in float32
    assert not torch.equal(y, theirs(x))  # the hidden layers did run in bfloat16
    err = (y - theirs(x)).abs().max() / theirs(x).abs().max()
    assert err < 3e-2  # bfloat16 keeps 8 bits of mantissa: about 0.4 % per rounding
    y.sum().backward()
    assert all(p.grad is not None and p.grad.dtype == torch.float32 for p in ours.parameters())
    set_precision(ours, "float32")
    assert torch.equal(ours(x), theirs(x))
    with pytest.raises(ValueError, match="float16.*valid choices"):
        set_precision(ours, "float16")


def test_bfloat16_training_is_deterministic_under_a_seed_and_refuses_unknown_precisions(tmp_path):
    runs = [T.train(_cfg(*TINY, "algo.precision=bfloat16", f"run_dir={tmp_path / str(i)}"))["history"]
            for i in range(2)]
    keys = ("train/loss_objective", "train/loss_critic", "train/kl", "reward/total_per_step")
    assert [[h[k] for k in keys] for h in runs[0]] == [[h[k] for k in keys] for h in runs[1]]
    f32 = T.train(_cfg(*TINY, "algo.precision=float32", f"run_dir={tmp_path / 'f32'}"))["history"]
    assert f32[-1]["train/loss_critic"] != runs[0][-1]["train/loss_critic"]  # the update did compute in bfloat16
    with pytest.raises(ValueError, match="algo.precision"):
        T.train(_cfg(*TINY, "algo.precision=half", f"run_dir={tmp_path / 'bad'}"))


def test_auto_precision_follows_the_cpu_and_the_run_records_what_it_used(tmp_path):
    from synloco.modules.policy import native_bfloat16, resolve_precision
    assert resolve_precision("auto") == ("bfloat16" if native_bfloat16() else "float32")
    assert resolve_precision("float32") == "float32" and resolve_precision("bfloat16") == "bfloat16"
    T.train(_cfg(*TINY, "algo.iterations=1", "algo.precision=auto", f"run_dir={tmp_path}"))
    written = OmegaConf.load(tmp_path / "config.yaml").algo.precision
    assert written == resolve_precision("auto")  # not "auto": a resume elsewhere computes as this run did
