"""Counterbalanced condition orders: the balanced Latin square (Williams 1949).

For ``n`` conditions the first row is ``0, 1, n−1, 2, n−2, 3, …`` and row ``i`` adds ``i`` to
every entry (mod ``n``). For even ``n`` these ``n`` rows are a Latin square (every condition
once in every position) in which every ordered pair of different conditions is adjacent exactly
once, so first-order carry-over effects are balanced. For odd ``n`` no such ``n``-row square
exists; the ``n`` rows followed by their reverses (``2n`` rows) give every condition twice in
every position and every ordered pair adjacent exactly twice.

A participant's order is row ``index mod len(rows)``; a study balanced in full has a multiple
of ``len(rows)`` participants.
"""

from __future__ import annotations


def williams_first_row(n: int) -> tuple[int, ...]:
    """``0, 1, n−1, 2, n−2, …`` (length ``n``)."""
    if n < 1:
        raise ValueError(f"n = {n} conditions must be >= 1")
    row = [0]
    low, high = 1, n - 1
    for position in range(1, n):
        if position % 2 == 1:
            row.append(low)
            low += 1
        else:
            row.append(high)
            high -= 1
    return tuple(row)


def balanced_latin_square(n: int) -> tuple[tuple[int, ...], ...]:
    """The rows of the Williams design for ``n`` conditions: ``n`` rows for even ``n`` (and
    ``n`` = 1), ``2n`` for odd ``n`` ≥ 3. Entries are condition indices ``0 .. n−1``."""
    first = williams_first_row(n)
    rows = [tuple((c + i) % n for c in first) for i in range(n)]
    if n % 2 == 1 and n > 1:
        rows += [tuple(reversed(r)) for r in rows]
    return tuple(rows)


def condition_order(n: int, participant_index: int) -> tuple[int, ...]:
    """The condition indices in the order participant ``participant_index`` (≥ 0) meets
    them: row ``participant_index mod rows`` of :func:`balanced_latin_square`."""
    if participant_index < 0:
        raise ValueError(f"participant index {participant_index} must be >= 0")
    rows = balanced_latin_square(n)
    return rows[participant_index % len(rows)]
