"""Running a benchmark suite and writing its report: ``benchmark.md``, ``benchmark.json`` and
the figures ``success.png``, ``inputs.png`` and ``paired.png`` beside ``results.csv``."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from sapomdp.benchmarks.planning.suite import (
    ALPHA,
    CellReport,
    Suite,
    TargetOutcome,
    analyze,
    analyze_families,
    evaluate_targets,
    load_suite,
    machine,
    report_payload,
)
from sapomdp.experiments.backends import BackendKind
from sapomdp.experiments.paired import BinaryComparison, NumericComparison
from sapomdp.experiments.results import Results, read_results
from sapomdp.experiments.spec import format_value
from sapomdp.experiments.stats import Interval
from sapomdp.experiments.sweep import SweepOutcome, run_sweep

RESULTS_NAME = "results.csv"


def _f(x: float | None, digits: int = 2) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def _iv(iv: Interval, digits: int = 2, signed: bool = False) -> str:
    if iv.estimate is None:
        return "–"
    est = f"{iv.estimate:+.{digits}f}" if signed else f"{iv.estimate:.{digits}f}"
    if iv.low is None or iv.high is None:
        return est
    return f"{est} [{iv.low:.{digits}f}, {iv.high:.{digits}f}]"


def _p(p: float) -> str:
    mark = " **" if p < ALPHA else ""
    return f"{p:.3g}{mark}"


def _binary(c: BinaryComparison) -> str:
    return f"{_iv(c.difference, 2, True)} ({c.a_only}/{c.b_only}, p {_p(c.p_value)})"


def _numeric(c: NumericComparison, digits: int = 1) -> str:
    if c.n == 0:
        return "–"
    r = "–" if c.rank_biserial is None else f"{c.rank_biserial:+.2f}"
    return (
        f"{_iv(c.mean_difference, digits, True)}, median {_f(c.median_difference, digits)}, "
        f"r {r}, p {_p(c.p_value)} (n {c.n})"
    )


def markdown(
    results: Results,
    suite: Suite,
    cells: Sequence[CellReport],
    targets: Sequence[TargetOutcome],
    figures: Sequence[str],
    families: Sequence[CellReport] = (),
) -> str:
    """The report's Markdown text: targets, overview, figures, then every cell and every
    pooled family."""
    spec = suite.spec
    m = machine()
    # a suite kept beside its results (DIR/suite.toml) is known by its directory
    suite_name = spec.path.parent.name if spec.path.stem == "suite" else spec.path.stem
    lines = [
        f"# Benchmark `{suite_name}`",
        "",
        spec.description,
        "",
        f"- suite: `{spec.path.name}`, spec id `{results.rows[0]['spec_id']}`; "
        f"{len(results.rows)} episodes; seeds {spec.seeds[0]}–{spec.seeds[-1]} "
        f"({len(spec.seeds)} layouts per cell: each seed draws the family's table, the same for "
        "every method)",
        "- methods: "
        + "; ".join(
            f"**{name}** ({', '.join(f'{k}={format_value(v)}' for k, v in o.items())})"
            for name, o in suite.methods.items()
        ),
        f"- cells: {' × '.join(suite.cell_keys)}",
        "- paired tests on the seeds both methods finished: success and wrong grasps by the exact "
        "McNemar test (Δ = difference of proportions, 95 % interval conditional on the discordant "
        "pairs; (A only / B only) discordant counts), inputs and time to goal by the Wilcoxon "
        "signed-rank test (mean Δ = A − B with its t interval, median Δ, rank-biserial r; time "
        f"only where both succeeded). ** marks p < {ALPHA}. "
        "Success intervals: Wilson; means: Student t.",
        f"- machine-dependent column (planning ms) measured on {m['processor']}, {m['cpus']} "
        f"CPUs, {m['platform']}; everything else depends only on configuration and seed.",
        "",
        "## Targets",
        "",
    ]
    for t in targets:
        lines.append(f"- **{'met' if t.met else 'MISSED'}** — {t.name}")
        lines.extend(f"  - {d}" for d in t.detail)
    if not targets:
        lines.append("(none in this suite)")
    lines.append("")
    lines += overview([*cells, *families], suite)
    for name in figures:
        lines.append(f"![{name}]({name})")
    lines.append("")
    if families:
        lines += [
            "Families: each scenario's cells pooled, the pairs matched by cell and seed "
            "(sections at the end).",
            "",
        ]
    for cell in [*cells, *families]:
        title = ", ".join(f"{k} = {v}" for k, v in cell.labels.items())
        lines += [
            f"## {title}",
            "",
            "| method | episodes | success [95 %] | wrong grasps | inputs [95 %] "
            "| time to goal s [95 %] | planning ms |",
            "|---|---|---|---|---|---|---|",
        ]
        for s in cell.methods:
            lines.append(
                f"| {s.method} | {s.episodes} | {s.successes}/{s.episodes} "
                f"{_iv(s.success)} | {s.wrong_grasps} | {_iv(s.operator_inputs, 1)} "
                f"| {_iv(s.time_to_goal_s)} | {_f(s.planning_ms_mean, 1)} |"
            )
        if cell.comparisons:
            lines += [
                "",
                "| A vs B | pairs | success Δ (A only/B only, p) "
                "| wrong grasps Δ (A only/B only, p) | inputs Δ | time to goal Δ s |",
                "|---|---|---|---|---|---|",
            ]
            for c in cell.comparisons:
                lines.append(
                    f"| {c.a} vs {c.b} | {c.success.n} | {_binary(c.success)} "
                    f"| {_binary(c.wrong_grasp)} | {_numeric(c.operator_inputs)} "
                    f"| {_numeric(c.time_to_goal_s, 2)} |"
                )
        lines.append("")
    return "\n".join(lines)


def overview(cells: Sequence[CellReport], suite: Suite) -> list[str]:
    """One row per cell, one column per method: successes, wrong grasps, mean inputs."""
    names = suite.method_labels()
    lines = [
        "## Overview",
        "",
        "successes/episodes · wrong grasps · mean operator inputs (details and intervals per "
        "cell below)",
        "",
        "| cell | " + " | ".join(names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for cell in cells:
        by = {m.method: m for m in cell.methods}
        row = []
        for name in names:
            m = by.get(name)
            row.append(
                "–"
                if m is None
                else f"{m.successes}/{m.episodes} · {m.wrong_grasps} · "
                f"{_f(m.operator_inputs.estimate, 1)}"
            )
        lines.append(f"| {', '.join(cell.labels.values())} | " + " | ".join(row) + " |")
    return [*lines, ""]


# ----------------------------------------------------------------------------------- figures


def _grid(n: int) -> tuple[int, int]:
    cols = min(4, n)
    return math.ceil(n / cols), cols


def plot_methods(cells: Sequence[CellReport], out: Path, metric: str) -> None:
    """Per cell, one bar per method: success rate (Wilson) or mean inputs (t), 95 % bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, cols = _grid(len(cells))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    for ax in axes.flat[len(cells) :]:
        ax.set_visible(False)
    lowest = min(
        (m.success.low for c in cells for m in c.methods if m.success.low is not None),
        default=0.0,
    )
    for ax, cell in zip(axes.flat, cells, strict=False):
        names = [s.method for s in cell.methods]
        ivs = [s.success if metric == "success" else s.operator_inputs for s in cell.methods]
        est = [iv.estimate or 0.0 for iv in ivs]
        low = [
            max(0.0, e - (e if iv.low is None else iv.low)) for e, iv in zip(est, ivs, strict=True)
        ]
        high = [
            max(0.0, (e if iv.high is None else iv.high) - e)
            for e, iv in zip(est, ivs, strict=True)
        ]
        colors = [f"C{i % 10}" for i in range(len(names))]
        ax.barh(range(len(names)), est, xerr=[low, high], color=colors, capsize=2)
        ax.set_yticks(range(len(names)), names, fontsize=7)
        ax.invert_yaxis()
        ax.set_title(", ".join(cell.labels.values()), fontsize=9)
        if metric == "success":  # zoomed, the same for every panel: the lowest interval's end
            ax.set_xlim(max(0.0, lowest - 0.05), 1.01)
            for i, s in enumerate(cell.methods):
                if s.wrong_grasps:
                    ax.annotate(
                        f"{s.wrong_grasps} wrong",
                        (0.01, i),
                        xycoords=("axes fraction", "data"),
                        va="center",
                        fontsize=6,
                        color="w",
                    )
        ax.tick_params(axis="x", labelsize=7)
    label = (
        "success rate (95 % Wilson; axis zoomed)"
        if metric == "success"
        else "operator inputs (mean, 95 % t)"
    )
    fig.supxlabel(label)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def plot_paired(cells: Sequence[CellReport], pairs: Sequence[tuple[str, str]], out: Path) -> None:
    """Per pair A vs B: paired Δ success and Δ inputs (A − B) per cell with 95 % intervals;
    filled markers: p < 0.05."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    fig, axes = plt.subplots(
        len(pairs),
        2,
        figsize=(10, 0.28 * len(cells) * len(pairs) + 1.2 * len(pairs)),
        squeeze=False,
    )
    for row, (a, b) in enumerate(pairs):
        for col, metric in enumerate(("success", "operator_inputs")):
            ax = axes[row, col]
            ys, names = [], []
            for i, cell in enumerate(cells):
                c = next((x for x in cell.comparisons if x.a == a and x.b == b), None)
                if c is None:
                    continue
                test = c.success if metric == "success" else c.operator_inputs
                iv = test.difference if isinstance(test, BinaryComparison) else test.mean_difference
                if iv.estimate is None:
                    continue
                lo = iv.low if iv.low is not None else iv.estimate
                hi = iv.high if iv.high is not None else iv.estimate
                filled = test.p_value < ALPHA
                ax.errorbar(
                    iv.estimate,
                    i,
                    xerr=[[iv.estimate - lo], [hi - iv.estimate]],
                    fmt="o",
                    color="C3" if filled else "C0",
                    mfc="C3" if filled else "white",
                    capsize=2,
                )
                ys.append(i)
                names.append(", ".join(cell.labels.values()))
            ax.axvline(0, color="grey", lw=0.8)
            ax.set_yticks(ys, names, fontsize=7)
            ax.invert_yaxis()
            what = "Δ success rate" if metric == "success" else "Δ operator inputs"
            ax.set_title(f"{a} − {b}: {what}", fontsize=9)
            ax.xaxis.set_major_locator(MaxNLocator(nbins=5))  # long tick labels must not overlap
            ax.tick_params(axis="x", labelsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------ run & write


def write_benchmark_report(suite: Suite, out_dir: Path) -> Path:
    """Write ``benchmark.md``, ``benchmark.json`` and the figures from ``out_dir/results.csv``."""
    results = read_results(out_dir / RESULTS_NAME)
    cells = analyze(results, suite)
    families = analyze_families(results, suite)
    targets = evaluate_targets(cells, suite, families)
    figures = ["success.png", "inputs.png"]
    plot_methods(cells, out_dir / "success.png", "success")
    plot_methods(cells, out_dir / "inputs.png", "inputs")
    if suite.pairs:
        plot_paired([*cells, *families], suite.pairs, out_dir / "paired.png")
        figures.append("paired.png")
    report = out_dir / "benchmark.md"
    report.write_text(
        markdown(results, suite, cells, targets, figures, families).rstrip() + "\n",
        encoding="utf-8",
    )
    payload = report_payload(results, suite, cells, targets, families)
    (out_dir / "benchmark.json").write_text(json.dumps(payload, indent=1) + "\n", encoding="utf-8")
    return report


@dataclass(frozen=True)
class BenchmarkOutcome:
    sweep: SweepOutcome | None  #: ``None`` with ``report_only``
    report: Path


def run_benchmark(
    suite_file: str | Path,
    out_dir: str | Path,
    *,
    backend: BackendKind = BackendKind.POOL,
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    report_only: bool = False,
) -> BenchmarkOutcome:
    """Run (or resume) a suite into ``out_dir/results.csv`` and write its report there."""
    suite = load_suite(suite_file)
    out = Path(out_dir)
    sweep = None
    if not report_only:
        sweep = run_sweep(
            suite.spec,
            out / RESULTS_NAME,
            backend=backend,
            workers=workers,
            address=address,
            progress=progress,
        )
    return BenchmarkOutcome(sweep, write_benchmark_report(suite, out))
