"""The numbers of a study report: per condition, and each condition paired with the baseline
within participants.

Unit of analysis: the participant. A participant's value for a condition is the mean over its
finished *measured* trials (practice and interrupted attempts left out):

- ``success_rate``: share of trials that grasped the target (the true goal);
- ``time_to_grasp_s``: mean duration (simulated s, ``steps · dt``) of the successful trials;
  undefined without one;
- ``operator_inputs``: mean number of steps with an operator input (key or grasp request);
- ``wrong_grasp_rate``: share of trials that grasped another object;
- ``raw_tlx``: the condition's raw NASA-TLX (undefined when not asked).

Per condition: success and wrong grasps as proportions over all trials (95 % Wilson
intervals); the other metrics as means over participants (95 % Student-t intervals, clipped
to the metric's range: ≥ 0 for times and inputs, 0–100 for the TLX, 1..n for the rank).

Paired comparisons against the baseline: per participant the difference condition − baseline
(participants with the metric defined in both), then the paired t test
(``scipy.stats.ttest_rel``) with Cohen's ``d_z`` = mean / SD of the differences, and the
Wilcoxon signed-rank test (``scipy.stats.wilcoxon``, zero differences dropped) with the
matched-pairs rank-biserial correlation ``r = (R⁺ − R⁻) / (R⁺ + R⁻)`` (Kerby 2014), and the
mean difference's 95 % t interval. Statistics that are undefined (fewer than two pairs, all
differences equal) are ``None`` with a note saying why.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats as scipy_stats

from sapomdp.autonomy.run_directory import EpisodeSummary, read_summary
from sapomdp.errors import UserError
from sapomdp.experiments.stats import Interval, mean_interval, wilson_interval
from sapomdp.studies.manifest import Manifest, TrialStatus, read_manifest
from sapomdp.studies.questionnaire import TLX_KEYS


@dataclass(frozen=True)
class TrialResult:
    """One finished measured trial."""

    participant: str
    condition: str
    scenario: str
    repetition: int
    success: bool
    grasped: str | None
    wrong_grasp: bool
    true_goal: str
    time_s: float
    operator_inputs: int


@dataclass(frozen=True)
class ParticipantCondition:
    """One participant's values in one condition (see the module docstring)."""

    participant: str
    condition: str
    trials: int
    success_rate: float
    time_to_grasp_s: float | None
    operator_inputs: float
    wrong_grasp_rate: float
    raw_tlx: float | None
    tlx: dict[str, int] | None
    preference_rank: int | None  #: 1 = most preferred; ``None`` when not asked


@dataclass(frozen=True)
class ConditionSummary:
    """A condition over all participants."""

    name: str
    label: str
    planner: str
    description: str
    participants: int
    trials: int
    success: Interval
    time_to_grasp_s: Interval
    operator_inputs: Interval
    wrong_grasp: Interval
    raw_tlx: Interval
    tlx_items: dict[str, Interval]
    preference_rank: Interval  #: over participants who ranked; 1 = most preferred
    ranked_first: int


@dataclass(frozen=True)
class PairedTest:
    """A condition against the baseline on one metric, within participants."""

    metric: str
    condition: str
    baseline: str
    pairs: int
    mean_difference: Interval
    t_statistic: float | None
    t_p: float | None
    cohens_dz: float | None
    wilcoxon_statistic: float | None
    wilcoxon_p: float | None
    rank_biserial: float | None
    note: str


@dataclass(frozen=True)
class StudyAnalysis:
    """Everything the report shows."""

    study_dir: Path
    manifest: Manifest
    trials: tuple[TrialResult, ...]
    cells: tuple[ParticipantCondition, ...]
    conditions: tuple[ConditionSummary, ...]
    paired: tuple[PairedTest, ...]


#: The compared metrics: (attribute of ParticipantCondition, name in the report).
PAIRED_METRICS: tuple[tuple[str, str], ...] = (
    ("success_rate", "success rate"),
    ("time_to_grasp_s", "time to grasp (s)"),
    ("operator_inputs", "operator inputs"),
    ("wrong_grasp_rate", "wrong-grasp rate"),
    ("raw_tlx", "raw TLX"),
)


