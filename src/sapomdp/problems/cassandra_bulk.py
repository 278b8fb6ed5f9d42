"""The body of a large ``.pomdp`` file read at once: one-entry statements, one per line.

Large files (RockSample(7,8): 265 000 lines) are almost only ``T: a : s : s' p``,
``O: a : s' : o p`` and ``R: a : s : s' : o v``. :func:`bulk_statements` matches every line with
one regular expression, maps the indices (names, 0-based numbers, ``*``) through dictionaries,
converts the numbers with NumPy, expands each ``*`` and keeps, per ``(a, row, column)``, the last
statement that set it — the parser's rule "later lines override earlier ones", for which a
``*`` over a column sets every column (a zero clears the row, i.e. sets it to zero). The T and O
tables come out as the per-action CSR matrices the parser's
:class:`~sapomdp.problems.cassandra_sparse.RowTable` gives, and the R lines as the same
:class:`~sapomdp.problems.cassandra_sparse.RewardStatements`.

It answers ``None`` — and the parser (:mod:`sapomdp.problems.cassandra`) then reads the body
statement by statement and reports any error with its line and column — for anything else: a
line that is not such a statement (a row or matrix form, a statement over several lines), an
index written another way (``007``, an unknown name), a probability with a sign or above 1, a
number that overflows, or tables past the sparse reader's size limit.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from itertools import pairwise, repeat
from typing import Any

import numpy as np
import scipy.sparse as sp

from sapomdp.problems.cassandra_sparse import MAX_SPARSE_ENTRIES, RewardStatements

_W = r"[ \t\r\f\v]*"
_INDEX = r"([A-Za-z][A-Za-z0-9_\-]*|\d+|\*)"
_NUMBER = r"([+-]?(?:\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?))"
#: a one-entry statement (groups: kind, 3 or 4 indices, number) or a whole-table keyword
#: statement ``T: a identity`` / ``O: a uniform`` … (groups: kind, action, keyword)
_STATEMENT = re.compile(
    rf"^{_W}(?:([TOR]){_W}:{_W}{_INDEX}{_W}:{_W}{_INDEX}{_W}:{_W}{_INDEX}"
    rf"(?:{_W}:{_W}{_INDEX})?[ \t\r\f\v]+{_NUMBER}"
    rf"|([TO]){_W}:{_W}{_INDEX}[ \t\r\f\v]+(identity|uniform)){_W}(?:#[^\n]*)?$",
    re.MULTILINE,
)
#: a line with anything but blanks and a comment on it
_CONTENT = re.compile(r"^[ \t\r\f\v]*[^\s#]", re.MULTILINE)

_STAR = -1
_INVALID = -2

#: per statement kind, which list each index names (T: a s s', O: a s' o, R: a s s' o)
_FIELDS = {
    "T": ("actions", "states", "states"),
    "O": ("actions", "states", "observations"),
    "R": ("actions", "states", "states", "observations"),
}

Tables = tuple[list[Any], list[Any], RewardStatements]


def _lookup(n: int, names: Sequence[str] | None) -> dict[str, int]:
    """Index text → index: ``"0" … str(n−1)``, the names, and ``*`` → :data:`_STAR`."""
    table = {str(i): i for i in range(n)}
    if names is not None:
        table.update((name, i) for i, name in enumerate(names))
    table["*"] = _STAR
    return table


def _expand(
    fields: np.ndarray, sizes: tuple[int, int, int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Every ``(a, row, column)`` the statements ``fields`` (``(n, 3)``, ``-1`` = ``*``) set,
    in statement order, with the statement each came from; ``None`` past the size limit."""
    star = fields == _STAR
    spans = np.where(star, np.asarray(sizes), 1)
    count = spans.prod(axis=1)
    total = int(count.sum())
    if total > MAX_SPARSE_ENTRIES:
        return None
    which = np.repeat(np.arange(len(fields)), count)
    k = np.arange(total) - np.repeat(np.cumsum(count) - count, count)
    span = spans[which]
    out = []
    for axis, stride in ((0, span[:, 1] * span[:, 2]), (1, span[:, 2]), (2, np.ones_like(k))):
        position = (k // stride) % span[:, axis]
        out.append(np.where(star[which, axis], position, fields[which, axis]))
    return out[0], out[1], out[2], which


def _whole_tables(
    statements: list[tuple[int, int, str]], sizes: tuple[int, int, int]
) -> tuple[np.ndarray, ...] | None:
    """The entries ``T: a identity`` / ``uniform`` (and O's) set, with their statement's
    number, and per ``(a, row)`` the number of the last such statement (−1: none); ``None``
    for ``identity`` on a table that is not square or past the size limit."""
    n_a, n_rows, n_cols = sizes
    reset = np.full(n_a * n_rows, -1, np.int64)
    parts: list[tuple[np.ndarray, ...]] = []
    total = 0
    for number, action, word in statements:
        actions = np.arange(n_a) if action == _STAR else np.array([action])
        if word == "identity":
            if n_rows != n_cols:
                return None
            a, row = np.repeat(actions, n_rows), np.tile(np.arange(n_rows), len(actions))
            col, value = row, np.ones(len(row))
        else:
            total += len(actions) * n_rows * n_cols
            if total > MAX_SPARSE_ENTRIES:
                return None
            a = np.repeat(actions, n_rows * n_cols)
            row = np.tile(np.repeat(np.arange(n_rows), n_cols), len(actions))
            col = np.tile(np.arange(n_cols), len(actions) * n_rows)
            value = np.full(len(a), 1.0 / n_cols)
        reset[a * n_rows + row] = number
        parts.append((a, row, col, value, np.full(len(a), number, np.int64)))
    if not parts:
        empty = np.zeros(0, np.int64)
        return empty, empty, empty, np.zeros(0), empty, reset
    a, row, col, value, numbers = (np.concatenate(x) for x in zip(*parts, strict=True))
    return a, row, col, value, numbers, reset


def _table(
    fields: np.ndarray,
    values: np.ndarray,
    numbers: np.ndarray,
    whole: list[tuple[int, int, str]],
    sizes: tuple[int, int, int],
) -> list[Any] | None:
    """Per-action CSR matrices from one-entry statements (``numbers``: their places in the
    file) and whole-table ones, the last statement per entry winning; a whole-table statement
    replaces its rows, so entries set before it in those rows are dropped."""
    n_a, n_rows, n_cols = sizes
    # the parser's running bound on stored entries: a '*' column of a non-zero value stores
    # the whole row, anything else one entry per (a, row)
    rows_set = np.where(fields[:, 0] == _STAR, n_a, 1) * np.where(fields[:, 1] == _STAR, n_rows, 1)
    full = (fields[:, 2] == _STAR) & (values != 0.0)
    if int((rows_set * np.where(full, n_cols, 1)).sum()) > MAX_SPARSE_ENTRIES:
        return None
    expanded = _expand(fields, sizes)
    replaced = _whole_tables(whole, sizes)
    if expanded is None or replaced is None:
        return None
    a, row, col, which = expanded
    number, value = numbers[which], values[which]
    wa, wrow, wcol, wvalue, wnumber, reset = replaced
    kept = number > reset[a * n_rows + row]
    a = np.concatenate([a[kept], wa])
    row = np.concatenate([row[kept], wrow])
    col = np.concatenate([col[kept], wcol])
    value = np.concatenate([value[kept], wvalue])
    number = np.concatenate([number[kept], wnumber])
    key = (a * n_rows + row) * n_cols + col
    by_key = np.lexsort((number, key))
    sorted_keys = key[by_key]
    last = by_key[np.append(sorted_keys[1:] != sorted_keys[:-1], True)[: len(key)]]
    a, row, col, value = a[last], row[last], col[last], value[last]
    keep = value != 0.0
    a, row, col, value = a[keep], row[keep], col[keep], value[keep]
    bounds = np.searchsorted(a, np.arange(n_a + 1))
    return [
        sp.csr_matrix(
            (value[lo:hi], (row[lo:hi], col[lo:hi])), shape=(n_rows, n_cols), dtype=np.float64
        )
        for lo, hi in pairwise(bounds)
    ]


def bulk_statements(
    body: str, counts: Mapping[str, int], names: Mapping[str, Sequence[str] | None]
) -> Tables | None:
    """``(T matrices, O matrices, R statements)`` of a body of one-line, one-entry statements
    (``counts`` and ``names`` of ``actions``, ``states``, ``observations``), or ``None`` when
    the body is anything else (see the module docstring)."""
    matches = _STATEMENT.findall(body)
    if len(matches) != len(_CONTENT.findall(body)):
        return None
    lookups = {what: _lookup(counts[what], names[what]) for what in counts}
    by_kind: dict[str, list[tuple[str, ...]]] = {"T": [], "O": [], "R": []}
    order: dict[str, list[int]] = {"T": [], "O": [], "R": []}
    whole: dict[str, list[tuple[int, int, str]]] = {"T": [], "O": []}  # (order, action, word)
    for number, match in enumerate(matches):
        if match[0]:
            by_kind[match[0]].append(match)
            order[match[0]].append(number)
            continue
        action = lookups["actions"].get(match[7], _INVALID)
        if action == _INVALID:
            return None
        whole[match[6]].append((number, action, match[8]))
    tables: dict[str, Any] = {}
    for kind, rows in by_kind.items():
        n_fields = len(_FIELDS[kind])
        columns = list(zip(*rows, strict=True)) if rows else [()] * 6
        if any((index == "") != (n_fields == 3) for index in columns[4]):
            return None  # T/O with four indices or R with three: the parser says what is wrong
        fields = np.zeros((len(rows), n_fields), np.int64)
        for i, what in enumerate(_FIELDS[kind]):
            fields[:, i] = np.fromiter(
                map(lookups[what].get, columns[1 + i], repeat(_INVALID)), np.int64, len(rows)
            )
        texts = columns[5]
        values = np.array(texts, dtype=np.float64).reshape(len(rows))
        if (fields == _INVALID).any() or not np.isfinite(values).all():
            return None
        if kind == "R":
            statements = RewardStatements()
            for index, value in zip(fields.tolist(), values.tolist(), strict=True):
                key = tuple(slice(None) if i == _STAR else i for i in index)
                statements[key] = value
            tables[kind] = statements
            continue
        if (values > 1.0).any() or any(text[0] in "+-" for text in texts):
            return None
        sizes = tuple(counts[what] for what in _FIELDS[kind])
        table = _table(
            fields, values, np.asarray(order[kind], np.int64), whole[kind],
            (sizes[0], sizes[1], sizes[2]),
        )  # fmt: skip
        if table is None:
            return None
        tables[kind] = table
    return tables["T"], tables["O"], tables["R"]
