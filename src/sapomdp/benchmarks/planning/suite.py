"""Benchmark suites: a sweep over families × operators × methods whose methods are compared
**paired**, episode by episode on the same layouts, with the targets they are meant to meet.

A suite (``configs/benchmarks/NAME.toml``) is a sweep spec (:mod:`sapomdp.experiments.spec`:
``scenario``, ``repetitions``, ``seed``, ``[set]``, ``[grid]``) with two more tables::

    [methods]                                     # what is compared: named override sets
    "pomcp/ignore" = { "planner.kind" = "pomcp", "belief.silence" = "ignore" }
    "hindsight/ignore" = { "planner.kind" = "hindsight", "belief.silence" = "ignore" }
    "teleop" = { "planner.kind" = "teleop" }

    [compare]
    pairs = [["pomcp/ignore", "hindsight/ignore"], ["pomcp/ignore", "teleop"]]

    [targets]                                     # optional
    never_worse = [["pomcp/ignore", "hindsight/ignore"]]  # A's success >= B's in every cell
                                                          # (point estimate), no significant
                                                          # shortfall (exact McNemar p < 0.05)
    better = [["pomcp/ignore", "hindsight/ignore"]]       # some cell where A has significantly
                                                          # fewer wrong grasps or inputs
    [[targets.matched]]                           # A against the model matched to the operator:
    method = "pomcp/adaptive"                     # inputs <= 1.1 × the reference's mean and
    reference = "pomcp/ignore"                    # <= teleop's, success >= the reference's
    teleop = "teleop/ignore"
    when = { "operator.kind" = "switching" }      # the cells it applies to

The ``[grid]`` keys (``scenario``, ``operator.kind``, ...) make the cells; every method runs in
every cell (the sweep's grid gets a ``method`` key whose values are the methods' names). Every
episode is a sweep episode (resumable, ``--backend ray``; the same seed gives the same layout
for every method, so the methods meet the same tables). Budgets must be simulation
counts (``planner.budget_seconds = 0``), so the results do not depend on the machine.
When a scenario has several cells (one per operator, ...), the report also pools them into
its **family** (:func:`analyze_families`: the pairs matched by cell and seed) and checks
``better`` there too. Statistics: :mod:`sapomdp.experiments.paired`.
"""

from __future__ import annotations

import dataclasses
import math
import platform
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, TypeVar

from sapomdp.config.scenarios import check_key
from sapomdp.errors import UserError
from sapomdp.experiments.paired import (
    BinaryComparison,
    NumericComparison,
    compare_binary,
    compare_numeric,
    holm,
)
from sapomdp.experiments.results import Results, Row
from sapomdp.experiments.spec import SCENARIO_KEY, SweepSpec, format_value, spec_from_mapping
from sapomdp.experiments.stats import Interval, mean_interval, wilson_interval
from sapomdp.resources import ConfigKind, resolve_config

#: Significance level of every test and target, two-sided.
ALPHA = 0.05
#: ``matched`` target: the method's mean inputs at most this times the reference's.
MATCHED_INPUT_RATIO = 1.1
BINARY_METRICS = ("success", "wrong_grasp")
NUMERIC_METRICS = ("operator_inputs", "time_to_goal_s")

Pair = tuple[str, str]
#: What pairs two methods' episodes: the seed in a cell; the cell and the seed in a family.
FamilyKey = tuple[tuple[str, ...], int]
PairKey = TypeVar("PairKey", int, FamilyKey)


@dataclass(frozen=True)
class MatchedTarget:
    """``method`` against ``reference`` (and ``teleop``) in the cells matching ``when``."""

    method: str
    reference: str
    teleop: str
    when: dict[str, str]


#: The grid key (and results column) holding the method's name.
METHOD_KEY = "method"


@dataclass(frozen=True)
class Suite:
    """A parsed, checked benchmark suite."""

    spec: SweepSpec  #: its grid ends with :data:`METHOD_KEY` (the methods' names)
    methods: dict[str, dict[str, Any]]  #: name → ``{"section.key": value}``
    pairs: tuple[Pair, ...]
    never_worse: tuple[Pair, ...] = ()
    better: tuple[Pair, ...] = ()
    matched: tuple[MatchedTarget, ...] = ()

    @property
    def cell_keys(self) -> tuple[str, ...]:
        """The swept keys that make a cell: ``scenario``, ``operator.kind``, ..."""
        return tuple(k for k in self.spec.swept_keys if k != METHOD_KEY)

    def method_labels(self) -> tuple[str, ...]:
        """The methods' names, in file order."""
        return tuple(self.methods)


