"""RockSample's generative step compiled for the numba POMCP kernel (:class:`~.rocksample.
RockSample`'s ``step``, draw for draw: one uniform for a check that is not sure, none else).

The step computes the dynamics from the state's bits, as the C++ references do, instead of
reading tables: ``s = (x·n + y)·2^k + bits``, the moves clip at the edges (east of the last
column exits to the terminal state), ``sample`` reads the rock at the cell, and a check of rock
``i`` reads its probability of answering "good" for the cell and the rock's bit from a small
``(n², k)`` table copied from the model's ``O`` (the same floats the Python step compares its
uniform against). Everything the step touches fits in the L1 cache, where the tabular form
(:mod:`sapomdp.solvers.tabular_compiled`) reads records from 12 545 × 13 rows on (7, 8).

``data`` is a :class:`RockSampleData`; the known state part ``x`` is unused.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sapomdp.compiled.dynamics import register_dynamics
from sapomdp.compiled.model import CompiledModel
from sapomdp.compiled.mt19937 import uniform

#: ``RockSampleData.sizes``: grid side, rocks, the terminal state
_N, _K, _TERMINAL = 0, 1, 2
#: ``RockSampleData.rewards``: exit, good sample, bad sample
_EXIT, _GOOD, _BAD = 0, 1, 2
_NORTH, _SOUTH, _EAST, _WEST, _SAMPLE = 0, 1, 2, 3, 4
_NONE, _OBS_GOOD, _OBS_BAD = 0, 1, 2


class RockSampleData(NamedTuple):
    """``sizes = [n, k, terminal state]``; ``rewards = [exit, good, bad]``; ``rock_at[cell]``
    the rock on cell ``x·n + y`` or −1; ``p_good[cell, i, g]`` the probability that checking
    rock ``i`` from the cell answers "good" when the rock's bit is ``g``."""

    sizes: NDArray[np.int64]
    rewards: NDArray[np.float64]
    rock_at: NDArray[np.int64]
    p_good: NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def _step(
    data: Any,
    x: NDArray[np.float64],
    hidden: int,
    action: int,
    x_out: NDArray[np.float64],
    scratch: NDArray[np.float64],
    rng: NDArray[np.uint32],
) -> tuple[int, int, float, bool]:
    sizes = data.sizes
    n, k, terminal = sizes[_N], sizes[_K], sizes[_TERMINAL]
    if hidden == terminal:
        return terminal, _NONE, 0.0, True
    cell, bits = hidden >> k, hidden & ((1 << k) - 1)
    col, row = cell // n, cell % n
    if action == _EAST and col == n - 1:
        return terminal, _NONE, data.rewards[_EXIT], True
    reward, obs = 0.0, _NONE
    if action == _NORTH:
        row = min(row + 1, n - 1)
    elif action == _SOUTH:
        row = max(row - 1, 0)
    elif action == _EAST:
        col += 1
    elif action == _WEST:
        col = max(col - 1, 0)
    elif action == _SAMPLE:
        rock = data.rock_at[cell]
        if rock >= 0:
            good = (bits >> rock) & 1
            reward = data.rewards[_GOOD] if good else data.rewards[_BAD]
            bits &= ~(1 << rock)
    else:
        rock = action - _SAMPLE - 1
        p = data.p_good[cell, rock, (bits >> rock) & 1]
        if p == 1.0 or p == 0.0:  # a sure reading takes no draw
            obs = _OBS_GOOD if p == 1.0 else _OBS_BAD
        else:
            obs = _OBS_GOOD if uniform(rng) < p else _OBS_BAD
    return ((col * n + row) << k) | bits, obs, reward, False


@njit(cache=True, error_model="numpy")
def _rollout_action(data: Any, x: NDArray[np.float64], hidden: int, rng: NDArray[np.uint32]) -> int:
    return 0  # never used: the model has no rollout policy (MDPRolloutModel adds one)


@njit(cache=True, error_model="numpy")
def _is_terminal(data: Any, x: NDArray[np.float64]) -> bool:
    return False  # the known part is empty; terminal roots are caught by their state


@njit(cache=True, error_model="numpy")
def _hidden_terminal(data: Any, hidden: int) -> bool:
    return hidden == data.sizes[_TERMINAL]


register_dynamics(RockSampleData, _step, _rollout_action, _is_terminal, _hidden_terminal)


def rocksample_compiled_model(
    n: int,
    rocks: Sequence[tuple[int, int]],
    observations: NDArray[np.float64],
    terminal_state: int,
    rewards: tuple[float, float, float],
    discount: float,
) -> CompiledModel:
    """RockSample(``n``, ``len(rocks)``) for the compiled POMCP kernel (random rollouts), from
    the tabular model's observation table ``observations[a, s', o]`` and its terminal state;
    ``rewards`` are (exit, good sample, bad sample)."""
    k = len(rocks)
    rock_at = np.full(n * n, -1, np.int64)
    for i, (rx, ry) in enumerate(rocks):
        rock_at[rx * n + ry] = i
    cells = np.arange(n * n)
    p_good = np.empty((n * n, k, 2))
    for i in range(k):
        check = _SAMPLE + 1 + i
        for bit in (0, 1):
            p_good[:, i, bit] = observations[check, (cells << k) | (bit << i), _OBS_GOOD]
    data = RockSampleData(
        np.array([n, k, terminal_state], np.int64),
        np.array(rewards, np.float64),
        rock_at,
        p_good,
    )
    return CompiledModel(
        f"rocksample ({n}, {k})", float(discount), _SAMPLE + 1 + k, 3, data,
        state_size=0,
    )  # fmt: skip
