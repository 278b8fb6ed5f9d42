"""``sapomdp study report DIR``: ``report.md``, ``report.json`` and the figures
(:mod:`.plots`), written into the study directory from :func:`.analysis.analyse`."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

from sapomdp.reports.markdown import fmt
from sapomdp.studies.analysis import PairedTest, StudyAnalysis, analyse
from sapomdp.studies.manifest import AnswerSource, TrialStatus
from sapomdp.studies.plots import plot_conditions, plot_participants
from sapomdp.studies.questionnaire import TLX_ITEMS

FIGURES = ("conditions.png", "participants.png")


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return lines + ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in rows]


def _num(x: float | None, digits: int = 3) -> str:
    return "—" if x is None else f"{x:.{digits}g}" if abs(x) < 1e-3 and x else f"{x:.{digits}f}"


def _participants(analysis: StudyAnalysis) -> list[str]:
    rows = []
    for p in analysis.manifest.participants.values():
        measured = [t for t in p.trials if not t.practice]
        done = sum(t.status is TrialStatus.FINISHED for t in measured)
        asked = sum(q.asked for q in p.questionnaires.values())
        ranking = (
            "—"
            if p.preference is None or p.preference.ranking is None
            else " > ".join(p.preference.ranking)
        )
        interrupted = sum(len(t.interrupted) for t in p.trials)
        rows.append(
            [
                p.id,
                str(p.index),
                str(p.row),
                " → ".join(p.order),
                p.mode,
                f"{done}/{len(measured)}",
                str(interrupted),
                f"{asked}/{len(p.order)}",
                ranking,
            ]
        )
    header = [
        "participant",
        "index",
        "row",
        "condition order",
        "driven by",
        "measured trials",
        "interrupted attempts",
        "TLX answered",
        "preference",
    ]
    return _table(header, rows)


def _paired_rows(tests: Sequence[PairedTest]) -> list[list[str]]:
    return [
        [
            t.condition,
            t.metric,
            str(t.pairs),
            fmt(t.mean_difference, 2),
            _num(t.t_statistic, 2),
            _num(t.t_p),
            _num(t.cohens_dz, 2),
            _num(t.wilcoxon_statistic, 1),
            _num(t.wilcoxon_p),
            _num(t.rank_biserial, 2),
            t.note,
        ]
        for t in tests
    ]


def markdown(analysis: StudyAnalysis, figures: Sequence[str]) -> str:
    """The text of ``report.md``."""
    m = analysis.manifest
    lines = [f"# Study report: {analysis.study_dir.name}", ""]
    if m.description:
        lines += [m.description, ""]
    lines += [
        f"- protocol: `{m.protocol_file}` (id `{m.protocol_id}`); {len(m.participants)} "
        f"participant(s), {len(analysis.trials)} finished measured trials (practice trials "
        "and interrupted attempts are not analysed)",
        f"- baseline for paired comparisons: {m.baseline or 'none (no teleop condition)'}",
        "- unit of analysis: the participant (its mean over its trials in a condition); "
        "95 % Wilson intervals for success and wrong grasps (over trials), 95 % Student t "
        "for the other means (over participants); time to grasp over successful trials",
        "",
        "## Conditions",
        "",
    ]
    lines += _table(
        ["condition", "label (shown to participants)", "planner", "description"],
        [[c.name, c.label, c.planner, c.description] for c in m.conditions],
    )
    lines += ["", "Latin square (row = participant index mod rows):", ""]
    lines += _table(
        ["row", *(f"position {i + 1}" for i in range(len(m.conditions)))],
        [[str(i), *row] for i, row in enumerate(m.latin_square)],
    )
    lines += ["", "## Participants", "", *_participants(analysis)]
    lines += ["", "## Results per condition", ""]
    lines += _table(
        [
            "condition",
            "participants",
            "trials",
            "success rate",
            "time to grasp (s)",
            "operator inputs",
            "wrong-grasp rate",
            "raw TLX",
            "mean preference rank",
        ],
        [
            [
                c.name,
                str(c.participants),
                str(c.trials),
                fmt(c.success, 2),
                fmt(c.time_to_grasp_s, 2),
                fmt(c.operator_inputs, 1),
                fmt(c.wrong_grasp, 2),
                fmt(c.raw_tlx, 1),
                fmt(c.preference_rank, 2),
            ]
            for c in analysis.conditions
        ],
    )
    not_asked = sorted(
        {
            q.reason or ""
            for p in m.participants.values()
            for q in p.questionnaires.values()
            if not q.asked
        }
    )
    if not_asked:
        lines += [
            "",
            "Questionnaires were **not asked** for participants driven by a simulated "
            f"operator ({'; '.join(not_asked)}): their TLX and preference are recorded as "
            "null and left out of the TLX columns.",
        ]
    scripted = [
        p.id
        for p in m.participants.values()
        if any(q.source is AnswerSource.SCRIPTED for q in p.questionnaires.values())
    ]
    if scripted:
        lines += [
            "",
            f"The questionnaire answers of {', '.join(scripted)} are **scripted** (`--answers`),"
            " not a person's: they test the prompts, not workload.",
        ]
    if any(c.raw_tlx.n for c in analysis.conditions):
        lines += ["", "### NASA-TLX subscales (0 = low workload, 100 = high)", ""]
        lines += _table(
            ["condition", *(item.name for item in TLX_ITEMS)],
            [
                [c.name, *(fmt(c.tlx_items[item.key], 1) for item in TLX_ITEMS)]
                for c in analysis.conditions
            ],
        )
    if analysis.paired:
        lines += [
            "",
            f"## Paired comparisons against {m.baseline}",
            "",
            "Δ = condition − baseline per participant (negative Δ inputs, time or TLX: the "
            "condition needed fewer / less); paired t (`scipy.stats.ttest_rel`) with Cohen's "
            "d_z, Wilcoxon signed-rank (`scipy.stats.wilcoxon`, zero differences dropped) "
            "with the rank-biserial r. With few participants the p-values say little.",
            "",
        ]
        lines += _table(
            [
                "condition",
                "metric",
                "pairs",
                "mean Δ [95 % CI]",
                "t",
                "p (t)",
                "d_z",
                "W",
                "p (Wilcoxon)",
                "r",
                "note",
            ],
            _paired_rows(analysis.paired),
        )
    if figures:
        lines += ["", "## Figures", ""] + [f"![{Path(f).stem}]({f})" for f in figures]
    return "\n".join(lines) + "\n"


def write_report(study_dir: Path) -> Path:
    """Write ``report.md``, ``report.json`` and the figures into ``study_dir``; returns the
    ``report.md`` path."""
    analysis = analyse(study_dir)
    plot_conditions(analysis, study_dir / FIGURES[0])
    plot_participants(analysis, study_dir / FIGURES[1])
    report = study_dir / "report.md"
    report.write_text(markdown(analysis, FIGURES), encoding="utf-8")
    payload = {
        "protocol_id": analysis.manifest.protocol_id,
        "baseline": analysis.manifest.baseline,
        "conditions": [asdict(c) for c in analysis.conditions],
        "participants": [asdict(c) for c in analysis.cells],
        "trials": [asdict(t) for t in analysis.trials],
        "paired_vs_baseline": [asdict(t) for t in analysis.paired],
        "figures": list(FIGURES),
    }
    (study_dir / "report.json").write_text(json.dumps(payload, indent=2) + "\n", encoding="utf-8")
    return report