def _pairs(value: Any, where: str, labels: Sequence[str]) -> tuple[Pair, ...]:
    if not isinstance(value, list) or not all(
        isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p) for p in value
    ):
        raise UserError(f'{where} must be a list of ["A", "B"] method pairs')
    for p in value:
        for x in p:
            if x not in labels:
                raise UserError(f"{where}: {x!r} is not a method; one of {', '.join(labels)}")
    return tuple((p[0], p[1]) for p in value)


def _matched(value: Any, labels: Sequence[str], cell_keys: Sequence[str]) -> MatchedTarget:
    where = "[[targets.matched]]"
    if not isinstance(value, Mapping):
        raise UserError(f"{where} must be a table")
    keys = ("method", "reference", "teleop", "when")
    unknown = sorted(set(value) - set(keys))
    if unknown:
        raise UserError(f"{where}: unknown key {unknown[0]!r}; valid: {', '.join(keys)}")
    names = []
    for key in keys[:3]:
        v = value.get(key)
        if v not in labels:
            raise UserError(f"{where} {key} = {v!r} is not a method; one of {', '.join(labels)}")
        names.append(str(v))
    when = value.get("when", {})
    if not isinstance(when, Mapping) or not all(isinstance(v, str) for v in when.values()):
        raise UserError(f'{where} when must be a table of "key" = "value"')
    for k in when:
        if k not in cell_keys:
            raise UserError(f"{where} when: {k!r} is not a cell key; one of {', '.join(cell_keys)}")
    return MatchedTarget(names[0], names[1], names[2], dict(when))


def _methods(value: Any, spec: SweepSpec) -> dict[str, dict[str, Any]]:
    if not isinstance(value, Mapping) or not value:
        raise UserError('the suite needs a [methods] table: "name" = { "section.key" = value }')
    out: dict[str, dict[str, Any]] = {}
    for name, overrides in value.items():
        if not isinstance(overrides, Mapping):
            raise UserError(f'[methods] {name!r} must be a table of "section.key" = value')
        for key in overrides:
            check_key(key, f"[methods] {name!r}")
            if key in spec.grid:
                raise UserError(f"[methods] {name!r}: key {key!r} is also in [grid]")
        out[str(name)] = dict(overrides)
    return out


def suite_from_mapping(raw: Mapping[str, Any], path: Path) -> Suite:
    """Check a parsed suite (see the module docstring)."""
    table = dict(raw)
    methods_raw = table.pop("methods", None)
    compare = table.pop("compare", None)
    targets = table.pop("targets", {})
    spec = spec_from_mapping(table, path)
    if spec.random:
        raise UserError("a suite is a [grid] only ([random] configurations cannot be paired)")
    if METHOD_KEY in spec.grid:
        raise UserError(f"[grid] must not have a {METHOD_KEY!r} key: name methods in [methods]")
    methods = _methods(methods_raw, spec)
    spec = dataclasses.replace(
        spec,
        grid={**spec.grid, METHOD_KEY: tuple(methods)},
        bundles={METHOD_KEY: methods},
    )
    labels = tuple(methods)
    if not isinstance(compare, Mapping):
        raise UserError("the suite needs a [compare] table with pairs")
    unknown = sorted(set(compare) - {"pairs"})
    if unknown:
        raise UserError(f"[compare]: unknown key {unknown[0]!r}; valid: pairs")
    pairs = _pairs(compare.get("pairs"), "[compare] pairs", labels)
    if not isinstance(targets, Mapping):
        raise UserError("targets must be a table ([targets])")
    unknown = sorted(set(targets) - {"never_worse", "better", "matched"})
    if unknown:
        raise UserError(
            f"[targets]: unknown key {unknown[0]!r}; valid: never_worse, better, matched"
        )
    never_worse = _pairs(targets.get("never_worse", []), "[targets] never_worse", labels)
    better = _pairs(targets.get("better", []), "[targets] better", labels)
    matched_raw = targets.get("matched", [])
    if not isinstance(matched_raw, list):
        raise UserError("[[targets.matched]] must be an array of tables")
    cell_keys = tuple(k for k in spec.swept_keys if k != METHOD_KEY)
    matched = tuple(_matched(m, labels, cell_keys) for m in matched_raw)
    all_pairs = tuple(dict.fromkeys((*pairs, *never_worse, *better)))
    return Suite(spec, methods, all_pairs, never_worse, better, matched)


def load_suite(path: str | Path) -> Suite:
    """Read and check a suite: a path or a shipped name (``configs/benchmarks/NAME.toml``)."""
    p = resolve_config(path, ConfigKind.BENCHMARKS)
    try:
        raw = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"benchmark suite {p} is not valid TOML: {exc}") from None
    return suite_from_mapping(raw, p)


