"""The configuration every bench measurement starts from: ``configs/paper.toml``."""

from __future__ import annotations

from collections.abc import Sequence

from sapomdp.autonomy.config import SAConfig, load_config
from sapomdp.resources import paper_config

PAPER = paper_config()


def with_overrides(config: SAConfig, overrides: Sequence[str]) -> SAConfig:
    """``config`` (read from ``configs/paper.toml``) with ``section.key=value`` overrides."""
    if config != load_config(PAPER):
        raise ValueError("the bench varies the paper configuration only")
    return load_config(PAPER, overrides)