def read_trials(study_dir: Path, manifest: Manifest) -> tuple[TrialResult, ...]:
    """The finished measured trials of every participant, from their ``summary.json``."""
    out: list[TrialResult] = []
    for p in manifest.participants.values():
        for t in p.trials:
            if t.practice or t.status is not TrialStatus.FINISHED:
                continue
            run_dir = study_dir / t.dir
            s = EpisodeSummary.from_json(read_summary(run_dir), str(run_dir / "summary.json"))
            out.append(
                TrialResult(
                    participant=p.id,
                    condition=t.condition,
                    scenario=t.scenario,
                    repetition=t.repetition,
                    success=bool(s.success),
                    grasped=s.grasped,
                    wrong_grasp=bool(s.wrong_grasp),
                    true_goal=s.true_goal,
                    time_s=float(s.time_s),
                    operator_inputs=int(s.user_inputs),
                )
            )
    return tuple(out)


def participant_cells(
    manifest: Manifest, trials: Sequence[TrialResult]
) -> tuple[ParticipantCondition, ...]:
    """Per participant and condition with at least one finished measured trial."""
    out = []
    for p in manifest.participants.values():
        for condition in p.order:
            own = [t for t in trials if t.participant == p.id and t.condition == condition]
            if not own:
                continue
            times = [t.time_s for t in own if t.success]
            q = p.questionnaires.get(condition)
            ranking = None if p.preference is None else p.preference.ranking
            out.append(
                ParticipantCondition(
                    participant=p.id,
                    condition=condition,
                    trials=len(own),
                    success_rate=sum(t.success for t in own) / len(own),
                    time_to_grasp_s=sum(times) / len(times) if times else None,
                    operator_inputs=sum(t.operator_inputs for t in own) / len(own),
                    wrong_grasp_rate=sum(t.wrong_grasp for t in own) / len(own),
                    raw_tlx=None if q is None else q.raw_tlx,
                    tlx=None if q is None else q.ratings,
                    preference_rank=None if ranking is None else ranking.index(condition) + 1,
                )
            )
    return tuple(out)


def _clipped(iv: Interval, low: float, high: float) -> Interval:
    """``iv`` with its bounds clipped to the metric's range (times ≥ 0, TLX 0–100, ...)."""
    if iv.low is None or iv.high is None:
        return iv
    return replace(iv, low=max(low, iv.low), high=min(high, iv.high))


def _defined(values: Sequence[float | int | None]) -> list[float]:
    return [float(v) for v in values if v is not None]


def condition_summaries(
    manifest: Manifest, trials: Sequence[TrialResult], cells: Sequence[ParticipantCondition]
) -> tuple[ConditionSummary, ...]:
    out = []
    for c in manifest.conditions:
        name = c.name
        own = [t for t in trials if t.condition == name]
        mine = [x for x in cells if x.condition == name]
        ranks = _defined([x.preference_rank for x in mine])
        out.append(
            ConditionSummary(
                name=name,
                label=c.label,
                planner=c.planner,
                description=c.description,
                participants=len(mine),
                trials=len(own),
                success=wilson_interval(sum(t.success for t in own), len(own)),
                time_to_grasp_s=_clipped(
                    mean_interval(_defined([x.time_to_grasp_s for x in mine])), 0, math.inf
                ),
                operator_inputs=_clipped(
                    mean_interval([x.operator_inputs for x in mine]), 0, math.inf
                ),
                wrong_grasp=wilson_interval(sum(t.wrong_grasp for t in own), len(own)),
                raw_tlx=_clipped(mean_interval(_defined([x.raw_tlx for x in mine])), 0, 100),
                tlx_items={
                    k: _clipped(
                        mean_interval([float(x.tlx[k]) for x in mine if x.tlx is not None]), 0, 100
                    )
                    for k in TLX_KEYS
                },
                preference_rank=_clipped(mean_interval(ranks), 1, len(manifest.conditions)),
                ranked_first=sum(r == 1 for r in ranks),
            )
        )
    return tuple(out)


