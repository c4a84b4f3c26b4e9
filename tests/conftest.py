"""Shared test fixtures: headless rendering, the shared data folder."""

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "disable")

REPO = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("SYNLOCO_DATA", REPO.parent / "shared" / "data"))


@pytest.fixture(autouse=True)
def _outputs_in_a_temporary_folder(tmp_path, monkeypatch):
    """Every test runs in its own temporary folder, so a run, evaluation or render that names no output
    folder writes its ``runs/`` or ``outputs/`` there and leaves nothing in the repository."""
    monkeypatch.chdir(tmp_path)


@pytest.fixture(scope="session")
def data_dir() -> Path:
    """``../shared/data`` (or ``$SYNLOCO_DATA``); tests that need it skip without it."""
    if not DATA.is_dir():
        pytest.skip(f"shared data folder {DATA} not found (set SYNLOCO_DATA)")
    return DATA


@pytest.fixture(scope="session")
def menagerie_go1(data_dir):
    path = data_dir / "unitree_go1" / "go1.xml"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    return path


#: the smallest real training run: 8 robots x 8 steps, one epoch of two mini-batches
TINY = ["algo.num_envs=8", "algo.steps_per_env=8", "algo.num_minibatches=2", "algo.epochs=1",
        "algo.iterations=1", "logger.mode=disabled", "logger.progress=false", "torch_threads=1",
        "env.nthread=1", "checkpoint_every=0"]

#: a run whose networks also read the 3 observations before the current one, with the mirror loss and batch
HISTORY = ("policy.obs_history=3", "algo.symmetry_coef=1.0", "algo.augment_symmetry=true")


@pytest.fixture(scope="session")
def tiny_policy(tmp_path_factory):
    """``tiny_policy(experiment, *overrides)``: the checkpoint of a one-iteration run of the real trainer (cached)."""
    from hydra import compose, initialize_config_dir

    import synloco.train as T

    cache = {}

    def get(experiment: str = "synloco", *overrides: str) -> str:
        key = (experiment, *overrides)
        if key not in cache:
            run = tmp_path_factory.mktemp(f"policy_{experiment}")
            with initialize_config_dir(config_dir=str(REPO / "conf"), version_base=None):
                cfg = compose("config", overrides=[f"+experiment={experiment}", *TINY, *overrides, f"run_dir={run}"])
            cache[key] = T.train(cfg)["checkpoint"]
        return cache[key]

    return get
