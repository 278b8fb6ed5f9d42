"""Reader and writer for Cassandra's ``.pomdp`` format (pomdp-solve, pomdp.org).

The reader is a hand-written tokenizer and recursive-descent parser covering the whole grammar:

- preamble, in any order: ``discount: f``, ``values: reward|cost``, and ``states:``,
  ``actions:``, ``observations:`` each as a count or a list of names;
- ``start: <vector> | uniform | <state>``, ``start include: <states>``,
  ``start exclude: <states>`` (uniform over the included / non-excluded states);
- ``T: a : s : s' p``; ``T: a : s`` then a row, ``uniform`` or ``reset`` (the start
  distribution); ``T: a`` then a matrix, ``uniform`` or ``identity``;
- ``O: a : s' : o p``; ``O: a : s'`` then a row or ``uniform``; ``O: a`` then a matrix,
  ``uniform`` or ``identity`` (when |O| = |S|). O lines are indexed by the end state ``s'``;
- ``R: a : s : s' : o v``; ``R: a : s : s'`` then a row over ``o``; ``R: a : s`` then an
  ``S × O`` matrix.

Any index may be a name, a 0-based number or ``*``; ``#`` starts a comment; whitespace around
colons is free; later lines override earlier ones; unspecified entries are zero; ``values: cost``
negates the rewards. Numbers may be written ``1``, ``0.5``, ``.5``, ``5.``, ``1e-3``; rewards may
carry a sign. Every problem raises :class:`PomdpParseError` with a line and column.

Models with ``A·S·S·O`` up to :data:`MAX_DENSE_ENTRIES` are read densely: rewards are kept as
``R[a, s, s', o]`` while parsing and reduced to the expected ``R[a, s]`` of
:class:`~sapomdp.core.tabular.TabularPOMDP`. Larger ones (or any, with ``sparse=True``) are read
into a :class:`~sapomdp.core.sparse.SparseTabularPOMDP`: T and O rows are stored sparsely and the
R lines are replayed over the non-zero ``(s', o)`` of each ``(a, s)`` only
(:mod:`sapomdp.problems.cassandra_sparse`), so no ``(a, s, s', o)`` array is ever built. The writer
writes dense models as full matrices and sparse ones as one line per non-zero entry, both with the
reduced ``R[a, s]``, so read → write → read gives the same model.

Large files are almost all one-entry statements (``T: a : s : s' p``, ``O: a : s' : o p``,
``R: a : s : s' : o v``, one per line: RockSample(7,8) has 265 000). Tokens are made lazily, so
the parser reads only the preamble and ``start`` token by token; when the model is read sparsely
and every later line is such a statement, :mod:`sapomdp.problems.cassandra_bulk` reads them all
at once with one regular expression and array operations (the same model: tested on every
shipped file against the statement-by-statement parser, ``bulk=False``). Anything else —
another statement form, a statement over several lines, an index or number the bulk reader does
not take as is — and the whole body goes through the parser, which reports errors with their
line and column.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

import numpy as np

from sapomdp.core.belief import FloatArray
from sapomdp.core.sparse import SparseTabularPOMDP, TabularModel
from sapomdp.core.tabular import TabularModelError, TabularPOMDP
from sapomdp.errors import UserError
from sapomdp.problems.cassandra_bulk import bulk_statements
from sapomdp.problems.cassandra_sparse import (
    MAX_SPARSE_ENTRIES,
    RewardStatements,
    RowTable,
    TooLargeError,
    expected_rewards,
)

#: Largest ``A·S·S·O`` the dense reader accepts (the reward table is kept per (s, s', o) while
#: reading): 2**24 entries = 128 MiB of float64.
MAX_DENSE_ENTRIES = 2**24

KEYWORDS = frozenset(
    {"discount", "values", "states", "actions", "observations", "start", "include", "exclude"}
    | {"reward", "cost", "uniform", "identity", "reset"}
)

_PREAMBLE = ("discount", "values", "states", "actions", "observations")
_NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_\-]*")
_TOKEN_RE = re.compile(
    r"(?P<space>[ \t\r\f\v]+)|(?P<newline>\n)|(?P<comment>#[^\n]*)"
    r"|(?P<number>[+-]?(?:\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?))"
    r"|(?P<name>[A-Za-z][A-Za-z0-9_\-]*)|(?P<colon>:)|(?P<star>\*)"
)


class PomdpParseError(UserError):
    """A ``.pomdp`` file is malformed; the message is ``source:line:column: what was expected``."""

    def __init__(self, source: str, line: int, column: int, message: str) -> None:
        super().__init__(f"{source}:{line}:{column}: {message}")
        self.source = source
        self.line = line
        self.column = column


class Kind(Enum):
    NUMBER = "number"
    NAME = "name"
    COLON = "':'"
    STAR = "'*'"
    END = "end of file"


@dataclass(frozen=True)
class Token:
    kind: Kind
    text: str
    line: int
    column: int
    offset: int  #: character offset of the token in the text

    @property
    def is_int(self) -> bool:
        return self.kind is Kind.NUMBER and self.text.lstrip("+-").isdigit()

    @property
    def int_value(self) -> int:
        """The value of an integer token, saturated at 2**62 (so a huge count is just too big)."""
        digits = self.text.lstrip("+-")
        return int(digits) if len(digits) <= 18 else 2**62

    def describe(self) -> str:
        return "end of file" if self.kind is Kind.END else repr(self.text)


def tokenize(text: str, source: str = "<string>") -> Iterator[Token]:
    """Split ``text`` into tokens; raises :class:`PomdpParseError` at the first bad character."""
    line, line_start, pos = 1, 0, 0
    while pos < len(text):
        match = _TOKEN_RE.match(text, pos)
        column = pos - line_start + 1
        if match is None:
            raise PomdpParseError(source, line, column, f"unexpected character {text[pos]!r}")
        group = match.lastgroup
        end = match.end()
        if group == "newline":
            line, line_start = line + 1, end
        elif group == "number" and end < len(text) and _NAME_RE.match(text[end]):
            raise PomdpParseError(source, line, column, f"malformed number {text[pos : end + 1]!r}")
        elif group in ("number", "name", "colon", "star"):
            yield Token(_KINDS[group], match.group(), line, column, pos)
        pos = end
    yield Token(Kind.END, "", line, len(text) - line_start + 1, len(text))


_KINDS = {"number": Kind.NUMBER, "name": Kind.NAME, "colon": Kind.COLON, "star": Kind.STAR}


class _Parser:
    def __init__(
        self, text: str, source: str, sparse: bool | None = None, bulk: bool = True
    ) -> None:
        self.source = source
        self.sparse = sparse
        self.text = text
        self.bulk = bulk
        self._stream = tokenize(text, source)
        self.tokens: list[Token] = []  # made on demand (peek)
        self.pos = 0
        self.discount: float | None = None
        self.cost = False
        self.names: dict[str, list[str] | None] = {}
        self.counts: dict[str, int] = {}

    # --- token helpers -----------------------------------------------------------------------
    def peek(self, ahead: int = 0) -> Token:
        want = self.pos + ahead
        while want >= len(self.tokens) and not (self.tokens and self.tokens[-1].kind is Kind.END):
            self.tokens.append(next(self._stream))
        return self.tokens[min(want, len(self.tokens) - 1)]

    def next(self) -> Token:
        tok = self.peek()
        if tok.kind is not Kind.END:
            self.pos += 1
        return tok

    def error(self, tok: Token, message: str) -> PomdpParseError:
        return PomdpParseError(self.source, tok.line, tok.column, message)

    def expect(self, kind: Kind, what: str) -> Token:
        tok = self.next()
        if tok.kind is not kind:
            raise self.error(tok, f"expected {what}, found {tok.describe()}")
        return tok

    def at_keyword(self, word: str) -> bool:
        tok = self.peek()
        return tok.kind is Kind.NAME and tok.text == word

    def number(self, what: str, signed: bool = True) -> float:
        tok = self.next()
        if tok.kind is not Kind.NUMBER:
            raise self.error(tok, f"expected {what}, found {tok.describe()}")
        value = float(tok.text)
        if not np.isfinite(value):
            raise self.error(tok, f"{what} {tok.text} is not a finite number")
        if not signed and tok.text[0] in "+-":
            raise self.error(tok, f"{what} must be written without a sign, found {tok.text}")
        return value

    def prob(self, what: str) -> float:
        tok = self.peek()
        value = self.number(what, signed=False)
        if value > 1.0:
            raise self.error(tok, f"{what} must be in [0, 1], found {tok.text}")
        return value

    # --- preamble ----------------------------------------------------------------------------
    def parse(self) -> TabularModel:
        while self.peek().text in _PREAMBLE and self.peek(1).kind is Kind.COLON:
            self.preamble_item()
        for what in ("states", "actions", "observations"):
            if what not in self.counts:
                raise self.error(self.peek(), f"expected '{what}:' in the preamble before this")
        if self.discount is None:
            raise self.error(self.peek(), "expected 'discount:' in the preamble before this")
        n_a, n_s, n_o = self.counts["actions"], self.counts["states"], self.counts["observations"]
        too_big = n_a * n_s * n_s * n_o > MAX_DENSE_ENTRIES
        if self.sparse is False and too_big:
            raise self.error(
                self.peek(), f"model too large for the dense reader ({n_a}·{n_s}²·{n_o} entries)"
            )
        if max(n_a * n_s, n_s * n_o) > MAX_SPARSE_ENTRIES:
            raise self.error(
                self.peek(),
                f"model too large for the sparse reader ({n_a} actions, {n_s} states, "
                f"{n_o} observations)",
            )
        self.sparse = too_big if self.sparse is None else self.sparse
        self.start = np.full(n_s, 1.0 / n_s)
        self.start_line = 0
        if self.at_keyword("start"):
            self.start_spec()
        self.T: FloatArray | RowTable
        self.O: FloatArray | RowTable
        self.R: FloatArray | RewardStatements
        if self.sparse:
            self.T, self.O = RowTable(n_a, n_s, n_s), RowTable(n_a, n_s, n_o)
            self.R = RewardStatements()
        else:
            self.T = np.zeros((n_a, n_s, n_s))
            self.O = np.zeros((n_a, n_s, n_o))
            self.R = np.zeros((n_a, n_s, n_s, n_o))
        self.t_line = np.zeros((n_a, n_s), dtype=int)
        self.o_line = np.zeros((n_a, n_s), dtype=int)
        if self.sparse and self.bulk:
            model = self.bulk_body()
            if model is not None:
                return model
        while self.peek().kind is not Kind.END:
            self.param_spec()
        return self.build()

    def bulk_body(self) -> TabularModel | None:
        """The model from the body read at once (:mod:`sapomdp.problems.cassandra_bulk`), or
        ``None`` when the body is not all one-line, one-entry statements or the model it gives
        is invalid (then the parser reads it and reports where)."""
        body = bulk_statements(
            self.text[self.peek().offset :],
            {what: self.counts[what] for what in ("actions", "states", "observations")},
            {what: self.names[what] for what in ("actions", "states", "observations")},
        )
        if body is None:
            return None
        t, o, statements = body
        assert self.discount is not None
        try:
            reward = expected_rewards(statements, t, o, self.counts["states"])
            return SparseTabularPOMDP.from_matrices(
                t, o, -reward if self.cost else reward, self.discount, self.start,
                state_labels=self.names["states"], action_labels=self.names["actions"],
                observation_labels=self.names["observations"],
            )  # fmt: skip
        except (TabularModelError, TooLargeError):
            return None

    def preamble_item(self) -> None:
        key = self.next()
        self.expect(Kind.COLON, "':'")
        if key.text == "discount":
            tok = self.peek()
            value = self.number("a discount factor", signed=False)
            if value > 1.0:
                raise self.error(tok, f"discount must be in [0, 1], found {tok.text}")
            self.discount = value
        elif key.text == "values":
            tok = self.expect(Kind.NAME, "'reward' or 'cost'")
            if tok.text not in ("reward", "cost"):
                raise self.error(tok, f"expected 'reward' or 'cost', found {tok.describe()}")
            self.cost = tok.text == "cost"
        else:
            self.counts[key.text], self.names[key.text] = self.count_or_names(key.text)

    def count_or_names(self, what: str) -> tuple[int, list[str] | None]:
        tok = self.peek()
        if tok.kind is Kind.NUMBER:
            self.next()
            if not tok.is_int or tok.int_value < 1 or tok.text[0] in "+-":
                raise self.error(tok, f"expected a positive integer count of {what}")
            return tok.int_value, None
        names: list[str] = []
        while self.peek().kind is Kind.NAME and self.peek(1).kind is not Kind.COLON:
            if self.peek().text == "start" and self.peek(1).text in ("include", "exclude"):
                break
            name = self.next()
            if name.text in names:
                raise self.error(name, f"duplicate name {name.text!r} in the {what} list")
            names.append(name.text)
        if not names:
            raise self.error(self.peek(), f"expected a count or a list of names for {what}")
        return len(names), names

    def start_spec(self) -> None:
        key = self.next()
        self.start_line = key.line
        n_s = self.counts["states"]
        if self.at_keyword("include") or self.at_keyword("exclude"):
            mode = self.next().text
            self.expect(Kind.COLON, "':'")
            chosen = np.zeros(n_s, dtype=bool)
            while (
                self.peek().kind in (Kind.NAME, Kind.NUMBER) and self.peek(1).kind is not Kind.COLON
            ):
                chosen[self.index("states")] = True
            if not chosen.any():
                raise self.error(self.peek(), "expected a list of states")
            support = chosen if mode == "include" else ~chosen
            if not support.any():
                raise self.error(key, "start exclude: excludes every state")
            self.start = support / support.sum()
            return
        self.expect(Kind.COLON, "':'")
        tok = self.peek()
        if tok.kind is Kind.NAME and tok.text == "uniform":
            self.next()
            return
        # A number starts a vector unless it is the lone index of a single start state.
        lone_index = tok.is_int and (
            self.peek(1).kind is not Kind.NUMBER if n_s > 1 else tok.text == "0"
        )
        if tok.kind is Kind.NUMBER and not lone_index:
            self.start = np.array([self.prob("a start probability") for _ in range(n_s)])
        elif tok.kind in (Kind.NAME, Kind.NUMBER):
            self.start = np.zeros(n_s)
            self.start[self.index("states")] = 1.0
        else:
            raise self.error(tok, "expected a start vector, 'uniform' or a state")

    # --- indices -----------------------------------------------------------------------------
    def index(self, what: str, star: bool = False) -> slice | int:
        """An index into the ``what`` list (``states``, ``actions`` or ``observations``)."""
        tok = self.next()
        n = self.counts[what]
        label = what[:-1]
        if tok.kind is Kind.STAR and star:
            return slice(None)
        if tok.kind is Kind.NUMBER and tok.is_int and tok.text[0] not in "+-":
            if tok.int_value >= n:
                raise self.error(tok, f"{label} index {tok.text} out of range (there are {n})")
            return tok.int_value
        names = self.names[what]
        if tok.kind is Kind.NAME and names is not None and tok.text in names:
            return names.index(tok.text)
        choices = "a 0-based index" + (", a name" if names else "") + (" or '*'" if star else "")
        raise self.error(tok, f"expected a {label} ({choices}), found {tok.describe()}")

    def colon_then(self) -> bool:
        if self.peek().kind is Kind.COLON:
            self.next()
            return True
        return False

    # --- T / O / R ---------------------------------------------------------------------------
    def param_spec(self) -> None:
        tok = self.next()
        if tok.kind is not Kind.NAME or tok.text not in ("T", "O", "R"):
            raise self.error(tok, f"expected 'T:', 'O:' or 'R:', found {tok.describe()}")
        self.expect(Kind.COLON, "':' after " + tok.text)
        line = tok.line
        a = self.index("actions", star=True)
        try:
            if tok.text == "T":
                self.trans_spec(a, line)
            elif tok.text == "O":
                self.obs_spec(a, line)
            else:
                self.reward_spec(a)
        except TooLargeError as exc:
            raise self.error(tok, str(exc)) from exc

    def matrix(self, rows: int, cols: int, what: str, prob: bool) -> FloatArray:
        out = np.empty((rows, cols))
        for i in range(rows):
            for j in range(cols):
                label = f"{what} entry ({i}, {j})" if rows > 1 else f"{what} entry {j}"
                out[i, j] = self.prob(label) if prob else self.number(label)
        return out

    def keyword(self, allowed: tuple[str, ...]) -> str | None:
        tok = self.peek()
        if tok.kind is Kind.NAME and tok.text in KEYWORDS:
            if tok.text not in allowed:
                raise self.error(tok, f"expected {' or '.join(allowed)} or numbers here")
            self.next()
            return tok.text
        return None

    def trans_spec(self, a: slice | int, line: int) -> None:
        n_s = self.counts["states"]
        if not self.colon_then():
            word = self.keyword(("uniform", "identity"))
            if word == "uniform":
                self.T[a] = 1.0 / n_s
            elif word == "identity":
                if isinstance(self.T, RowTable):
                    self.T.identity(a)
                else:
                    self.T[a] = np.eye(n_s)
            else:
                self.T[a] = self.matrix(n_s, n_s, "T matrix", prob=True)
            self.t_line[a] = line
            return
        s = self.index("states", star=True)
        if self.colon_then():
            s2 = self.index("states", star=True)
            self.T[a, s, s2] = self.prob("a transition probability")
        else:
            word = self.keyword(("uniform", "reset"))
            if word == "uniform":
                self.T[a, s] = 1.0 / n_s
            elif word == "reset":
                self.T[a, s] = self.start
            else:
                self.T[a, s] = self.matrix(1, n_s, "T row", prob=True)[0]
        self.t_line[a, s] = line

    def obs_spec(self, a: slice | int, line: int) -> None:
        n_s, n_o = self.counts["states"], self.counts["observations"]
        if not self.colon_then():
            word = self.keyword(("uniform", "identity"))
            if word == "uniform":
                self.O[a] = 1.0 / n_o
            elif word == "identity":
                if n_o != n_s:
                    raise self.error(self.tokens[self.pos - 1], "identity O needs |O| = |S|")
                if isinstance(self.O, RowTable):
                    self.O.identity(a)
                else:
                    self.O[a] = np.eye(n_s)
            else:
                self.O[a] = self.matrix(n_s, n_o, "O matrix", prob=True)
            self.o_line[a] = line
            return
        s2 = self.index("states", star=True)
        if self.colon_then():
            o = self.index("observations", star=True)
            self.O[a, s2, o] = self.prob("an observation probability")
        elif self.keyword(("uniform",)) == "uniform":
            self.O[a, s2] = 1.0 / n_o
        else:
            self.O[a, s2] = self.matrix(1, n_o, "O row", prob=True)[0]
        self.o_line[a, s2] = line

    def reward_spec(self, a: slice | int) -> None:
        n_s, n_o = self.counts["states"], self.counts["observations"]
        self.expect(Kind.COLON, "':' and a start state (R lines name at least a and s)")
        s = self.index("states", star=True)
        if not self.colon_then():
            self.R[a, s] = self.matrix(n_s, n_o, "R matrix", prob=False)
            return
        s2 = self.index("states", star=True)
        if not self.colon_then():
            self.R[a, s, s2] = self.matrix(1, n_o, "R row", prob=False)[0]
            return
        o = self.index("observations", star=True)
        self.R[a, s, s2, o] = self.number("a reward value")

    # --- model -------------------------------------------------------------------------------
    def build(self) -> TabularModel:
        assert self.discount is not None
        labels = {
            "state_labels": self.names["states"],
            "action_labels": self.names["actions"],
            "observation_labels": self.names["observations"],
        }
        try:
            if isinstance(self.T, RowTable):
                assert isinstance(self.O, RowTable) and isinstance(self.R, RewardStatements)
                t, o = self.T.matrices(), self.O.matrices()
                try:
                    reward = expected_rewards(self.R, t, o, self.counts["states"])
                except TooLargeError as exc:
                    raise self.error(self.peek(), str(exc)) from exc
                return SparseTabularPOMDP.from_matrices(
                    t, o, -reward if self.cost else reward, self.discount, self.start, **labels
                )
            assert isinstance(self.O, np.ndarray) and isinstance(self.R, np.ndarray)
            reward = np.einsum("ast,ato,asto->as", self.T, self.O, self.R)
            return TabularPOMDP.from_arrays(
                self.T,
                self.O,
                -reward if self.cost else reward,
                self.discount,
                self.start,
                **labels,
            )
        except TabularModelError as exc:
            lines = {"T": self.t_line, "O": self.o_line}.get(exc.table)
            row = len(exc.index) == 2
            line = int(lines[exc.index]) if lines is not None and row else self.start_line
            where = f"line {line}" if line else "never specified"
            end = self.peek()
            raise PomdpParseError(
                self.source, line or end.line, 1 if line else end.column, f"{exc} ({where})"
            ) from exc


def parse_pomdp(
    text: str, source: str = "<string>", sparse: bool | None = None, bulk: bool = True
) -> TabularModel:
    """Parse the text of a ``.pomdp`` file; ``source`` names it in error messages. ``sparse``:
    ``None`` reads densely up to :data:`MAX_DENSE_ENTRIES` and sparsely above; ``True`` or
    ``False`` forces the form (a dense read of a too-large model is refused). ``bulk=False``
    reads every statement with the parser (the reference the bulk reader is tested against)."""
    return _Parser(text, source, sparse, bulk).parse()


def read_pomdp(path: str | Path, sparse: bool | None = None) -> TabularModel:
    """Read a ``.pomdp`` file (``sparse`` as in :func:`parse_pomdp`). Missing or undecodable
    files raise :class:`UserError`."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"cannot read {path}: {exc}") from exc
    return parse_pomdp(text, str(path), sparse)


