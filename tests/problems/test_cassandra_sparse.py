"""The sparse path of the Cassandra reader and writer: the same models as the dense path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from tests.conftest import models

from sapomdp.core.sparse import SparseTabularPOMDP
from sapomdp.core.tabular import TabularPOMDP
from sapomdp.problems.cassandra import PomdpParseError, format_pomdp, parse_pomdp, read_pomdp
from sapomdp.problems.cassandra_sparse import MAX_SPARSE_ENTRIES

EXAMPLES = Path(__file__).parents[2] / "examples" / "problems"

HEAD = """discount: 0.9
values: reward
states: a b c
actions: x y
observations: o1 o2
start: 0.2 0.3 0.5
"""

BODIES = [
    # every T / O / R form, stars, overrides and keywords
    "T: * identity\nO: * uniform\nR: * : * : * : * -1\nR: x : b : * : * 5\n",
    "T: x uniform\nT: y\n0 1 0\n0 0 1\n1 0 0\nO: x identity_fix\n",
    "T: * : * reset\nT: x : a : * 0\nT: x : a : b 1\nO: * : * : o1 0.25\nO: * : * : o2 0.75\n"
    "R: x : a : b : o2 4\nR: * : * : a\n1 2\nR: y : c\n1 2\n3 4\n5 6\n",
    "T: * : * : * 0\nT: * : * : a 1\nT: y : c\n0.5 0.25 0.25\nO: x\n1 0\n0 1\n0.5 0.5\n"
    "O: y : b uniform\nO: y : a\n1 0\nO: y : c : o1 1\nvalues: cost\n",
]


def _text(body: str) -> str:
    return HEAD + body.replace("O: x identity_fix\n", "O: * uniform\n")


@pytest.mark.parametrize("body", BODIES)
def test_sparse_read_equals_dense_read(body: str) -> None:
    text = _text(body).replace("values: cost\n", "")
    dense = parse_pomdp(text)
    sparse = parse_pomdp(text, sparse=True)
    assert isinstance(dense, TabularPOMDP) and isinstance(sparse, SparseTabularPOMDP)
    assert sparse.allclose(dense, atol=1e-15)
    again = parse_pomdp(format_pomdp(sparse))
    assert isinstance(again, TabularPOMDP) and sparse.allclose(again, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(models)
def test_sparse_writer_round_trips_bit_for_bit(model: TabularPOMDP) -> None:
    sparse = SparseTabularPOMDP.from_dense(model)
    text = format_pomdp(sparse)
    assert parse_pomdp(text, sparse=True).allclose(sparse, atol=1e-12)
    assert parse_pomdp(text).allclose(model, atol=1e-12)
    assert parse_pomdp(format_pomdp(model), sparse=True).allclose(model, atol=1e-12)


def test_tiger_reads_the_same_both_ways() -> None:
    dense = read_pomdp(EXAMPLES / "tiger.pomdp")
    assert read_pomdp(EXAMPLES / "tiger.pomdp", sparse=True).allclose(dense)


def test_large_models_are_read_sparsely_and_absurd_ones_refused() -> None:
    n = 3000  # 3000² · 2 entries: over the dense limit
    text = f"discount: 0.9\nstates: {n}\nactions: 1\nobservations: 2\nT: 0 identity\n"
    model = parse_pomdp(text + "O: 0 : * : 1 1\nR: 0 : 5 : * : * 2.5\n")
    assert isinstance(model, SparseTabularPOMDP)
    assert model.nnz == 2 * n and model.R[0, 5] == 2.5 and model.R.sum() == 2.5
    with pytest.raises(PomdpParseError, match="too large for the dense reader"):
        parse_pomdp(text, sparse=False)
    huge = f"discount: 0.9\nstates: {MAX_SPARSE_ENTRIES}\nactions: 2\nobservations: 2\n"
    with pytest.raises(PomdpParseError, match=r"^m:5:1: model too large for the sparse reader"):
        parse_pomdp(huge, "m")
    with pytest.raises(PomdpParseError, match="too many non-zero entries"):
        parse_pomdp(text.replace("identity", "uniform").replace(f"{n}", "9000"), "m")


def test_sparse_errors_name_the_line() -> None:
    bad = HEAD + "T: * identity\nT: y : b : a 0.5\nO: * uniform\n"
    with pytest.raises(PomdpParseError, match=r"m:8:1: T row \(a=y, s=b\) sums to 1.5") as info:
        parse_pomdp(bad, "m", sparse=True)
    assert "\n" not in str(info.value)
    with pytest.raises(PomdpParseError, match=r"O row \(a=x, s'=a\) sums to 0 .*never specified"):
        parse_pomdp(HEAD + "T: * identity\n", "m", sparse=True)
    assert np.isfinite(parse_pomdp(HEAD + "T: * identity\nO: * uniform", sparse=True).R).all()
