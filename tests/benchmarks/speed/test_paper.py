from __future__ import annotations

import pytest

from sapomdp.autonomy.config import ArmKind, SAConfig
from sapomdp.benchmarks.speed.paper import PAPER, with_overrides


def test_paper_config_is_in_the_repository() -> None:
    assert PAPER.is_file()
    assert PAPER.name == "paper.toml"


def test_overrides_apply_to_the_paper_config(paper: SAConfig) -> None:
    cfg = with_overrides(paper, ["episode.backend=kinematic", "episode.seed=7"])
    assert cfg.episode.backend is ArmKind.KINEMATIC
    assert cfg.episode.seed == 7
    assert cfg.scene == paper.scene


def test_another_config_is_refused(paper: SAConfig) -> None:
    other = with_overrides(paper, ["episode.seed=7"])
    with pytest.raises(ValueError, match="paper configuration only"):
        with_overrides(other, ["episode.seed=8"])
