"""Shared test fixtures: headless rendering, the shared data folder."""

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "disable")

REPO = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("SYNLOCO_DATA", REPO.parent / "shared" / "data"))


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
