"""The report's figures: belief curves per step, success and time against β, planners compared."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.experiments.results import Results
from sapomdp.experiments.stats import Interval, mean_interval
from sapomdp.reports.summary import (
    BETA_KEY,
    PLANNER_KEY,
    ConfigSummary,
    config_groups,
    other_keys,
    varied,
)


def _line_and_facets(results: Results) -> tuple[str | None, list[str]]:
    keys = results.label_keys
    line: str | None = PLANNER_KEY if PLANNER_KEY in keys else (keys[-1] if keys else None)
    return line, [k for k in keys if k != line]


def _band(curves: Sequence[Sequence[float]]) -> tuple[Any, Any, Any]:
    """Mean and 95 % t band per step of curves padded to a common length with last values
    (the band is the mean itself with fewer than two curves)."""
    length = max(len(c) for c in curves)
    padded = [list(c) + [c[-1]] * (length - len(c)) for c in curves]
    steps = [mean_interval([c[i] for c in padded]) for i in range(length)]
    mean = np.array([iv.estimate for iv in steps], dtype=np.float64)
    if len(curves) < 2:
        return mean, mean, mean
    low = np.array([iv.low for iv in steps], dtype=np.float64)
    high = np.array([iv.high for iv in steps], dtype=np.float64)
    return mean, low, high


def _title(labels: Mapping[str, str]) -> str:
    return ", ".join(f"{k}={v}" for k, v in labels.items()) or "all"


#: rows of ``curves.png`` at most (a 2×2×4 study grid fits); more are named as left out
MAX_FACETS = 16


def plot_curves(results: Results, out: Path) -> bool:
    """``curves.png``: entropy and cross-entropy per step with bands; ``False`` if no curves."""
    if not results.curves:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    line_key, facet_keys = _line_and_facets(results)
    facets: dict[tuple[str, ...], dict[str, list[dict[str, Any]]]] = {}
    for g in config_groups(results.rows):
        facet = tuple(g[0][k] for k in facet_keys)
        line = g[0][line_key] if line_key else "all"
        for r in g:
            entry = results.curves.get((r["config_id"], int(r["seed"])))
            if entry is not None and entry["entropy_bits"]:
                facets.setdefault(facet, {}).setdefault(line, []).append(entry)
    shown = list(facets)[:MAX_FACETS]
    fig, axes = plt.subplots(
        len(shown), 2, figsize=(11, 2.8 * len(shown) + 0.6), squeeze=False, sharex="row"
    )
    for i, facet in enumerate(shown):
        title = _title(dict(zip(facet_keys, facet, strict=True)))
        for j, (metric, name) in enumerate(
            (("entropy_bits", "entropy (bits)"), ("cross_entropy_bits", "cross-entropy (bits)"))
        ):
            ax = axes[i][j]
            for line, entries in facets[facet].items():
                curves = [
                    [x for x in e[metric] if x is not None]
                    for e in entries
                    if any(x is not None for x in e[metric])
                ]
                if not curves:
                    continue
                mean, lo, hi = _band(curves)
                steps = np.arange(1, len(mean) + 1)
                (handle,) = ax.plot(steps, mean, label=f"{line} (n={len(curves)})")
                ax.fill_between(steps, np.maximum(lo, 0.0), hi, color=handle.get_color(), alpha=0.2)
            ax.set_title(title, fontsize=9)
            ax.set_ylabel(name)
            ax.set_xlabel("step")
            ax.grid(alpha=0.3)
        axes[i][0].legend(fontsize=7, title=line_key, title_fontsize=7)
    left_out = len(facets) - len(shown)
    title = "belief entropy and cross-entropy to the operator's goal: mean, 95 % band"
    if left_out:
        title += f" (first {len(shown)} of {len(facets)} configurations; {left_out} left out)"
    height_in = fig.get_size_inches()[1]
    # the title 0.15 in below the top edge, the axes below it (suptitle's default y is a
    # fraction of the height, which on a tall figure lands inside the first row)
    fig.suptitle(title, y=1.0 - 0.15 / height_in, va="top")
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.5 / height_in))
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return True


def _errbars(ivs: Sequence[Interval]) -> tuple[list[float], list[list[float]]]:
    est = [iv.estimate if iv.estimate is not None else math.nan for iv in ivs]
    lo = [
        max(0.0, e - iv.low) if iv.low is not None else 0.0 for e, iv in zip(est, ivs, strict=True)
    ]
    hi = [
        max(0.0, iv.high - e) if iv.high is not None else 0.0
        for e, iv in zip(est, ivs, strict=True)
    ]
    return est, [lo, hi]


def plot_beta(results: Results, summaries: Sequence[ConfigSummary], out: Path) -> bool:
    """``beta.png``: success and time to grasp against β; ``False`` if β is not swept."""
    if not varied(results, BETA_KEY):
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # One line per combination of the other *discrete* keys: those with few values, each
    # repeated across several β (a randomly drawn continuous key would make every line a point).
    n_betas = len({s.labels[BETA_KEY] for s in summaries})
    others = [
        k
        for k in other_keys(results, BETA_KEY)
        if len({s.labels[k] for s in summaries}) <= min(8, n_betas - 1)
    ]
    lines: dict[tuple[str, ...], list[ConfigSummary]] = {}
    for s in summaries:
        lines.setdefault(tuple(s.labels[k] for k in others), []).append(s)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    betas = [float(s.labels[BETA_KEY]) for s in summaries]
    log = min(betas) > 0 and max(betas) / min(betas) > 5
    panels: tuple[tuple[str, Callable[[ConfigSummary], Interval]], ...] = (
        ("success rate", lambda s: s.success),
        ("time to grasp (s)", lambda s: s.time_to_goal_s),
    )
    for ax, (name, get) in zip(axes, panels, strict=True):
        for key, group in list(lines.items())[:10]:
            group = sorted(group, key=lambda s: float(s.labels[BETA_KEY]))
            x = [float(s.labels[BETA_KEY]) for s in group]
            est, err = _errbars([get(s) for s in group])
            label = _title(dict(zip(others, key, strict=True)))
            ax.errorbar(x, est, yerr=err, marker="o", capsize=3, label=label)
        if log:
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("β = belief.temperature (m)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("success and time to grasp against the belief temperature β (95 % CI)")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return True


def plot_planners(results: Results, summaries: Sequence[ConfigSummary], out: Path) -> bool:
    """``planners.png``: grouped bars per planner; ``False`` if planners are not swept."""
    if not varied(results, PLANNER_KEY):
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    others = other_keys(results, PLANNER_KEY)
    planners: list[str] = []
    groups: list[tuple[str, ...]] = []
    cell: dict[tuple[tuple[str, ...], str], ConfigSummary] = {}
    for s in summaries:
        g = tuple(s.labels[k] for k in others)
        p = s.labels[PLANNER_KEY]
        if p not in planners:
            planners.append(p)
        if g not in groups:
            groups.append(g)
        cell[(g, p)] = s
    panels: tuple[tuple[str, Callable[[ConfigSummary], Interval]], ...] = (
        ("success rate", lambda s: s.success),
        ("operator inputs", lambda s: s.operator_inputs),
        ("time to grasp (s)", lambda s: s.time_to_goal_s),
    )
    fig, axes = plt.subplots(
        len(panels), 1, figsize=(max(7, 1.2 * len(groups) * len(planners) / 2), 9)
    )
    width = 0.8 / len(planners)
    x = np.arange(len(groups))
    empty = Interval(None, None, None, 0)
    for ax, (name, get) in zip(axes, panels, strict=True):
        for i, p in enumerate(planners):
            ivs = [get(cell[(g, p)]) if (g, p) in cell else empty for g in groups]
            est, err = _errbars(ivs)
            ax.bar(
                x + (i - (len(planners) - 1) / 2) * width, est, width, yerr=err, capsize=2, label=p
            )
        ax.set_xticks(x)
        ax.set_xticklabels(
            [
                "\n".join(f"{k}={v}" for k, v in zip(others, g, strict=True)) or "all"
                for g in groups
            ],
            fontsize=7,
        )
        ax.set_ylabel(name)
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=7, ncol=len(planners))
    fig.suptitle("planners compared (95 % CI)")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return True