# ---------------------------------------------------------------------------------- analysis


def _cell_value(row: Row, key: str) -> str:
    return row[SCENARIO_KEY] if key == SCENARIO_KEY else row[key]


def _cells(results: Results, suite: Suite) -> dict[tuple[str, ...], dict[str, dict[int, Row]]]:
    """Rows by cell, then method, then seed."""
    out: dict[tuple[str, ...], dict[str, dict[int, Row]]] = {}
    for row in results.rows:
        cell = tuple(_cell_value(row, k) for k in suite.cell_keys)
        method = row[METHOD_KEY]
        out.setdefault(cell, {}).setdefault(method, {})[int(row["seed"])] = row
    return out


def _grid_rank(suite: Suite) -> Callable[[tuple[str, ...]], tuple[int, ...]]:
    """Sort key putting cells in the grid's order (values the grid does not list last)."""
    order = {k: [format_value(v) for v in suite.spec.grid.get(k, ())] for k in suite.cell_keys}

    def rank(cell: tuple[str, ...]) -> tuple[int, ...]:
        return tuple(
            order[k].index(v) if v in order[k] else len(order[k])
            for k, v in zip(suite.cell_keys, cell, strict=True)
        )

    return rank


def _number(row: Row, column: str) -> float | None:
    text = row.get(column, "")
    return None if text == "" else float(text)


def _flag(row: Row, column: str) -> bool:
    return row[column] == "true"


@dataclass(frozen=True)
class MethodSummary:
    """One method in one cell, over its episodes."""

    method: str
    episodes: int
    successes: int
    success: Interval  #: Wilson
    wrong_grasps: int
    operator_inputs: Interval  #: Student t
    time_to_goal_s: Interval  #: successful episodes only
    planning_ms_mean: float | None  #: machine-dependent


@dataclass(frozen=True)
class PairComparison:
    """``a`` against ``b`` in one cell on the seeds both finished."""

    a: str
    b: str
    success: BinaryComparison
    wrong_grasp: BinaryComparison
    operator_inputs: NumericComparison
    time_to_goal_s: NumericComparison  #: pairs where both succeeded


@dataclass(frozen=True)
class CellReport:
    labels: dict[str, str]
    methods: list[MethodSummary]
    comparisons: list[PairComparison]


def _summary(method: str, rows: Sequence[Row]) -> MethodSummary:
    successes = sum(_flag(r, "success") for r in rows)
    inputs = [float(r["operator_inputs"]) for r in rows]
    times = [v for v in (_number(r, "time_to_goal_s") for r in rows) if v is not None]
    planning = [v for v in (_number(r, "planning_ms_mean") for r in rows) if v is not None]
    return MethodSummary(
        method=method,
        episodes=len(rows),
        successes=successes,
        success=wilson_interval(successes, len(rows)),
        wrong_grasps=sum(_flag(r, "wrong_grasp") for r in rows),
        operator_inputs=mean_interval(inputs),
        time_to_goal_s=mean_interval(times),
        planning_ms_mean=math.fsum(planning) / len(planning) if planning else None,
    )


def compare_rows(
    a: str, b: str, rows_a: Mapping[PairKey, Row], rows_b: Mapping[PairKey, Row]
) -> PairComparison:
    """Pair ``a``'s and ``b``'s episodes by seed (the seeds both have; in a pooled family, by
    cell and seed) and compare them."""
    seeds = sorted(set(rows_a) & set(rows_b))
    ra, rb = [rows_a[s] for s in seeds], [rows_b[s] for s in seeds]
    both = [
        (x, y) for x, y in zip(ra, rb, strict=True) if _flag(x, "success") and _flag(y, "success")
    ]
    return PairComparison(
        a=a,
        b=b,
        success=compare_binary(
            [_flag(r, "success") for r in ra], [_flag(r, "success") for r in rb]
        ),
        wrong_grasp=compare_binary(
            [_flag(r, "wrong_grasp") for r in ra], [_flag(r, "wrong_grasp") for r in rb]
        ),
        operator_inputs=compare_numeric(
            [float(r["operator_inputs"]) for r in ra], [float(r["operator_inputs"]) for r in rb]
        ),
        time_to_goal_s=compare_numeric(
            [float(x["time_to_goal_s"]) for x, _ in both],
            [float(y["time_to_goal_s"]) for _, y in both],
        ),
    )


