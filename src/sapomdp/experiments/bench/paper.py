"""The configuration every bench measurement starts from: ``configs/paper.toml``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from sapomdp.autonomy.config import SAConfig, load_config

PAPER = Path(__file__).resolve().parents[4] / "configs" / "paper.toml"


def with_overrides(config: SAConfig, overrides: Sequence[str]) -> SAConfig:
    """``config`` (read from ``configs/paper.toml``) with ``section.key=value`` overrides."""
    if config != load_config(PAPER):
        raise ValueError("the bench varies the paper configuration only")
    return load_config(PAPER, overrides)
