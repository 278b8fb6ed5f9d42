"""Writing a sweep's report: ``report.md``, ``report.json`` and the figures, side by side."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

from sapomdp.experiments.results import read_results
from sapomdp.reports.markdown import markdown
from sapomdp.reports.plots import plot_beta, plot_curves, plot_planners
from sapomdp.reports.summary import paired_comparisons, summarize


def write_report(results_file: str | Path, out_dir: str | Path | None = None) -> Path:
    """Write ``report.md``, ``report.json`` and the plots; return the ``report.md`` path.

    ``out_dir`` defaults to the results file's directory.
    """
    results = read_results(results_file)
    out = Path(out_dir) if out_dir is not None else results.path.parent
    out.mkdir(parents=True, exist_ok=True)
    summaries = summarize(results)
    figures = []
    if plot_curves(results, out / "curves.png"):
        figures.append("curves.png")
    if plot_beta(results, summaries, out / "beta.png"):
        figures.append("beta.png")
    if plot_planners(results, summaries, out / "planners.png"):
        figures.append("planners.png")
    report = out / "report.md"
    report.write_text(markdown(results, summaries, figures), encoding="utf-8")
    payload = {
        "results": results.path.name,
        "label_keys": results.label_keys,
        "configurations": [asdict(s) for s in summaries],
        "paired_vs_teleop": [asdict(c) for c in paired_comparisons(results)],
        "figures": figures,
    }
    (out / "report.json").write_text(json.dumps(payload, indent=2) + "\n", encoding="utf-8")
    return report
