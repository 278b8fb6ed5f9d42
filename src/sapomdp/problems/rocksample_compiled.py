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


@njit(cache=True, error_model="numpy", inline="always")
def _rock_step(
    data: Any, hidden: int, action: int, rng: NDArray[np.uint32]
) -> tuple[int, int, float, bool]:
    """RockSample's step from state ``hidden``: ``(next state, observation, reward,
    terminal)``; ``data`` is a :class:`RockSampleData` or a :class:`PreferredRockSampleData`."""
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


@njit(cache=True, error_model="numpy", inline="always")
def _step(
    data: Any,
    x: NDArray[np.float64],
    hidden: int,
    action: int,
    x_out: NDArray[np.float64],
    scratch: NDArray[np.float64],
    rng: NDArray[np.uint32],
) -> tuple[int, int, float, bool]:
    return _rock_step(data, hidden, action, rng)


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


def rocksample_data(
    n: int,
    rocks: Sequence[tuple[int, int]],
    observations: NDArray[np.float64],
    terminal_state: int,
    rewards: tuple[float, float, float],
) -> RockSampleData:
    """RockSample(``n``, ``len(rocks)``)'s arrays from the tabular model's observation table
    ``observations[a, s', o]`` and its terminal state; ``rewards`` are (exit, good sample,
    bad sample)."""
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
    return RockSampleData(
        np.array([n, k, terminal_state], np.int64),
        np.array(rewards, np.float64),
        rock_at,
        p_good,
    )


def rocksample_compiled_model(
    n: int,
    rocks: Sequence[tuple[int, int]],
    observations: NDArray[np.float64],
    terminal_state: int,
    rewards: tuple[float, float, float],
    discount: float,
) -> CompiledModel:
    """RockSample(``n``, ``len(rocks)``) for the compiled POMCP kernel (random rollouts), from
    :func:`rocksample_data`'s arguments and the discount."""
    data = rocksample_data(n, rocks, observations, terminal_state, rewards)
    return CompiledModel(
        f"rocksample ({n}, {len(rocks)})", float(discount), _SAMPLE + 1 + len(rocks), 3, data,
        state_size=0,
    )  # fmt: skip


# --- preferred-action rollouts ---------------------------------------------------------------

#: The known part ``x`` of :class:`PreferredRockSampleData`'s states, what the preferred-action
#: policy keeps of the history since the search's root: the sampled rocks' and the rocks
#: checked from their own cell's bit masks, then per rock the sum of its check results
#: (+1 good, −1 bad), then the number of its checks.
MEMORY_SAMPLED, MEMORY_CERTAIN, MEMORY_COUNTS = 0, 1, 2


def memory_size(k: int) -> int:
    """Floats of the known state part for ``k`` rocks: two masks, then ``k`` sums and ``k``
    counts."""
    return MEMORY_COUNTS + 2 * k


class PreferredRockSampleData(NamedTuple):
    """:class:`RockSampleData`'s arrays and ``rock_xy[i] = (x, y)`` of rock ``i``: RockSample
    whose known state part is the history summary (:data:`MEMORY_SAMPLED` …) and whose rollout
    action is Silver & Veness's preferred action
    (:class:`~sapomdp.problems.rocksample_preferred.PreferredRockSample`)."""

    sizes: NDArray[np.int64]
    rewards: NDArray[np.float64]
    rock_at: NDArray[np.int64]
    p_good: NDArray[np.float64]
    rock_xy: NDArray[np.int64]


@njit(cache=True, error_model="numpy", inline="always")
def _preferred_step(
    data: Any,
    x: NDArray[np.float64],
    hidden: int,
    action: int,
    x_out: NDArray[np.float64],
    scratch: NDArray[np.float64],
    rng: NDArray[np.uint32],
) -> tuple[int, int, float, bool]:
    """:func:`_rock_step`, and the summary in ``x_out``: a check counts its result (and marks
    the rock certain when made from the rock's cell), a sample on a rock marks it sampled."""
    nxt, obs, reward, terminal = _rock_step(data, hidden, action, rng)
    for i in range(x.shape[0]):
        x_out[i] = x[i]
    k = data.sizes[_K]
    if hidden == data.sizes[_TERMINAL]:
        return nxt, obs, reward, terminal
    cell = hidden >> k
    if action > _SAMPLE:
        rock = action - _SAMPLE - 1
        x_out[MEMORY_COUNTS + rock] += 1.0 if obs == _OBS_GOOD else -1.0
        x_out[MEMORY_COUNTS + k + rock] += 1.0
        if data.rock_at[cell] == rock:
            x_out[MEMORY_CERTAIN] = float(int(x[MEMORY_CERTAIN]) | (1 << rock))
    elif action == _SAMPLE and data.rock_at[cell] >= 0:
        x_out[MEMORY_SAMPLED] = float(int(x[MEMORY_SAMPLED]) | (1 << data.rock_at[cell]))
    return nxt, obs, reward, terminal


