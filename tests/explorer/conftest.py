"""A recorded demo run on the kinematic arm, shared by the explorer's tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from sapomdp.assembly import run_config
from sapomdp.config import load


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The paper's scenario (switching operator, POMCP) on the kinematic arm, recorded."""
    out = tmp_path_factory.mktemp("explorer") / "demo"
    run_config(load(None, ['episode.backend="kinematic"']), out)
    return out
