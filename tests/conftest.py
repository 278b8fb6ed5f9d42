"""The suite's Hypothesis profile, and shared strategies: small random valid tabular POMDPs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from sapomdp.assembly import build
from sapomdp.autonomy.config import load_config
from sapomdp.autonomy.loop import SharedControlLoop
from sapomdp.core.tabular import TabularPOMDP

#: No wall-clock limits: on a loaded machine (2 cores shared with other work) an example or its
#: generation may take seconds, which says nothing about the property under test. The examples
#: themselves are unchanged (derandomisation stays Hypothesis's default).
settings.register_profile(
    "sapomdp",
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("sapomdp")


def random_model(seed: int, n_s: int, n_a: int, n_o: int, sparse: bool = True) -> TabularPOMDP:
    """A random model whose rows have some exact zeros (so supports differ)."""
    rng = np.random.default_rng(seed)

    def rows(shape: tuple[int, ...]) -> np.ndarray:
        x = rng.random(shape)
        if sparse:
            x = np.where(rng.random(shape) < 0.3, 0.0, x)
            x[..., 0] += 1e-3  # keep every row non-empty
        return x / x.sum(axis=-1, keepdims=True)

    return TabularPOMDP.from_arrays(
        rows((n_a, n_s, n_s)),
        rows((n_a, n_s, n_o)),
        rng.normal(size=(n_a, n_s)).round(3),
        float(rng.uniform(0.5, 0.95)),
        rows((n_s,)),
    )


models = st.builds(
    random_model,
    seed=st.integers(0, 2**32 - 1),
    n_s=st.integers(1, 5),
    n_a=st.integers(1, 3),
    n_o=st.integers(1, 3),
)

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def paper_config_path() -> Path:
    return REPO / "configs" / "paper.toml"


def kinematic_loop(*overrides: str) -> SharedControlLoop:
    """The shared-control loop of the default config on the kinematic arm, with ``--set``
    style ``overrides``."""
    config = load_config(None, ['episode.backend="kinematic"', *overrides])
    return build(config).loop()