def _names_or_count(labels: tuple[str, ...]) -> str:
    if labels == tuple(str(i) for i in range(len(labels))):
        return str(len(labels))
    if all(_NAME_RE.fullmatch(x) and x not in KEYWORDS for x in labels):
        return " ".join(labels)
    return str(len(labels))


def _row(values: FloatArray) -> str:
    return " ".join(repr(float(v)) for v in values)


def _preamble(model: TabularModel) -> list[str]:
    return [
        f"discount: {model.discount!r}",
        "values: reward",
        f"states: {_names_or_count(model.state_labels)}",
        f"actions: {_names_or_count(model.action_labels)}",
        f"observations: {_names_or_count(model.observation_labels)}",
        f"start: {_row(model.initial)}",
        "",
    ]


def _sparse_tables(model: SparseTabularPOMDP) -> list[str]:
    """``T: a identity`` or one ``T: a : s : s' p`` line per non-zero; ``O: a : * : o p`` when
    every row of ``O[a]`` is the same, else one ``O: a : s' : o p`` line per non-zero."""
    lines: list[str] = []
    n_s = model.n_states
    for a, t in enumerate(model.T):
        if t.nnz == n_s and np.array_equal(t.indices, np.arange(n_s)) and (t.data == 1.0).all():
            lines.append(f"T: {a} identity")
            continue
        rows = np.repeat(np.arange(n_s), np.diff(t.indptr))
        lines.extend(
            f"T: {a} : {s} : {s2} {p!r}"
            for s, s2, p in zip(rows.tolist(), t.indices.tolist(), t.data.tolist(), strict=True)
        )
    for a, o in enumerate(model.O):
        k = int(o.indptr[1])
        if o.nnz == k * n_s:
            idx, val = o.indices.reshape(n_s, k), o.data.reshape(n_s, k)
            if (idx == idx[0]).all() and (val == val[0]).all():
                lines.extend(
                    f"O: {a} : * : {j} {p!r}"
                    for j, p in zip(idx[0].tolist(), val[0].tolist(), strict=True)
                )
                continue
        rows = np.repeat(np.arange(n_s), np.diff(o.indptr))
        lines.extend(
            f"O: {a} : {s2} : {j} {p!r}"
            for s2, j, p in zip(rows.tolist(), o.indices.tolist(), o.data.tolist(), strict=True)
        )
    return lines


