"""The Williams square is a Latin square with balanced first-order carry-over."""

from __future__ import annotations

from collections import Counter

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sapomdp.studies.counterbalancing import (
    balanced_latin_square,
    condition_order,
    williams_first_row,
)


def _adjacent_pairs(rows: tuple[tuple[int, ...], ...]) -> Counter[tuple[int, int]]:
    return Counter((r[i], r[i + 1]) for r in rows for i in range(len(r) - 1))


@given(st.integers(1, 16))
def test_every_condition_appears_equally_often_in_every_position(n: int) -> None:
    rows = balanced_latin_square(n)
    assert len(rows) == (2 * n if n % 2 == 1 and n > 1 else n)
    repeats = len(rows) // n
    for row in rows:
        assert sorted(row) == list(range(n))
    for position in range(n):
        column = Counter(row[position] for row in rows)
        assert column == Counter({c: repeats for c in range(n)})


@given(st.integers(2, 16))
def test_every_ordered_pair_is_adjacent_equally_often(n: int) -> None:
    pairs = _adjacent_pairs(balanced_latin_square(n))
    expected = 1 if n % 2 == 0 else 2
    assert pairs == Counter({(a, b): expected for a in range(n) for b in range(n) if a != b})


def test_known_squares() -> None:
    assert williams_first_row(4) == (0, 1, 3, 2)
    assert balanced_latin_square(2) == ((0, 1), (1, 0))
    assert balanced_latin_square(3) == (
        (0, 1, 2),
        (1, 2, 0),
        (2, 0, 1),
        (2, 1, 0),
        (0, 2, 1),
        (1, 0, 2),
    )
    assert balanced_latin_square(1) == ((0,),)


@given(st.integers(1, 9), st.integers(0, 1000))
def test_participant_order_is_the_row_of_its_index(n: int, index: int) -> None:
    rows = balanced_latin_square(n)
    assert condition_order(n, index) == rows[index % len(rows)]
    assert condition_order(n, index) == condition_order(n, index + len(rows))


def test_invalid_sizes() -> None:
    with pytest.raises(ValueError):
        balanced_latin_square(0)
    with pytest.raises(ValueError):
        condition_order(3, -1)
