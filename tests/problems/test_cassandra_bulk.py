"""The bulk body reader of ``.pomdp`` files: the same models as the statement-by-statement
parser (``bulk=False``), and the parser's one-line errors when it hands a body back."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sapomdp.core.sparse import SparseTabularPOMDP, TabularModel
from sapomdp.problems.cassandra import PomdpParseError, parse_pomdp
from sapomdp.problems.cassandra_bulk import bulk_statements

ROOT = Path(__file__).parents[2]
EXAMPLES = ROOT / "examples" / "problems"

HEAD = """discount: 0.9
values: reward
states: a b c d
actions: x y z
observations: o1 o2 o3
start: 0.25 0.25 0.25 0.25
"""
COUNTS = {"actions": 3, "states": 4, "observations": 3}
NAMES = {"actions": ["x", "y", "z"], "states": ["a", "b", "c", "d"], "observations": None}


def assert_same_model(fast: TabularModel, reference: TabularModel) -> None:
    """Equal in every table, entry order of the CSR rows included (the compiled models
    sample rows in that order)."""
    assert type(fast) is type(reference)
    assert fast.discount == reference.discount
    for name in ("state_labels", "action_labels", "observation_labels"):
        assert getattr(fast, name) == getattr(reference, name)
    np.testing.assert_array_equal(fast.R, reference.R)
    np.testing.assert_array_equal(fast.initial, reference.initial)
    np.testing.assert_array_equal(fast.terminal, reference.terminal)
    if isinstance(fast, SparseTabularPOMDP):
        assert isinstance(reference, SparseTabularPOMDP)
        for mine, theirs in zip([*fast.T, *fast.O], [*reference.T, *reference.O], strict=True):
            np.testing.assert_array_equal(mine.indptr, theirs.indptr)
            np.testing.assert_array_equal(mine.indices, theirs.indices)
            np.testing.assert_array_equal(mine.data, theirs.data)
    else:
        np.testing.assert_array_equal(fast.T, reference.T)
        np.testing.assert_array_equal(fast.O, reference.O)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.pomdp")), ids=lambda p: p.name)
def test_every_shipped_file_reads_to_the_parsers_model(path: Path) -> None:
    text = path.read_text()
    model = parse_pomdp(text, path.name)
    assert_same_model(model, parse_pomdp(text, path.name, bulk=False))
    if not isinstance(model, SparseTabularPOMDP):  # the bulk path on the small ones too
        sparse = parse_pomdp(text, path.name, sparse=True)
        assert_same_model(sparse, parse_pomdp(text, path.name, sparse=True, bulk=False))


@pytest.mark.parametrize("name", ["tag.pomdp", "rocksample_7_8.pomdp"])
def test_the_large_files_take_the_bulk_path(name: str) -> None:
    text = (EXAMPLES / name).read_text()
    model = parse_pomdp(text, name)
    counts = {
        "actions": model.n_actions, "states": model.n_states,
        "observations": model.n_observations,
    }  # fmt: skip
    labels = {
        "actions": model.action_labels, "states": model.state_labels,
        "observations": model.observation_labels,
    }  # fmt: skip
    tables = bulk_statements(text[text.index("\nT") + 1 :], counts, labels)
    assert tables is not None
    t, o, rewards = tables
    assert len(t) == len(o) == model.n_actions and rewards.lines


def _index(draw: st.DrawFn, names: list[str] | None, n: int, star: bool = True) -> str:
    choice = draw(st.integers(-1 if star else 0, n - 1))
    if choice < 0:
        return "*"
    if names is not None and draw(st.booleans()):
        return names[choice]
    return str(choice)


@st.composite
def bodies(draw: st.DrawFn) -> str:
    """A body of one-line statements that keeps every row a distribution: whole-table
    resets, rows moved to one column (cleared by a '*' zero, then set), R entries with stars,
    comments and blank lines, in any order."""
    lines = ["T: * identity", "O: * uniform"]
    for _ in range(draw(st.integers(0, 12))):
        kind = draw(st.sampled_from(["T-row", "O-row", "T-table", "O-table", "R", "note"]))
        a = _index(draw, NAMES["actions"], 3)
        if kind == "T-row":
            s, s2 = _index(draw, NAMES["states"], 4), _index(draw, NAMES["states"], 4, star=False)
            lines += [f"T: {a} : {s} : * 0", f"T:{a}:{s}:{s2}   1.0"]
        elif kind == "O-row":
            s2, o = _index(draw, NAMES["states"], 4), _index(draw, None, 3, star=False)
            lines += [f"O : {a} : {s2} : * 0.0", f"O: {a} : {s2} : {o} 1 # sure"]
        elif kind == "T-table":
            lines.append(f"T: {a} {draw(st.sampled_from(['identity', 'uniform']))}")
        elif kind == "O-table":
            lines.append(f"O: {a} uniform")
        elif kind == "R":
            s, s2 = _index(draw, NAMES["states"], 4), _index(draw, NAMES["states"], 4)
            o = _index(draw, None, 3)
            value = draw(st.sampled_from(["-1", "2.5", "+3", ".5", "1e1", "-0.25E-1"]))
            lines.append(f"R: {a} : {s} : {s2} : {o} {value}")
        else:
            lines.append(draw(st.sampled_from(["", "# a comment", "   "])))
    return "\n".join(lines) + "\n"


@settings(max_examples=150)
@given(bodies())
def test_bulk_reading_matches_the_parser_statement_for_statement(body: str) -> None:
    text = HEAD + body
    assert bulk_statements(body, COUNTS, NAMES) is not None
    assert_same_model(parse_pomdp(text, sparse=True), parse_pomdp(text, sparse=True, bulk=False))


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("T: x : a : b 1.5", r"m:\d+:\d+: a transition probability must be in \[0, 1\]"),
        ("T: x : a : e 1", r"m:\d+:\d+: expected a state .* found 'e'"),
        ("O: x : a : 3 1", r"m:\d+:\d+: observation index 3 out of range"),
        ("T: x : a : b -0.5", r"m:\d+:\d+: .* without a sign"),
        ("T: x : a : b 1\n0.5", r"m:\d+:\d+: expected 'T:', 'O:' or 'R:'"),
        ("T: x : a : b 0.5", r"m:\d+:1: T row \(a=x, s=a\) sums to 0.5"),
    ],
)
def test_malformed_bodies_get_the_parsers_error(line: str, message: str) -> None:
    text = HEAD + "T: * identity\nO: * uniform\nT: x : a : * 0\n" + line + "\n"
    with pytest.raises(PomdpParseError, match=message) as fast:
        parse_pomdp(text, "m", sparse=True)
    with pytest.raises(PomdpParseError) as reference:
        parse_pomdp(text, "m", sparse=True, bulk=False)
    assert str(fast.value) == str(reference.value) and "\n" not in str(fast.value)


def test_a_malformed_large_file_is_one_line_and_exit_2(tmp_path: Path) -> None:
    text = (EXAMPLES / "tag.pomdp").read_text()
    bad = tmp_path / "tag_bad.pomdp"
    bad.write_text(text + "T: 0 : 0 : 300 1.5\n")
    proc = subprocess.run(
        [sys.executable, "-m", "sapomdp.cli", "solve", str(bad)],
        capture_output=True, text=True, timeout=300,
        env={"PYTHONPATH": str(ROOT / "src"), "PATH": str(Path(sys.executable).parent)},
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "tag_bad.pomdp:" in lines[0] and "must be in [0, 1]" in lines[0]
    assert "Traceback" not in proc.stderr
