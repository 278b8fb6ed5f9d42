"""``report.md``: the configurations table and the paired comparison against teleoperation."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from sapomdp.experiments.results import Results
from sapomdp.experiments.stats import Interval
from sapomdp.reports.summary import (
    BASELINE_PLANNER,
    PLANNER_KEY,
    ConfigSummary,
    other_keys,
    paired_comparisons,
)


def fmt(iv: Interval, digits: int) -> str:
    """``mean [low, high]`` (or just the estimate; ``—`` when there is none)."""
    if iv.estimate is None:
        return "—"
    text = f"{iv.estimate:.{digits}f}"
    if iv.low is not None and iv.high is not None:
        text += f" [{iv.low:.{digits}f}, {iv.high:.{digits}f}]"
    return text


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in rows]
    return lines


SUMMARY_COLUMNS: tuple[tuple[str, str, int], ...] = (
    ("success rate", "success", 2),
    ("time to grasp (s)", "time_to_goal_s", 2),
    ("operator inputs", "operator_inputs", 1),
    ("input fraction", "input_fraction", 2),
    ("corrections", "corrections", 1),
    ("path length (m)", "path_length_m", 2),
    ("steps", "steps", 1),
    ("mean entropy (bits)", "mean_entropy_bits", 3),
    ("mean CE (bits)", "mean_cross_entropy_bits", 3),
    ("final CE (bits)", "final_cross_entropy_bits", 3),
    ("reached p≥0.9 on goal", "confident", 2),
    ("time to p≥0.9 (s)", "time_to_confident_s", 2),
    ("wrong grasp", "wrong_grasp", 2),
    ("grasp requests out of reach", "grasp_requests_ignored", 1),
    ("wrong-goal commitment", "wrong_goal_commitment", 2),
    ("wrong-belief steps", "wrong_belief_steps", 1),
    ("planning ms/step", "planning_ms_mean", 1),
)


def markdown(results: Results, summaries: Sequence[ConfigSummary], figures: Sequence[str]) -> str:
    """The text of ``report.md``."""
    meta = results.meta
    lines = [f"# Sweep report: {results.path.name}", ""]
    if meta.get("description"):
        lines += [f"{meta['description']}", ""]
    scenarios = sorted({r["scenario"] for r in results.rows})
    seeds = sorted({int(r["seed"]) for r in results.rows})
    lines += [
        f"- results: `{results.path.name}` ({len(results.rows)} episodes, "
        f"{len(summaries)} configurations, spec id `{results.rows[0]['spec_id']}`)",
        f"- scenario(s): {', '.join(scenarios)}; seeds: {seeds[0]}..{seeds[-1]}",
        "- intervals: 95 % Student t for means, 95 % Wilson for proportions; time to grasp "
        "over successful episodes, time to p≥0.9 over episodes that got there",
        "- metric definitions: `sapomdp.experiments.metrics` (a wrong-goal commitment is "
        "grasping an object other than the true goal, or a step with belief ≥ 0.9 on an "
        "object other than the operator's current goal)",
        "",
        "## Configurations",
        "",
    ]
    header = [*results.label_keys, "n", *(c[0] for c in SUMMARY_COLUMNS)]
    body = [
        [
            *(s.labels[k] for k in results.label_keys),
            str(s.episodes),
            *(fmt(getattr(s, attr), d) for _, attr, d in SUMMARY_COLUMNS),
        ]
        for s in summaries
    ]
    lines += _md_table(header, body)
    comparisons = paired_comparisons(results)
    if comparisons:
        others = other_keys(results, PLANNER_KEY)
        lines += [
            "",
            f"## Against direct teleoperation ({BASELINE_PLANNER})",
            "",
            "Paired by seed within the same "
            + (", ".join(others) if others else "configuration")
            + "; Δ = planner − teleop over seeds where both succeeded (grasped the true goal) "
            "(negative Δ inputs: the planner needed fewer operator key presses).",
            "",
        ]
        header = [
            *others,
            "planner",
            "success",
            "teleop success",
            "both succeeded",
            "Δ operator inputs",
            "Δ time to grasp (s)",
        ]
        body = [
            [
                *(c.group[k] for k in others),
                c.planner,
                fmt(c.success, 2),
                fmt(c.baseline_success, 2),
                f"{c.both_succeeded}/{c.seeds}",
                fmt(c.delta_operator_inputs, 1),
                fmt(c.delta_time_to_goal_s, 2),
            ]
            for c in comparisons
        ]
        lines += _md_table(header, body)
    if figures:
        lines += ["", "## Figures", ""]
        lines += [f"![{Path(f).stem}]({f})" for f in figures]
    return "\n".join(lines) + "\n"