@njit(cache=True, error_model="numpy")
def _preferred_choice(data: Any, x: NDArray[np.float64], hidden: int, pick: int) -> tuple[int, int]:
    """``(number of preferred actions, the one at index pick)`` in the C++ prior's order
    (``RockSamplePOMCPPrior::ComputePreference``): ``sample`` alone on an unsampled rock
    whose checks summed positive; ``east`` alone when every unsampled rock's checks summed
    negative; else the moves (north, east, south, west) toward an unsampled rock not
    measured bad, then the checks of unsampled rocks not checked from their cell, with
    ``|sum| < 2`` and fewer than 5 checks. ``pick = −1`` only counts."""
    n, k = data.sizes[_N], data.sizes[_K]
    cell = hidden >> k
    col, row = cell // n, cell % n
    sampled = int(x[MEMORY_SAMPLED])
    here = data.rock_at[cell]
    if here >= 0 and not (sampled >> here) & 1 and x[MEMORY_COUNTS + here] > 0:
        return 1, _SAMPLE
    north = south = east = west = False
    all_bad = True
    for i in range(k):
        if not (sampled >> i) & 1 and x[MEMORY_COUNTS + i] >= 0:
            all_bad = False
            rx, ry = data.rock_xy[i, 0], data.rock_xy[i, 1]
            north |= ry > row
            south |= ry < row
            west |= rx < col
            east |= rx > col
    if all_bad:
        return 1, _EAST
    count, chosen = 0, -1
    for action, wanted in ((_NORTH, north), (_EAST, east), (_SOUTH, south), (_WEST, west)):
        if wanted:
            if count == pick:
                chosen = action
            count += 1
    certain = int(x[MEMORY_CERTAIN])
    for i in range(k):
        if (
            not (sampled >> i) & 1
            and not (certain >> i) & 1
            and abs(x[MEMORY_COUNTS + i]) < 2
            and x[MEMORY_COUNTS + k + i] < 5
        ):
            if count == pick:
                chosen = _SAMPLE + 1 + i
            count += 1
    return count, chosen


@njit(cache=True, error_model="numpy")
def _legal_choice(data: Any, x: NDArray[np.float64], hidden: int, pick: int) -> tuple[int, int]:
    """``(number of legal actions, the one at index pick)`` in the C++ prior's order: the
    moves that stay on the grid (north, east — always, it may exit — south, west), the checks
    of unsampled rocks, ``sample`` on an unsampled rock."""
    n, k = data.sizes[_N], data.sizes[_K]
    cell = hidden >> k
    col, row = cell // n, cell % n
    sampled = int(x[MEMORY_SAMPLED])
    count, chosen = 0, -1
    for action, legal in (
        (_NORTH, row + 1 < n), (_EAST, True), (_SOUTH, row - 1 >= 0), (_WEST, col - 1 >= 0)
    ):  # fmt: skip
        if legal:
            if count == pick:
                chosen = action
            count += 1
    for i in range(k):
        if not (sampled >> i) & 1:
            if count == pick:
                chosen = _SAMPLE + 1 + i
            count += 1
    here = data.rock_at[cell]
    if here >= 0 and not (sampled >> here) & 1:
        if count == pick:
            chosen = _SAMPLE
        count += 1
    return count, chosen


@njit(cache=True, error_model="numpy")
def _preferred_action(
    data: Any, x: NDArray[np.float64], hidden: int, rng: NDArray[np.uint32]
) -> int:
    """The C++ ``POMCPPrior::GetAction``: a preferred action uniformly, else a legal one (one
    draw, ``⌊u·m⌋`` of the ``m`` listed; the ``sample`` and ``east`` rules take none)."""
    count, chosen = _preferred_choice(data, x, hidden, -1)
    if chosen >= 0:  # the sample or east rule
        return chosen
    if count > 0:
        return _preferred_choice(data, x, hidden, int(uniform(rng) * count))[1]
    count, _ = _legal_choice(data, x, hidden, -1)
    return _legal_choice(data, x, hidden, int(uniform(rng) * count))[1]


register_dynamics(
    PreferredRockSampleData, _preferred_step, _preferred_action, _is_terminal, _hidden_terminal
)


def preferred_rocksample_compiled_model(
    n: int,
    rocks: Sequence[tuple[int, int]],
    observations: NDArray[np.float64],
    terminal_state: int,
    rewards: tuple[float, float, float],
    discount: float,
) -> CompiledModel:
    """RockSample with preferred-action rollouts (:class:`PreferredRockSampleData`), from the
    same tables as :func:`rocksample_compiled_model`."""
    plain = rocksample_data(n, rocks, observations, terminal_state, rewards)
    data = PreferredRockSampleData(*plain, np.array(rocks, np.int64).reshape(-1, 2))
    return CompiledModel(
        f"rocksample ({n}, {len(rocks)}), preferred-action rollouts", float(discount),
        _SAMPLE + 1 + len(rocks), 3, data, state_size=memory_size(len(rocks)),
        has_rollout_policy=True,
    )  # fmt: skip
