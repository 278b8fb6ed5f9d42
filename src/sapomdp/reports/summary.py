"""Per-configuration statistics of a sweep's results, and planners paired against direct
teleoperation by seed (intervals from :mod:`sapomdp.experiments.stats`)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from sapomdp.errors import UserError
from sapomdp.experiments.results import Results, Row
from sapomdp.experiments.stats import Interval, mean_interval, wilson_interval

PLANNER_KEY = "planner.kind"
BETA_KEY = "belief.temperature"
BASELINE_PLANNER = "teleop"


def _float(row: Row, column: str) -> float | None:
    text = row.get(column, "")
    return None if text == "" else float(text)


def _bool(row: Row, column: str) -> bool:
    text = row[column]
    if text not in ("true", "false"):
        raise UserError(f"column {column} has {text!r}; expected true or false")
    return text == "true"


def _values(rows: Iterable[Row], column: str) -> list[float]:
    return [v for v in (_float(r, column) for r in rows) if v is not None]


@dataclass(frozen=True)
class ConfigSummary:
    """Statistics of one configuration over its seeds."""

    config_id: str
    index: int
    labels: dict[str, str]
    episodes: int
    success: Interval
    time_to_goal_s: Interval
    operator_inputs: Interval
    input_fraction: Interval
    corrections: Interval
    path_length_m: Interval
    steps: Interval
    mean_entropy_bits: Interval
    mean_cross_entropy_bits: Interval
    final_cross_entropy_bits: Interval
    confident: Interval
    time_to_confident_s: Interval
    wrong_grasp: Interval
    grasp_requests_ignored: Interval
    wrong_goal_commitment: Interval
    wrong_belief_steps: Interval
    planning_ms_mean: Interval
    planning_ms_max: float | None


@dataclass(frozen=True)
class PairedComparison:
    """A planner against the baseline planner on the same scenario, other keys and seeds.

    Differences are planner − baseline, over seeds on which *both* succeeded.
    """

    group: dict[str, str]
    planner: str
    seeds: int
    both_succeeded: int
    success: Interval
    baseline_success: Interval
    delta_operator_inputs: Interval
    delta_time_to_goal_s: Interval


def config_groups(rows: Sequence[Row]) -> list[list[Row]]:
    """The rows grouped by configuration, in sweep order."""
    by_id: dict[str, list[Row]] = {}
    for r in rows:
        by_id.setdefault(r["config_id"], []).append(r)
    return sorted(by_id.values(), key=lambda g: int(g[0]["config_index"]))


def summarize_config(rows: Sequence[Row], label_keys: Sequence[str]) -> ConfigSummary:
    """Statistics of one configuration's episodes."""
    n = len(rows)
    successes = [r for r in rows if _bool(r, "success")]
    confident = [r for r in rows if r["time_to_confident_s"] != ""]
    pmax = _values(rows, "planning_ms_max")
    return ConfigSummary(
        config_id=rows[0]["config_id"],
        index=int(rows[0]["config_index"]),
        labels={k: rows[0][k] for k in label_keys},
        episodes=n,
        success=wilson_interval(len(successes), n),
        time_to_goal_s=mean_interval(_values(successes, "time_to_goal_s")),
        operator_inputs=mean_interval(_values(rows, "operator_inputs")),
        input_fraction=mean_interval(_values(rows, "input_fraction")),
        corrections=mean_interval(_values(rows, "corrections")),
        path_length_m=mean_interval(_values(rows, "path_length_m")),
        steps=mean_interval(_values(rows, "steps")),
        mean_entropy_bits=mean_interval(_values(rows, "mean_entropy_bits")),
        mean_cross_entropy_bits=mean_interval(_values(rows, "mean_cross_entropy_bits")),
        final_cross_entropy_bits=mean_interval(_values(rows, "final_cross_entropy_bits")),
        confident=wilson_interval(len(confident), n),
        time_to_confident_s=mean_interval(_values(confident, "time_to_confident_s")),
        wrong_grasp=wilson_interval(sum(_bool(r, "wrong_grasp") for r in rows), n),
        grasp_requests_ignored=mean_interval(_values(rows, "grasp_requests_ignored")),
        wrong_goal_commitment=wilson_interval(
            sum(_bool(r, "wrong_goal_commitment") for r in rows), n
        ),
        wrong_belief_steps=mean_interval(_values(rows, "wrong_belief_steps")),
        planning_ms_mean=mean_interval(_values(rows, "planning_ms_mean")),
        planning_ms_max=max(pmax) if pmax else None,
    )


def summarize(results: Results) -> list[ConfigSummary]:
    """One :class:`ConfigSummary` per configuration, in sweep order."""
    return [summarize_config(g, results.label_keys) for g in config_groups(results.rows)]


def varied(results: Results, key: str) -> bool:
    """``key`` is swept over at least two values in ``results``."""
    return key in results.label_keys and len({r[key] for r in results.rows}) > 1


def other_keys(results: Results, key: str) -> list[str]:
    """The label keys other than ``key``."""
    return [k for k in results.label_keys if k != key]


def _paired_delta(
    column: str, mine: Mapping[int, Row], ref: Mapping[int, Row], seeds: Sequence[int]
) -> Interval:
    return mean_interval([float(mine[s][column]) - float(ref[s][column]) for s in seeds])


def paired_comparisons(results: Results) -> list[PairedComparison]:
    """Every planner against ``teleop`` (when both are in the sweep), paired by seed."""
    if PLANNER_KEY not in results.label_keys:
        return []
    others = other_keys(results, PLANNER_KEY)
    cells: dict[tuple[str, ...], dict[str, dict[int, Row]]] = {}
    for r in sorted(results.rows, key=lambda r: int(r["config_index"])):
        group = tuple(r[k] for k in others)
        cells.setdefault(group, {}).setdefault(r[PLANNER_KEY], {})[int(r["seed"])] = r
    out: list[PairedComparison] = []
    for group, planners in cells.items():
        base = planners.get(BASELINE_PLANNER)
        if base is None:
            continue
        for planner, by_seed in planners.items():
            if planner == BASELINE_PLANNER:
                continue
            seeds = sorted(set(by_seed) & set(base))
            both = [s for s in seeds if _bool(by_seed[s], "success") and _bool(base[s], "success")]

            out.append(
                PairedComparison(
                    group=dict(zip(others, group, strict=True)),
                    planner=planner,
                    seeds=len(seeds),
                    both_succeeded=len(both),
                    success=wilson_interval(
                        sum(_bool(by_seed[s], "success") for s in seeds), len(seeds)
                    ),
                    baseline_success=wilson_interval(
                        sum(_bool(base[s], "success") for s in seeds), len(seeds)
                    ),
                    delta_operator_inputs=_paired_delta("operator_inputs", by_seed, base, both),
                    delta_time_to_goal_s=_paired_delta("time_to_goal_s", by_seed, base, both),
                )
            )
    return out
