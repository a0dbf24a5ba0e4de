"""Where the repository's data lives (configs, robot description, runs)."""

from __future__ import annotations

import os
from pathlib import Path


def repo_root() -> Path:
    """The MIRA checkout: `MIRA_HOME` when set (e.g. an installed image), else this source tree."""
    override = os.environ.get("MIRA_HOME")
    return Path(override).resolve() if override else Path(__file__).resolve().parents[1]


def configs_dir() -> Path:
    return repo_root() / "configs"


def robots_dir() -> Path:
    return repo_root() / "robots"
