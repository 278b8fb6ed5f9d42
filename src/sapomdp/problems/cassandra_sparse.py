"""Sparse storage for the Cassandra reader: probability tables kept row by row and reward lines
kept as statements, so a large model is read without an ``(A, S, S)`` or ``(A, S, S', O)`` array.

:class:`RowTable` stands in for the dense ``T[a, s, s']`` / ``O[a, s', o]`` arrays while parsing
(the same ``table[a]``, ``table[a, i]``, ``table[a, i, j]`` assignments, ``*`` as a slice, later
writes overriding earlier ones) and turns into one CSR matrix per action. :class:`RewardStatements`
records ``R`` lines in order; :func:`expected_rewards` reduces them to ``R[a, s] =
Σ_{s', o} T[a][s, s'] O[a][s', o] R(a, s, s', o)`` by visiting only the non-zero ``(s', o)`` pairs
of each ``(a, s)``, the last matching line winning as in the format.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp

from sapomdp.core.belief import FloatArray

#: Most entries the sparse reader stores (T and O non-zeros, and (a, s, s', o) reward terms):
#: 2**26, about 1.5 GB of Python dictionaries at worst.
MAX_SPARSE_ENTRIES = 2**26

Index = slice | int


class TooLargeError(ValueError):
    """A line would make the sparse tables hold more than :data:`MAX_SPARSE_ENTRIES` entries."""


def _indices(index: Index, n: int) -> range:
    return range(n) if isinstance(index, slice) else range(index, index + 1)


class RowTable:
    """``n_actions`` matrices of ``n_rows × n_cols`` probabilities, stored as one dict per row."""

    def __init__(self, n_actions: int, n_rows: int, n_cols: int) -> None:
        self.shape = (n_actions, n_rows, n_cols)
        self.rows: dict[tuple[int, int], dict[int, float]] = {}
        self.entries = 0  # an upper bound on the stored entries, for the size limit

    def _grow(self, n: int) -> None:
        self.entries += n
        if self.entries > MAX_SPARSE_ENTRIES:
            raise TooLargeError(
                f"too many non-zero entries for the sparse reader (over {MAX_SPARSE_ENTRIES})"
            )

    def __setitem__(self, key: Index | tuple[Index, ...], value: Any) -> None:
        keys = key if isinstance(key, tuple) else (key,)
        n_a, n_rows, n_cols = self.shape
        actions = _indices(keys[0], n_a)
        rows = _indices(keys[1], n_rows) if len(keys) > 1 else range(n_rows)
        values = np.asarray(value, dtype=np.float64)
        if len(keys) == 3:
            col = keys[2]
            v = float(values)
            full = not isinstance(col, int) and v != 0.0
            self._grow(len(actions) * len(rows) * (n_cols if full else 1))
            for a in actions:
                for i in rows:
                    row = self.rows.setdefault((a, i), {})
                    if isinstance(col, int):
                        row[col] = v
                    elif v == 0.0:
                        row.clear()
                    else:
                        self.rows[a, i] = dict.fromkeys(range(n_cols), v)
            return
        if values.ndim == 0 and float(values) != 0.0:
            self._grow(len(actions) * len(rows) * n_cols)
        for a in actions:
            for k, i in enumerate(rows):
                if values.ndim == 2:
                    line = values[k]
                elif values.ndim == 1:
                    line = values
                else:
                    line = np.full(n_cols, float(values))
                nz = np.flatnonzero(line)
                if values.ndim:
                    self._grow(nz.size)
                self.rows[a, i] = dict(zip(nz.tolist(), line[nz].tolist(), strict=True))

    def identity(self, action: Index) -> None:
        """``table[a] = I`` (square tables only)."""
        for a in _indices(action, self.shape[0]):
            self._grow(self.shape[1])
            for i in range(self.shape[1]):
                self.rows[a, i] = {i: 1.0}

    def matrices(self) -> list[Any]:
        """One CSR matrix per action (zeros dropped)."""
        n_a, n_rows, n_cols = self.shape
        per_action: list[tuple[list[int], list[int], list[float]]] = [
            ([], [], []) for _ in range(n_a)
        ]
        for (a, i), row in self.rows.items():
            ii, jj, vv = per_action[a]
            ii.extend([i] * len(row))
            jj.extend(row.keys())
            vv.extend(row.values())
        out = []
        for ii, jj, vv in per_action:
            m = sp.csr_matrix(
                (np.array(vv, dtype=np.float64), (np.array(ii, dtype=np.int64), jj)),
                shape=(n_rows, n_cols),
            )
            m.eliminate_zeros()
            out.append(m)
        return out


class RewardStatements:
    """The ``R`` lines in file order, as ``(key, value)``: ``key`` is ``(a, s[, s'[, o]])`` with
    slices for ``*``; ``value`` a number, a row over ``o`` or an ``S × O`` matrix."""

    def __init__(self) -> None:
        self.lines: list[tuple[tuple[Index, ...], FloatArray]] = []

    def __setitem__(self, key: tuple[Index, ...], value: Any) -> None:
        self.lines.append((key, np.asarray(value, dtype=np.float64)))


def expected_rewards(
    statements: RewardStatements, T: list[Any], O: list[Any], n_states: int
) -> FloatArray:
    """``R[a, s]`` (A, S): the rewards of ``statements`` averaged over ``T[a][s]`` and
    ``O[a][s']``, visiting only the ``(a, s, s', o)`` with non-zero probability."""
    n_a = len(T)
    parts: list[tuple[Any, ...]] = []
    for a in range(n_a):
        t, o = T[a].tocoo(), O[a]
        counts = np.diff(o.indptr)[t.col]
        starts = np.repeat(o.indptr[t.col], counts)
        offset = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        pos = starts + offset
        parts.append(
            (
                np.full(pos.size, a),
                np.repeat(t.row, counts),
                np.repeat(t.col, counts),
                o.indices[pos],
                np.repeat(t.data, counts) * o.data[pos],
            )
        )
    aa, ss, s2, oo, weight = (np.concatenate(x) for x in zip(*parts, strict=True))
    if aa.size > MAX_SPARSE_ENTRIES:
        raise TooLargeError(
            f"{aa.size} (a, s, s', o) reward terms exceed the sparse reader's {MAX_SPARSE_ENTRIES}"
        )
    key = aa * n_states + ss  # sorted: actions in order, CSR rows in order
    reward = np.zeros(aa.size)
    for index, value in statements.lines:
        act, state = index[0], index[1]
        if isinstance(act, int) and isinstance(state, int):
            first = act * n_states + state
            lo, hi = np.searchsorted(key, [first, first + 1])
            sel = np.arange(lo, hi)
        else:
            match = np.ones(aa.size, dtype=bool)
            if isinstance(act, int):
                match &= aa == act
            if isinstance(state, int):
                match &= ss == state
            sel = np.flatnonzero(match)
        if len(index) > 2 and isinstance(index[2], int):
            sel = sel[s2[sel] == index[2]]
        if len(index) > 3 and isinstance(index[3], int):
            sel = sel[oo[sel] == index[3]]
        if value.ndim == 0:
            reward[sel] = value
        elif value.ndim == 1:  # a row over observations
            reward[sel] = value[oo[sel]]
        else:  # an S × O matrix over (s', o)
            reward[sel] = value[s2[sel], oo[sel]]
    out = np.bincount(key, weights=weight * reward, minlength=n_a * n_states)
    return np.asarray(out, dtype=np.float64).reshape(n_a, n_states)
