"""Tiny bench sizes and the paper configuration every bench measurement starts from."""

from __future__ import annotations

import pytest

from sapomdp.autonomy.config import SAConfig, load_config
from sapomdp.benchmarks.speed.paper import PAPER, with_overrides
from sapomdp.benchmarks.speed.settings import BenchSettings

#: A few hundred simulations per decision, one timed repeat, two seeds, 2 ms per decision.
TINY = BenchSettings(
    tiger_sims=300,
    tiger_sims_python=100,
    sa_sims=200,
    sa_sims_python=50,
    repeats=1,
    episodes=2,
    model_episodes=3,
    model_horizon=4,
    decision_s=0.002,
    cold_compile=False,
    toolkit_sims=100,
    tag_solve_s=0.5,
    rocksample_solve_s=0.5,
)


@pytest.fixture(scope="session")
def paper() -> SAConfig:
    """``configs/paper.toml`` as the bench reads it."""
    return load_config(PAPER)


@pytest.fixture(scope="session")
def kinematic(paper: SAConfig) -> SAConfig:
    """The paper configuration on the kinematic arm, 50 simulations per decision, no time cap
    (so an episode is reproducible)."""
    return with_overrides(
        paper,
        ["episode.backend=kinematic", "planner.budget_simulations=50", "planner.budget_seconds=0"],
    )