def _report(
    labels: dict[str, str], methods: Mapping[str, Mapping[PairKey, Row]], suite: Suite
) -> CellReport:
    """One cell's (or family's) method summaries and the suite's pairs compared in it."""
    summaries = [
        _summary(m, list(methods[m].values())) for m in suite.method_labels() if m in methods
    ]
    comparisons = [
        compare_rows(a, b, methods[a], methods[b])
        for a, b in suite.pairs
        if a in methods and b in methods
    ]
    return CellReport(labels, summaries, comparisons)


def analyze(results: Results, suite: Suite) -> list[CellReport]:
    """Every cell's method summaries and paired comparisons, in the grid's order."""
    by_cell = _cells(results, suite)
    return [
        _report(dict(zip(suite.cell_keys, cell, strict=True)), by_cell[cell], suite)
        for cell in sorted(by_cell, key=_grid_rank(suite))
    ]


def analyze_families(results: Results, suite: Suite) -> list[CellReport]:
    """Per scenario (a family of tables), its cells pooled: each method's episodes over every
    value of the other grid keys (the operators, ...), paired by cell and seed. The issue's
    targets are per family; a pooled test has the power of all its cells' tables. Empty when
    no family has more than one cell."""
    by_cell = _cells(results, suite)
    if SCENARIO_KEY not in suite.cell_keys:
        return []
    at = suite.cell_keys.index(SCENARIO_KEY)
    pooled: dict[str, dict[str, dict[FamilyKey, Row]]] = {}
    members: dict[str, list[tuple[str, ...]]] = {}
    for cell in sorted(by_cell, key=_grid_rank(suite)):
        family = cell[at]
        members.setdefault(family, []).append(cell)
        for method, rows in by_cell[cell].items():
            target = pooled.setdefault(family, {}).setdefault(method, {})
            target.update(((cell, seed), row) for seed, row in rows.items())
    if all(len(cells) < 2 for cells in members.values()):
        return []
    reports = []
    for family, cells in members.items():
        labels = {SCENARIO_KEY: family}
        for i, key in enumerate(suite.cell_keys):
            if i != at:
                values = list(dict.fromkeys(c[i] for c in cells))
                labels[key] = f"pooled ({', '.join(values)})"
        reports.append(_report(labels, pooled[family], suite))
    return reports


# ----------------------------------------------------------------------------------- targets


@dataclass(frozen=True)
class TargetOutcome:
    """One target: met or not, and the evidence, cell by cell."""

    name: str
    met: bool
    detail: list[str]


def _find(cell: CellReport, a: str, b: str) -> PairComparison | None:
    return next((c for c in cell.comparisons if c.a == a and c.b == b), None)


def _cell_name(cell: CellReport) -> str:
    return ", ".join(cell.labels.values())


def never_worse_target(cells: Sequence[CellReport], a: str, b: str) -> TargetOutcome:
    """A's success >= B's (point estimate) and no significant shortfall, in every cell."""
    detail, met = [], True
    for cell in cells:
        c = _find(cell, a, b)
        if c is None:
            continue
        s = c.success
        ok = s.a_count >= s.b_count and not (s.p_value < ALPHA and s.b_only > s.a_only)
        met &= ok
        detail.append(
            f"{_cell_name(cell)}: {s.a_count}/{s.n} vs {s.b_count}/{s.n}, discordant "
            f"{s.a_only}/{s.b_only}, p = {s.p_value:.3g} — {'ok' if ok else 'MISSED'}"
        )
    return TargetOutcome(f"{a} success >= {b} (every cell, no significant shortfall)", met, detail)


def better_target(
    cells: Sequence[CellReport], a: str, b: str, pooled: bool = False
) -> TargetOutcome:
    """Some cell (``pooled``: some family, from :func:`analyze_families`) where A has
    significantly (p < 0.05, paired) fewer wrong grasps or inputs; Holm-adjusted p over every
    cell (family) × both metrics is shown beside."""
    tests: list[tuple[str, float, bool]] = []
    for cell in cells:
        c = _find(cell, a, b)
        if c is None:
            continue
        w, i = c.wrong_grasp, c.operator_inputs
        fewer_wrong = w.a_only < w.b_only
        fewer_inputs = (i.mean_difference.estimate or 0.0) < 0
        tests.append(
            (
                f"{_cell_name(cell)}: wrong grasps {w.a_count} vs {w.b_count} (discordant "
                f"{w.a_only}/{w.b_only})",
                w.p_value,
                fewer_wrong,
            )
        )
        d = i.mean_difference
        tests.append(
            (
                f"{_cell_name(cell)}: inputs Δ {d.estimate:+.2f} [{_fmt(d.low)}, {_fmt(d.high)}]",
                i.p_value,
                fewer_inputs,
            )
        )
    adjusted = holm([p for _, p, _ in tests])
    hits = [
        f"{text}, p = {p:.3g} (Holm {q:.3g})"
        for (text, p, good), q in zip(tests, adjusted, strict=True)
        if good and p < ALPHA
    ]
    where = "family (its cells pooled)" if pooled else "cell"
    name = f"{a} significantly better than {b} (wrong grasps or inputs) in some {where}"
    if hits:
        return TargetOutcome(name, True, hits)
    best = sorted(((p, text) for text, p, good in tests if good), key=lambda t: t[0])[:3]
    return TargetOutcome(
        name,
        False,
        ["none at p < 0.05; the smallest p in A's favour:"]
        + [f"{text}, p = {p:.3g}" for p, text in best],
    )


