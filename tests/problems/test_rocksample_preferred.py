"""RockSample's preferred-action rollouts (:mod:`sapomdp.problems.rocksample_preferred`): the
policy the DESPOT library's C++ POMCP uses (``RockSamplePOMCPPrior``), kept as a summary in
the state instead of replayed from the history, and its compiled form draw for draw."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sapomdp.compiled.mt19937 import stream_state
from sapomdp.problems.rocksample import (
    EAST,
    FIRST_CHECK,
    NORTH,
    OBS_GOOD,
    SAMPLE,
    SOUTH,
    WEST,
    RockSample,
    rocksample,
)
from sapomdp.problems.rocksample_compiled import _preferred_action
from sapomdp.problems.rocksample_preferred import (
    PreferredBelief,
    PreferredRockSample,
    PreferredState,
    RockHistory,
)
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy, SearchBackend
from sapomdp.solvers.random_stream import UniformStream

_STEPS = {NORTH: (0, 1), EAST: (1, 0), SOUTH: (0, -1), WEST: (-1, 0)}


def _cpp_preference(
    model: RockSample, state: int, history: list[tuple[int, int]]
) -> tuple[list[int], list[int]]:
    """``RockSamplePOMCPPrior::ComputePreference`` transcribed: the history replayed from the
    start cell, then (preferred, legal) in the C++ order."""
    k, n = model.k, model.n
    counts, measured = [0] * k, [0] * k
    certain, sampled = [False] * k, [False] * k
    pos = model.start
    for action, obs in history:
        if action > SAMPLE:
            rock = action - FIRST_CHECK
            measured[rock] += 1
            counts[rock] += 1 if obs == OBS_GOOD else -1
            certain[rock] |= model.rocks[rock] == pos
        elif action < SAMPLE:
            dx, dy = _STEPS[action]
            nxt = (pos[0] + dx, pos[1] + dy)
            if 0 <= nxt[0] < n and 0 <= nxt[1] < n:
                pos = nxt
        elif pos in model.rocks:
            sampled[model.rocks.index(pos)] = True
    x, y = divmod(state >> k, n)
    legal = [
        a for a, ok in ((NORTH, y + 1 < n), (EAST, True), (SOUTH, y >= 1), (WEST, x >= 1)) if ok
    ]
    legal += [FIRST_CHECK + r for r in range(k) if not sampled[r]]
    here = model.rocks.index((x, y)) if (x, y) in model.rocks else -1
    if here >= 0 and not sampled[here]:
        legal.append(SAMPLE)
        if counts[here] > 0:
            return [SAMPLE], legal
    hopeful = [r for r in range(k) if not sampled[r] and counts[r] >= 0]
    if not hopeful:
        return [EAST], legal
    preferred = [
        a
        for a, wanted in (
            (NORTH, any(model.rocks[r][1] > y for r in hopeful)),
            (EAST, any(model.rocks[r][0] > x for r in hopeful)),
            (SOUTH, any(model.rocks[r][1] < y for r in hopeful)),
            (WEST, any(model.rocks[r][0] < x for r in hopeful)),
        )
        if wanted
    ]
    preferred += [
        FIRST_CHECK + r
        for r in range(k)
        if not sampled[r] and not certain[r] and abs(counts[r]) < 2 and measured[r] < 5
    ]
    return preferred, legal


@settings(max_examples=150, deadline=None)
@given(
    size=st.sampled_from([(4, 4), (7, 8)]),
    bits=st.integers(0, 255),
    actions=st.lists(st.integers(0, 12), max_size=40),
    seed=st.integers(0, 2**32 - 1),
)
def test_the_summary_gives_the_cpp_priors_actions(
    size: tuple[int, int], bits: int, actions: list[int], seed: int
) -> None:
    """After any history, the actions from the summary the state carries are the C++ prior's
    from the history replayed, and the compiled policy draws what the Python one draws."""
    model = rocksample(*size)
    preferred_model = PreferredRockSample(model)
    start = model.encode(*model.start, [bool((bits >> i) & 1) for i in range(model.k)])
    state = PreferredState(start, RockHistory.empty(model.k))
    rng = np.random.default_rng(seed)
    history: list[tuple[int, int]] = []
    for action in actions:
        action %= model.n_actions
        step = preferred_model.step(state, action, rng)
        if step.terminal:
            break
        history.append((action, step.observation))
        state = step.next_state
    preferred, sure = preferred_model.preferred_actions(state)
    assert (preferred, preferred_model.legal_actions(state)) == _cpp_preference(
        model, state.state, history
    )
    python = preferred_model.rollout_action(state, UniformStream(seed))  # type: ignore[arg-type]
    data = preferred_model.compiled_model().data
    compiled = _preferred_action(data, state.history.as_vector(), state.state, stream_state(seed))
    assert compiled == python
    assert python in (preferred or preferred_model.legal_actions(state))
    assert not sure or len(preferred) == 1


@pytest.mark.parametrize("seed", [0, 7])
def test_backends_build_the_same_tree_with_preferred_rollouts(seed: int) -> None:
    model = rocksample(7, 8)
    history = RockHistory(0b10, 0, (0, 0, 1, 0, 0, -1, 0, 0), (0, 0, 1, 0, 0, 1, 0, 0))
    belief = PreferredBelief(model.initial_belief(), history)  # mid-episode: a summary so far
    kwargs = dict(
        max_simulations=200, max_depth=60, exploration_constant=20.0,
        rollout=RolloutPolicy.MODEL, seed=seed,
    )  # fmt: skip
    python = POMCPSolver(backend=SearchBackend.PYTHON, **kwargs).solve(PreferredRockSample(model))
    numba = POMCPSolver(backend=SearchBackend.NUMBA, **kwargs).solve(PreferredRockSample(model))
    for _ in range(2):
        (a, info), (b, fast) = python.action_info(belief), numba.action_info(belief)
        assert a == b and info["visits"] == fast["visits"]
        assert info["tree_nodes"] == fast["tree_nodes"]
        np.testing.assert_allclose(info["q_values"], fast["q_values"], rtol=1e-12, atol=1e-9)
