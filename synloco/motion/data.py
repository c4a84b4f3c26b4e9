"""Where the third-party reference data lives (data/README.md); it is never copied into the repo.

Order: an explicit path, else the ``SYNLOCO_DATA`` environment variable, else
``../shared/data`` relative to the repository root.
"""

from __future__ import annotations

import os
from pathlib import Path

DATA_ENV_VAR = "SYNLOCO_DATA"
REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_CLIP = "motions/dog_trot.txt"  # relative to the data folder


def data_dir(path: str | Path | None = None) -> Path:
    """The data folder (it may not exist; callers check)."""
    if path is not None:
        return Path(path)
    if os.environ.get(DATA_ENV_VAR):
        return Path(os.environ[DATA_ENV_VAR])
    return REPO_ROOT.parent / "shared" / "data"


def default_clip_path(path: str | Path | None = None) -> Path:
    """The dog trot clip inside the data folder."""
    return data_dir(path) / DEFAULT_CLIP