def _ratio(iv: Interval) -> str:
    """``; paired ratio 1.04 [0.97, 1.11]`` (nothing without an interval)."""
    if iv.estimate is None or iv.low is None or iv.high is None:
        return ""
    return f"; paired ratio {iv.estimate:.3f} [{iv.low:.3f}, {iv.high:.3f}]"


def matched_target(cells: Sequence[CellReport], t: MatchedTarget) -> TargetOutcome:
    """Inputs within 10 % above the reference and not above teleop; success >= reference
    (point estimates, as the issue states it); the paired ratio's bootstrap interval is shown
    beside when the suite compares the two methods."""
    detail, met, seen = [], True, False
    for cell in cells:
        if any(cell.labels.get(k) != v for k, v in t.when.items()):
            continue
        by = {m.method: m for m in cell.methods}
        if not all(x in by for x in (t.method, t.reference, t.teleop)):
            continue
        seen = True
        m, r, tele = by[t.method], by[t.reference], by[t.teleop]
        mi, ri, ti = (x.operator_inputs.estimate or 0.0 for x in (m, r, tele))
        ok = mi <= MATCHED_INPUT_RATIO * ri and mi <= ti and m.successes >= r.successes
        met &= ok
        paired = _find(cell, t.method, t.reference)
        ratio = "" if paired is None else _ratio(paired.operator_inputs.ratio_of_means)
        detail.append(
            f"{_cell_name(cell)}: inputs {mi:.1f} vs {ri:.1f} "
            f"({100 * (mi / ri - 1) if ri else 0:+.0f} %{ratio})"
            f", teleop {ti:.1f}; success {m.successes}/{m.episodes} vs {r.successes}/{r.episodes}"
            f" — {'ok' if ok else 'MISSED'}"
        )
    when = ", ".join(f"{k}={v}" for k, v in t.when.items()) or "every cell"
    name = f"{t.method} vs {t.reference} ({when}): inputs <= 1.1×, <= {t.teleop}, success >="
    return TargetOutcome(name, met and seen, detail or ["no cell has all three methods yet"])


def evaluate_targets(
    cells: Sequence[CellReport], suite: Suite, families: Sequence[CellReport] = ()
) -> list[TargetOutcome]:
    """The suite's targets on its cells; ``better`` on its pooled families too, if any."""
    return [
        *(never_worse_target(cells, a, b) for a, b in suite.never_worse),
        *(better_target(cells, a, b) for a, b in suite.better),
        *(better_target(families, a, b, pooled=True) for a, b in suite.better if families),
        *(matched_target(cells, t) for t in suite.matched),
    ]


def _fmt(x: float | None, digits: int = 2) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def machine() -> dict[str, Any]:
    """What the machine-dependent columns were measured on."""
    import os

    load = os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "load_average_at_report": [round(x, 2) for x in load],
    }


def report_payload(
    results: Results,
    suite: Suite,
    cells: Sequence[CellReport],
    targets: Sequence[TargetOutcome],
    families: Sequence[CellReport] = (),
) -> dict[str, Any]:
    """``benchmark.json``: everything in ``benchmark.md``, machine-readable."""

    def clean(x: Any) -> Any:
        if isinstance(x, float) and not math.isfinite(x):
            return str(x)
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, list):
            return [clean(v) for v in x]
        return x

    return clean(
        {
            "suite": str(suite.spec.path),
            "spec_id": results.rows[0]["spec_id"],
            "episodes": len(results.rows),
            "seeds": list(suite.spec.seeds),
            "methods": list(suite.method_labels()),
            "cell_keys": list(suite.cell_keys),
            "alpha": ALPHA,
            "cells": [asdict(c) for c in cells],
            "families": [asdict(f) for f in families],
            "targets": [asdict(t) for t in targets],
            "machine": machine(),
        }
    )