def _finite(x: Any) -> float | None:
    value = float(x)
    return value if math.isfinite(value) else None


def rank_biserial(differences: Sequence[float]) -> float | None:
    """Matched-pairs rank-biserial correlation of the non-zero differences (``None`` if all
    are zero): ``(R⁺ − R⁻) / (R⁺ + R⁻)`` with ``R±`` the rank sums of ``|d|`` by sign."""
    d = np.asarray([x for x in differences if x != 0.0], dtype=np.float64)
    if d.size == 0:
        return None
    ranks = scipy_stats.rankdata(np.abs(d))
    plus, minus = float(ranks[d > 0].sum()), float(ranks[d < 0].sum())
    return (plus - minus) / (plus + minus)


def paired_test(
    metric: str, condition: str, baseline: str, values: Sequence[float], base: Sequence[float]
) -> PairedTest:
    """Condition − baseline over matched participants (``values[i]`` and ``base[i]`` are the
    same participant's)."""
    diffs = [v - b for v, b in zip(values, base, strict=True)]
    n = len(diffs)
    mean_diff = mean_interval(diffs)
    empty = PairedTest(
        metric, condition, baseline, n, mean_diff, None, None, None, None, None, None, ""
    )
    if n == 0:
        return _with_note(empty, "not measured in both conditions")
    if n < 2:
        return _with_note(empty, "one participant with both conditions: no test")
    if all(d == 0.0 for d in diffs):
        return _with_note(empty, "no differences")
    sd = float(np.std(diffs, ddof=1))
    if sd <= 1e-9 * max(1.0, abs(float(np.mean(diffs)))):  # equal up to rounding
        t_stat = t_p = dz = None
        note = "every difference is the same: t and d_z undefined"
    else:
        t = scipy_stats.ttest_rel(values, base)
        t_stat, t_p, dz = _finite(t.statistic), _finite(t.pvalue), float(np.mean(diffs)) / sd
        note = ""
    w = scipy_stats.wilcoxon(values, base, zero_method="wilcox")
    return PairedTest(
        metric,
        condition,
        baseline,
        n,
        mean_diff,
        t_stat,
        t_p,
        dz,
        _finite(w.statistic),
        _finite(w.pvalue),
        rank_biserial(diffs),
        note,
    )


def _with_note(test: PairedTest, note: str) -> PairedTest:
    return replace(test, note=note)


def paired_tests(
    manifest: Manifest, cells: Sequence[ParticipantCondition]
) -> tuple[PairedTest, ...]:
    """Every non-baseline condition against the baseline on every metric of
    :data:`PAIRED_METRICS` (none without a baseline)."""
    baseline = manifest.baseline
    if baseline is None:
        return ()
    by_key = {(x.participant, x.condition): x for x in cells}
    out = []
    for c in manifest.conditions:
        name = c.name
        if name == baseline:
            continue
        for attr, label in PAIRED_METRICS:
            pairs = []
            for pid in manifest.participants:
                mine, theirs = by_key.get((pid, name)), by_key.get((pid, baseline))
                if mine is None or theirs is None:
                    continue
                a, b = getattr(mine, attr), getattr(theirs, attr)
                if a is not None and b is not None:
                    pairs.append((float(a), float(b)))
            out.append(
                paired_test(label, name, baseline, [a for a, _ in pairs], [b for _, b in pairs])
            )
    return tuple(out)


def analyse(study_dir: Path) -> StudyAnalysis:
    """Read a study directory and compute the report's numbers.

    Raises:
        UserError: no manifest, or no finished measured trial yet.
    """
    manifest = read_manifest(study_dir)
    if manifest is None:
        raise UserError(f"{study_dir} is not a study directory (no manifest.json)")
    trials = read_trials(study_dir, manifest)
    if not trials:
        raise UserError(f"{study_dir} has no finished measured trials yet")
    cells = participant_cells(manifest, trials)
    return StudyAnalysis(
        study_dir,
        manifest,
        trials,
        cells,
        condition_summaries(manifest, trials, cells),
        paired_tests(manifest, cells),
    )