def format_pomdp(model: TabularModel) -> str:
    """The model as ``.pomdp`` text and one ``R: a : s : * : *`` line per non-zero expected
    reward. A dense model gets full T and O matrices per action; a sparse one one line per non-zero
    entry (``identity`` and ``*`` where a whole matrix allows). Floats are written with ``repr``, so
    reading the text back gives bit-identical arrays. Labels that are not valid identifiers are
    replaced by counts; terminal flags have no representation in the format and are dropped."""
    lines = _preamble(model)
    if isinstance(model, SparseTabularPOMDP):
        lines.extend(_sparse_tables(model))
        lines.append("")
    else:
        for a in range(model.n_actions):
            lines.append(f"T: {a}")
            lines.extend(_row(row) for row in model.T[a])
            lines.append("")
        for a in range(model.n_actions):
            lines.append(f"O: {a}")
            lines.extend(_row(row) for row in model.O[a])
            lines.append("")
    for a, s in zip(*np.nonzero(model.R), strict=True):
        lines.append(f"R: {a} : {s} : * : * {model.R[a, s]!r}")
    return "\n".join(lines) + "\n"


def write_pomdp(model: TabularModel, path: str | Path) -> None:
    """Write ``model`` to ``path`` in the ``.pomdp`` format (see :func:`format_pomdp`)."""
    Path(path).write_text(format_pomdp(model), encoding="utf-8")
