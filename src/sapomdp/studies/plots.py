"""The study report's figures.

- ``conditions.png``: success rate, time to grasp, operator inputs, wrong-grasp rate, raw TLX
  and preference rank per condition (bars: the estimate with its 95 % interval; dots: each
  participant's value).
- ``participants.png``: each participant's operator inputs and time to grasp (and raw TLX
  when asked) across the conditions, a line per participant: within-participant effects.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from sapomdp.experiments.stats import Interval
from sapomdp.studies.analysis import (
    ConditionSummary,
    ParticipantCondition,
    StudyAnalysis,
)

_PANELS: tuple[tuple[str, str, str], ...] = (
    ("success rate", "success", "success_rate"),
    ("time to grasp the target (s)", "time_to_grasp_s", "time_to_grasp_s"),
    ("operator inputs per trial", "operator_inputs", "operator_inputs"),
    ("wrong-grasp rate", "wrong_grasp", "wrong_grasp_rate"),
    ("raw NASA-TLX (0-100)", "raw_tlx", "raw_tlx"),
    ("preference rank (1 = most preferred)", "preference_rank", "preference_rank"),
)
#: Panels filled only when people answered the questionnaires.
_ASKED = ("raw_tlx", "preference_rank")


def _tick(c: ConditionSummary) -> str:
    planner = "" if c.planner == c.name else f", {c.planner}"
    return f"{c.name}\n({c.label}{planner})"


def _bar(ax: object, x: int, iv: Interval) -> None:
    est = iv.estimate
    if est is None:
        return
    err = None
    if iv.low is not None and iv.high is not None:
        err = [[max(0.0, est - iv.low)], [max(0.0, iv.high - est)]]
    ax.bar(x, est, 0.6, yerr=err, capsize=4, color="C0", alpha=0.6)  # type: ignore[attr-defined]


def _values(cells: Sequence[ParticipantCondition], condition: str, attr: str) -> list[float]:
    out = []
    for cell in cells:
        v = getattr(cell, attr)
        if cell.condition == condition and v is not None:
            out.append(float(v))
    return out


def plot_conditions(analysis: StudyAnalysis, out: Path) -> None:
    """``conditions.png`` (see the module docstring)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    conditions = analysis.conditions
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    rng = np.random.default_rng(0)  # horizontal jitter of the participant dots only
    for ax, (title, summary_attr, cell_attr) in zip(axes.flat, _PANELS, strict=True):
        shown = False
        for i, c in enumerate(conditions):
            _bar(ax, i, getattr(c, summary_attr))
            values = _values(analysis.cells, c.name, cell_attr)
            shown = shown or bool(values)
            ax.scatter(i + rng.uniform(-0.15, 0.15, len(values)), values, s=14, color="k", zorder=3)
        ax.set_xticks(range(len(conditions)))
        ax.set_xticklabels([_tick(c) for c in conditions], fontsize=8)
        ax.set_xlim(-0.5, len(conditions) - 0.5)
        if cell_attr.endswith("_rate"):
            ax.set_ylim(-0.02, 1.05)
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3, axis="y")
        if not shown:
            message = "not asked (simulated operators)" if cell_attr in _ASKED else "no data"
            ax.text(0.5, 0.5, message, ha="center", va="center", transform=ax.transAxes)
            ax.set_yticks([])
    n = len({c.participant for c in analysis.cells})
    fig.suptitle(f"per condition: estimate with 95 % interval (bars), participants (dots); n = {n}")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_participants(analysis: StudyAnalysis, out: Path) -> None:
    """``participants.png`` (see the module docstring)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    wanted = ("time_to_grasp_s", "operator_inputs", "raw_tlx")
    panels = [
        p
        for p in _PANELS
        if p[2] in wanted and any(getattr(c, p[2]) is not None for c in analysis.cells)
    ]
    names = [c.name for c in analysis.conditions]
    fig, axes = plt.subplots(1, max(1, len(panels)), figsize=(4.2 * max(1, len(panels)), 4.2))
    axes = np.atleast_1d(axes)
    pids = list(dict.fromkeys(c.participant for c in analysis.cells))
    by_key = {(c.participant, c.condition): c for c in analysis.cells}
    for ax, (title, _, attr) in zip(axes, panels, strict=False):
        for k, pid in enumerate(pids):
            ys = []
            for name in names:
                cell = by_key.get((pid, name))
                v = None if cell is None else getattr(cell, attr)
                ys.append(math.nan if v is None else float(v))
            ax.plot(range(len(names)), ys, marker="o", color=f"C{k % 10}", alpha=0.8, label=pid)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, fontsize=8)
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    if len(pids) <= 12:
        axes[0].legend(fontsize=7, title="participant", title_fontsize=7)
    fig.suptitle("each participant across the conditions")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
