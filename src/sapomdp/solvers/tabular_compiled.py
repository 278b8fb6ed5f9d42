"""Dense and sparse tabular POMDPs compiled for the numba POMCP kernel
(:mod:`sapomdp.solvers.pomcp_numba`), draw for draw like their Python ``step``.

The tables become CSR arrays over rows ``a·S + s``: for ``T`` the successors ``s'`` of ``(a, s)``
with their cumulative probabilities, for ``O`` the observations of ``(a, s')`` likewise. A row is
sampled by bisection on one uniform draw, exactly as the Python models do it:

- :class:`~sapomdp.core.tabular.TabularPOMDP`: ``searchsorted(cumsum(row), u, "right")`` over the
  full row, clipped to the last index; its cumulative sums only grow at non-zero entries, so the
  same search over the non-zero entries' sums picks the same index. Every row takes a draw.
- :class:`~sapomdp.core.sparse.SparseTabularPOMDP`: the same search for ``u·Σrow`` over the
  row's stored entries, clipped to the last one; a row with a single entry takes no draw.

The reward is the expected ``R[a, s]``; the hidden index of a compiled state is the state itself
(the known part ``x`` is empty) and a root drawn in a terminal state is skipped, as the Python
reference skips it. With ``rollout_actions`` (one action per state, e.g. the MDP-greedy one of
:class:`~sapomdp.solvers.mdp_rollout.MDPRolloutModel`) the model has a rollout policy.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from sapomdp.compiled.dynamics import register_dynamics
from sapomdp.compiled.model import CompiledModel
from sapomdp.compiled.mt19937 import uniform
from sapomdp.core.sparse import SparseTabularPOMDP, TabularModel
from sapomdp.core.tabular import TabularPOMDP

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]

#: Header of ``TabularData.ints``: sizes, sampling flags and where each table starts.
(
    _N_STATES, _N_OBSERVATIONS, _N_ACTIONS,
    _SCALE_BY_TOTAL, _DRAW_ON_SINGLE_ENTRY, _CLIP_TO_LAST_COLUMN,
    _T_PTR, _T_IDX, _O_PTR, _O_IDX, _TERMINAL, _ROLLOUT,
    _T_CUM, _O_CUM, _REWARD,
    _HEADER,
) = range(16)  # fmt: skip


#: Where ``TabularData.ints`` holds the number of observations and the offset of
#: ``terminal[s]`` (for other compiled solvers).
N_OBSERVATIONS_SLOT = _N_OBSERVATIONS
TERMINAL_SLOT = _TERMINAL


class TabularData(NamedTuple):
    """A tabular model in four flat arrays (numba pays per array it takes out of a named
    tuple, so the step reads few): ``ints`` = a header (sizes; the sampling flags "scale u by
    the row total", "draw on one-entry rows", "clip to the last column, not the last entry";
    offsets) followed by the CSR row pointers and column indices of ``T`` and ``O`` over rows
    ``a·S + s``, ``terminal[s]`` (0/1) and ``rollout[s]``; ``floats`` = the CSR rows' cumulative
    probabilities of ``T`` and ``O`` and ``R[a, s]`` (row-major); and the rows of one or two
    entries again as records in state-major order ``s·A + a`` (:func:`_pair_records`), so that
    a step reads two records near its state instead of CSR entries spread over ``A`` blocks of
    ``S`` rows: ``pair_cols`` (int32, ``(S·A, 4)``) = the columns ``c0, c1`` of ``T[a, s]`` then
    of ``O[a, s]`` (``c1 = −1``: the row's only entry, no draw; ``c0 = −1``: a longer row, drawn
    from the CSR), ``pair_cums`` (``(S·A, 5)``) = their cumulative sums, then ``R[a, s]``."""

    ints: IntArray
    floats: FloatArray
    pair_cols: NDArray[np.int32]
    pair_cums: FloatArray


@njit(cache=True, error_model="numpy", inline="always")
def _column(
    ints: IntArray, floats: FloatArray, idx: int, cum: int, lo: int, hi: int, n_cols: int,
    u: float, scale: bool, clip: bool,
) -> int:  # fmt: skip
    """The column the uniform ``u`` selects in the CSR row whose entries are ``lo .. hi−1``
    (indices at ``ints[idx:]``, cumulative sums at ``floats[cum:]``): the first entry whose sum
    exceeds ``u`` (times the row total with ``scale``), by bisection; past the last entry, the
    last column (``clip``) or the last entry."""
    if scale:
        u *= floats[cum + hi - 1]
    a, b = lo, hi
    while a < b:
        mid = (a + b) >> 1
        if floats[cum + mid] <= u:
            a = mid + 1
        else:
            b = mid
    if a < hi:
        return ints[idx + a]
    return n_cols - 1 if clip else ints[idx + hi - 1]


@njit(cache=True, error_model="numpy", inline="always")
def _pick(ints: IntArray, floats: FloatArray, table: int, row: int, n_cols: int, u: float) -> int:
    """The column of CSR row ``row`` of ``table`` (``_T_PTR`` or ``_O_PTR``; its indices and
    cumulative sums follow at the next header slots) that the uniform ``u`` selects."""
    ptr, idx = ints[table], ints[table + 1]
    cum = ints[_T_CUM if table == _T_PTR else _O_CUM]
    lo, hi = ints[ptr + row], ints[ptr + row + 1]
    scale, clip = ints[_SCALE_BY_TOTAL] != 0, ints[_CLIP_TO_LAST_COLUMN] != 0
    return _column(ints, floats, idx, cum, lo, hi, n_cols, u, scale, clip)


@njit(cache=True, error_model="numpy", inline="always")
def determinized_step(
    ints: IntArray, floats: FloatArray, state: int, action: int, u_next: float, u_obs: float
) -> tuple[int, int, float]:
    """``(s', o, R[a, s])`` with the successor and the observation selected by the given
    uniforms (a DESPOT scenario's stream) rather than drawn."""
    n_states = ints[_N_STATES]
    nxt = _pick(ints, floats, _T_PTR, action * n_states + state, n_states, u_next)
    obs = _pick(ints, floats, _O_PTR, action * n_states + nxt, ints[_N_OBSERVATIONS], u_obs)
    return nxt, obs, floats[ints[_REWARD] + action * n_states + state]


@njit(cache=True, error_model="numpy", inline="always")
def _draw_row(
    ints: IntArray, floats: FloatArray, table: int, row: int, n_cols: int,
    rng: NDArray[np.uint32],
) -> int:  # fmt: skip
    """A row of three or more entries: one uniform, then :func:`_pick` on the CSR."""
    return _pick(ints, floats, table, row, n_cols, uniform(rng))


@njit(cache=True, error_model="numpy", inline="always")
def _record_column(
    ints: IntArray, floats: FloatArray, cols: NDArray[np.int32], cums: FloatArray,
    record: int, first: int, table: int, row: int, n_cols: int, rng: NDArray[np.uint32],
) -> int:  # fmt: skip
    """The column of one table's row from its record (columns ``first``, ``first + 1``):
    the sure column, or :func:`_column`'s bisection over two entries written out (the first
    entry whose sum exceeds ``u``), or the CSR for a longer row."""
    c0, c1 = int(cols[record, first]), int(cols[record, first + 1])
    if c0 < 0:
        return _draw_row(ints, floats, table, row, n_cols, rng)
    if c1 < 0:
        return c0
    u = uniform(rng)
    cum1 = cums[record, first + 1]
    if ints[_SCALE_BY_TOTAL] != 0:
        u *= cum1
    if cums[record, first] > u:
        return c0
    if cum1 > u:
        return c1
    return n_cols - 1 if ints[_CLIP_TO_LAST_COLUMN] != 0 else c1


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
    """One drawn step: the rows ``T[a, s]`` then ``O[a, s']`` each take one uniform (none for a
    one-entry row of a sparse model) and pick as :func:`_pick` does, from the state-major
    records for rows of one or two entries (:func:`_record_column`). The reward is
    in ``T``'s record. Reads two records near ``s`` and ``s'``: on RockSample(7,8), whose
    12 545 × 13 rows do not stay in cache, that is 4–5× the action-major CSR's rate (#26)."""
    ints, floats = data.ints, data.floats
    cols, cums = data.pair_cols, data.pair_cums
    n_states, n_actions = ints[_N_STATES], ints[_N_ACTIONS]
    record = hidden * n_actions + action
    nxt = _record_column(
        ints, floats, cols, cums, record, 0, _T_PTR, action * n_states + hidden, n_states, rng
    )
    record_next = nxt * n_actions + action
    obs = _record_column(
        ints, floats, cols, cums, record_next, 2, _O_PTR, action * n_states + nxt,
        ints[_N_OBSERVATIONS], rng,
    )  # fmt: skip
    return nxt, obs, cums[record, 4], ints[ints[_TERMINAL] + nxt] != 0


@njit(cache=True, error_model="numpy")
def _rollout_action(data: Any, x: NDArray[np.float64], hidden: int, rng: NDArray[np.uint32]) -> int:
    ints = data.ints
    return ints[ints[_ROLLOUT] + hidden]


@njit(cache=True, error_model="numpy")
def _is_terminal(data: Any, x: NDArray[np.float64]) -> bool:
    return False  # the known part is empty; terminal roots are caught by their state


@njit(cache=True, error_model="numpy")
def _hidden_terminal(data: Any, hidden: int) -> bool:
    ints = data.ints
    return ints[ints[_TERMINAL] + hidden] != 0


register_dynamics(TabularData, _step, _rollout_action, _is_terminal, _hidden_terminal)


def row_cumsums(indptr: IntArray, values: FloatArray) -> FloatArray:
    """``np.cumsum`` of each CSR row's ``values`` (the same sequential sums, bit for bit),
    vectorised over rows one position at a time."""
    out = np.array(values, dtype=np.float64)
    starts, lengths = indptr[:-1], np.diff(indptr)
    for j in range(1, int(lengths.max(initial=0))):
        rows = np.flatnonzero(lengths > j)
        at = starts[rows] + j
        out[at] = out[at - 1] + values[at]
    return out


def _stack_csr(matrices: tuple[Any, ...]) -> tuple[IntArray, IntArray, FloatArray]:
    """One CSR over rows ``a·S + s`` from per-action CSR matrices: (indptr, indices, data)."""
    indptr = [np.zeros(1, np.int64)]
    offset = 0
    for m in matrices:
        indptr.append(np.asarray(m.indptr[1:], np.int64) + offset)
        offset += int(m.nnz)
    ptr = np.concatenate(indptr)
    idx = np.concatenate([np.asarray(m.indices, np.int64) for m in matrices])
    return ptr, idx, row_cumsums(ptr, np.concatenate([m.data for m in matrices]))


def _dense_csr(table: FloatArray) -> tuple[IntArray, IntArray, FloatArray]:
    """CSR of an ``(A, S, N)`` table's non-zero entries over rows ``a·S + s``, with the dense
    model's own cumulative sums at those entries."""
    rows, cols = np.nonzero(table.reshape(-1, table.shape[2]))
    ptr = np.zeros(table.shape[0] * table.shape[1] + 1, np.int64)
    np.add.at(ptr, rows + 1, 1)
    cum = np.cumsum(table, axis=2).reshape(-1, table.shape[2])
    return np.cumsum(ptr), cols.astype(np.int64), cum[rows, cols]


def _pair_records(
    csr: tuple[IntArray, IntArray, FloatArray],
    n_states: int,
    n_actions: int,
    n_cols: int,
    dense: bool,
) -> tuple[NDArray[np.int32], FloatArray]:
    """The rows of one or two entries of an action-major CSR (rows ``a·S + s``) as state-major
    records ``s·A + a``: columns ``(c0, c1)`` and cumulative sums ``(cum0, cum1)``. A sparse
    model's one-entry row is sure (``c1 = −1``, no draw). A dense model draws on every row and
    clips past its last entry to the last column, so its one-entry row becomes a pair whose
    second entry is that clip (``cum1 = ∞``). Rows with more entries get ``c0 = −1``."""
    ptr, idx, cum = csr
    length = np.diff(ptr)
    first = np.minimum(ptr[:-1], max(len(idx) - 1, 0))
    second = np.minimum(first + 1, max(len(idx) - 1, 0))
    cols = np.full((len(length), 2), -1, np.int32)
    cums = np.zeros((len(length), 2))
    short = length <= 2
    cols[short, 0] = idx[first[short]]
    cums[short, 0] = cum[first[short]]
    two = length == 2
    cols[two, 1] = idx[second[two]]
    cums[two, 1] = cum[second[two]]
    if dense:
        one = length == 1
        cols[one, 1] = n_cols - 1
        cums[one, 1] = np.inf
    order = np.arange(n_states * n_actions).reshape(n_actions, n_states).T.ravel()
    return cols[order], cums[order]


def tabular_compiled_model(
    model: TabularModel, rollout_actions: ArrayLike | None = None
) -> CompiledModel:
    """``model`` for the compiled POMCP kernel; ``rollout_actions[s]`` (ints in
    ``0 .. A−1``), when given, is the rollout policy."""
    return CompiledModel(
        f"tabular ({model.n_states} states)",
        float(model.discount),
        model.n_actions,
        model.n_observations,
        tabular_data(model, rollout_actions),
        state_size=0,
        has_rollout_policy=rollout_actions is not None,
    )


def tabular_data(model: TabularModel, rollout_actions: ArrayLike | None = None) -> TabularData:
    """``model``'s tables in the compiled layout (:class:`TabularData`); ``rollout[s]`` is
    ``rollout_actions[s]`` (zeros when not given)."""
    n_a, n_s, n_o = model.n_actions, model.n_states, model.n_observations
    if isinstance(model, SparseTabularPOMDP):
        t, o = _stack_csr(model.T), _stack_csr(model.O)
        flags = (1, 0, 0)
    elif isinstance(model, TabularPOMDP):
        t, o = _dense_csr(model.T), _dense_csr(model.O)
        flags = (0, 1, 1)
    else:
        raise TypeError(f"not a tabular model: {type(model).__name__}")
    rollout = np.zeros(n_s, np.int64)
    if rollout_actions is not None:
        rollout = np.asarray(rollout_actions, np.int64)
        if rollout.shape != (n_s,) or rollout.min() < 0 or rollout.max() >= n_a:
            raise ValueError(f"rollout_actions must be {n_s} actions in 0..{n_a - 1}")
    int_parts = (t[0], t[1], o[0], o[1], np.asarray(model.terminal, np.int64), rollout)
    float_parts = (t[2], o[2], np.asarray(model.R, np.float64).ravel())
    header = np.zeros(_HEADER, np.int64)
    header[[_N_STATES, _N_OBSERVATIONS, _N_ACTIONS]] = n_s, n_o, n_a
    header[[_SCALE_BY_TOTAL, _DRAW_ON_SINGLE_ENTRY, _CLIP_TO_LAST_COLUMN]] = flags
    header[[_T_PTR, _T_IDX, _O_PTR, _O_IDX, _TERMINAL, _ROLLOUT]] = _HEADER + np.concatenate(
        [[0], np.cumsum([len(p) for p in int_parts])[:-1]]
    )
    header[[_T_CUM, _O_CUM, _REWARD]] = np.concatenate(
        [[0], np.cumsum([len(p) for p in float_parts])[:-1]]
    )
    dense = flags[1] == 1
    t_cols, t_cums = _pair_records(t, n_s, n_a, n_s, dense)
    o_cols, o_cums = _pair_records(o, n_s, n_a, n_o, dense)
    rewards = np.asarray(model.R, np.float64).T.reshape(-1, 1)  # state-major
    return TabularData(
        np.concatenate([header, *int_parts]),
        np.concatenate(float_parts),
        np.ascontiguousarray(np.hstack([t_cols, o_cols])),
        np.ascontiguousarray(np.hstack([t_cums, o_cums, rewards])),
    )
