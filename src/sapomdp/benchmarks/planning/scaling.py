"""The computation-load question: decision quality at a fixed time per decision as the number
of objects grows (``sapomdp scaling``).

For every motion space (2D, 3D), number of objects (3, 10, 30, 100, 300 by default) and planner
(POMCP with a wall-clock budget of ``decision_s`` per decision and no simulation cap; hindsight,
which needs no budget, as the reference), ``layouts`` tables of the ``family-load`` scenario
(seeds 0 .. layouts − 1, the same tables for both planners) are run closed loop with the
reactive operator on the kinematic arm. Per episode: success, wrong grasp, operator inputs (as
in :mod:`sapomdp.experiments.metrics`), the wall time per decision (ms) and, for POMCP, the
simulations that fit in it. The goal-belief update (``GoalBeliefUpdater.update``) is timed
apart for every size and space (median of repeated updates, ms).

**This study is time-based by nature**: at a fixed time per decision, how many simulations fit
depends on the machine and on what else runs on it, so decision quality does too. The report
states the machine and the load averages seen while it ran. Episodes are appended to
``scaling.jsonl`` as they finish; a rerun skips the finished ones (resumable).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sapomdp.assembly import run_config
from sapomdp.benchmarks.speed.belief_update import belief_update_ms
from sapomdp.benchmarks.speed.machine import machine
from sapomdp.config import Space, load
from sapomdp.errors import UserError
from sapomdp.experiments.metrics import episode_metrics
from sapomdp.experiments.stats import mean_interval, wilson_interval

SCENARIO = "family-load"
SIZES: tuple[int, ...] = (3, 10, 30, 100, 300)
SPACES: tuple[Space, ...] = (Space.TWO_D, Space.THREE_D)
PLANNERS: tuple[str, ...] = ("pomcp", "hindsight")
#: The simulation cap of the timed POMCP (high enough that the clock always stops it).
UNCAPPED = 1_000_000_000
ROWS_NAME = "scaling.jsonl"


@dataclass(frozen=True)
class ScalingSettings:
    """What one scaling study runs."""

    sizes: tuple[int, ...] = SIZES
    layouts: int = 8
    decision_s: float = 0.1  #: POMCP's wall-clock budget per decision, s
    update_repeats: int = 200  #: timed belief updates per size and space

    def __post_init__(self) -> None:
        if not self.sizes or any(n < 1 for n in self.sizes):
            raise UserError(f"--sizes {list(self.sizes)} must be numbers of objects >= 1")
        if self.layouts < 1:
            raise UserError(f"--layouts {self.layouts} must be >= 1")
        if not self.decision_s > 0:
            raise UserError(f"--decision-s {self.decision_s} must be > 0 s")


def _key(row: dict[str, Any]) -> tuple[str, int, str, int]:
    return (str(row["space"]), int(row["n_objects"]), str(row["planner"]), int(row["seed"]))


def run_episode(space: Space, n: int, planner: str, seed: int, decision_s: float) -> dict[str, Any]:
    """One closed-loop episode of the load family: its metrics and per-decision timings."""
    overrides: dict[str, Any] = {
        "family.n_objects": n,
        "scene.space": space.value,
        "planner.kind": planner,
        "episode.seed": seed,
    }
    if planner == "pomcp":
        overrides |= {"planner.budget_seconds": decision_s, "planner.budget_simulations": UNCAPPED}
    config = load(SCENARIO, overrides)
    result = run_config(config)
    m = episode_metrics(result, config.model.dt)
    decisions = [r for r in result.records if r.grasp_phase is None]
    ms = [r.planning_ms for r in decisions if r.planning_ms > 0]
    sims = [
        int(r.planner_info["simulations"]) for r in decisions if "simulations" in r.planner_info
    ]
    return {
        "space": space.value,
        "n_objects": n,
        "planner": planner,
        "seed": seed,
        "success": bool(m["success"]),
        "wrong_grasp": bool(m["wrong_grasp"]),
        "operator_inputs": int(m["operator_inputs"]),
        "steps": int(m["steps"]),
        "decision_ms_mean": statistics.fmean(ms) if ms else 0.0,
        "decision_ms_max": max(ms) if ms else 0.0,
        "simulations_mean": statistics.fmean(sims) if sims else None,
        "load_average_1min": os.getloadavg()[0],
    }


def read_rows(out_dir: Path) -> list[dict[str, Any]]:
    path = out_dir / ROWS_NAME
    if not path.exists():
        return []
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    return [json.loads(line) for line in lines if line.endswith("\n") and line.strip()]


def run_scaling(
    settings: ScalingSettings, out_dir: Path, progress: Callable[[str], None] | None = None
) -> list[dict[str, Any]]:
    """Run (or resume) the study into ``out_dir/scaling.jsonl``; return every row. Episodes go
    seed-major, so an interrupted study has covered every size evenly."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / ROWS_NAME
    rows = read_rows(out_dir)
    if path.exists():  # drop a line cut off mid-write
        path.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")
    done = {_key(r) for r in rows}
    todo = [
        (space, n, planner, seed)
        for seed in range(settings.layouts)
        for space in SPACES
        for n in settings.sizes
        for planner in PLANNERS
        if (space.value, n, planner, seed) not in done
    ]
    with path.open("a", encoding="utf-8") as f:
        for i, (space, n, planner, seed) in enumerate(todo):
            row = run_episode(space, n, planner, seed, settings.decision_s)
            f.write(json.dumps(row) + "\n")
            f.flush()
            os.fsync(f.fileno())
            rows.append(row)
            if progress is not None:
                progress(f"scaling: {i + 1}/{len(todo)} {space.value} n={n} {planner} seed {seed}")
    return rows


# ------------------------------------------------------------------------------------ report


def summarize(
    rows: Sequence[dict[str, Any]], update_ms: dict[tuple[str, int], float]
) -> list[dict[str, Any]]:
    """One line per space × size × planner: rates with Wilson and means with t intervals."""
    out = []
    for space in SPACES:
        for n in sorted({int(r["n_objects"]) for r in rows}):
            for planner in PLANNERS:
                sel = [
                    r
                    for r in rows
                    if r["space"] == space.value and r["n_objects"] == n and r["planner"] == planner
                ]
                if not sel:
                    continue
                sims = [r["simulations_mean"] for r in sel if r["simulations_mean"] is not None]
                out.append(
                    {
                        "space": space.value,
                        "n_objects": n,
                        "planner": planner,
                        "episodes": len(sel),
                        "success": wilson_interval(sum(r["success"] for r in sel), len(sel)),
                        "wrong_grasps": sum(r["wrong_grasp"] for r in sel),
                        "operator_inputs": mean_interval([r["operator_inputs"] for r in sel]),
                        "decision_ms": mean_interval([r["decision_ms_mean"] for r in sel]),
                        "decision_ms_max": max(r["decision_ms_max"] for r in sel),
                        "simulations": mean_interval(sims) if sims else None,
                        "belief_update_ms": update_ms[(space.value, n)],
                    }
                )
    return out


def _iv(iv: Any, digits: int = 1) -> str:
    if iv is None or iv.estimate is None:
        return "–"
    if iv.low is None or iv.high is None:
        return f"{iv.estimate:.{digits}f}"
    return f"{iv.estimate:.{digits}f} [{iv.low:.{digits}f}, {iv.high:.{digits}f}]"


def markdown(
    lines: Sequence[dict[str, Any]], settings: ScalingSettings, info: dict[str, Any]
) -> str:
    head = [
        "# Decision quality at a fixed time per decision as objects grow",
        "",
        f"POMCP with {settings.decision_s} s of wall-clock search per decision (no simulation "
        "cap) and hindsight (no search; its decision is one QMDP evaluation) on "
        f"{settings.layouts} tables of `{SCENARIO}` per size (seeds 0–{settings.layouts - 1}, "
        "the same tables for both planners), reactive operator, kinematic arm. Success and "
        "wrong grasps with 95 % Wilson intervals, means with 95 % t intervals over tables.",
        "",
        f"Machine: {info['cpu']}, {info['nproc']} logical CPUs, Python {info['python']}, numba "
        f"{info['numba']}. 1-minute load average while it ran: {info['load_min']:.1f}–"
        f"{info['load_max']:.1f} (the machine was shared; POMCP's simulations per decision "
        "depend on it).",
        "",
        "| space | objects | planner | tables | success | wrong grasps | inputs | ms per "
        "decision (mean, max) | simulations per decision | belief update ms |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in lines:
        s = r["success"]
        head.append(
            f"| {r['space']} | {r['n_objects']} | {r['planner']} | {r['episodes']} | "
            f"{round(s.estimate * r['episodes'])}/{r['episodes']} {_iv(s, 2)} | "
            f"{r['wrong_grasps']} | {_iv(r['operator_inputs'])} | "
            f"{_iv(r['decision_ms'])}, {r['decision_ms_max']:.1f} | "
            f"{_iv(r['simulations'], 0)} | {r['belief_update_ms']:.3f} |"
        )
    return "\n".join(head) + "\n"


def plot(lines: Sequence[dict[str, Any]], out: Path) -> None:
    """``scaling.png``: success, wrong grasps, inputs, ms per decision, simulations per
    decision and belief update time against the number of objects (log x)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    panels = [
        ("success", "success rate (95 % Wilson)", False),
        ("wrong_grasps", "wrong grasps per table", False),
        ("operator_inputs", "operator inputs (mean, 95 % t)", False),
        ("decision_ms", "wall ms per decision (mean)", True),
        ("simulations", "POMCP simulations per decision", True),
        ("belief_update_ms", "belief update, ms (median)", True),
    ]
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    styles = {"pomcp": "-o", "hindsight": "--s"}
    colors = {"2d": "C0", "3d": "C1"}
    for ax, (key, title, log_y) in zip(axes.flat, panels, strict=True):
        for space in SPACES:
            for planner in PLANNERS:
                sel = [r for r in lines if r["space"] == space.value and r["planner"] == planner]
                if key == "belief_update_ms" and planner != "pomcp":
                    continue  # the same filter for both planners
                xs, ys, lo, hi = [], [], [], []
                for r in sel:
                    v = r[key]
                    if v is None:
                        continue
                    if key == "wrong_grasps":
                        est, low, high = v / r["episodes"], v / r["episodes"], v / r["episodes"]
                    elif isinstance(v, float):
                        est = low = high = v
                    else:
                        if v.estimate is None:
                            continue
                        est = v.estimate
                        low = v.low if v.low is not None else est
                        high = v.high if v.high is not None else est
                    xs.append(r["n_objects"])
                    ys.append(est)
                    lo.append(max(0.0, est - low))
                    hi.append(max(0.0, high - est))
                if not xs:
                    continue
                label = f"{planner}, {space.value}" if key != "belief_update_ms" else space.value
                ax.errorbar(
                    xs,
                    ys,
                    yerr=[lo, hi],
                    fmt=styles[planner],
                    color=colors[space.value],
                    capsize=2,
                    label=label,
                    ms=4,
                )
        ax.set_xscale("log")
        sizes = sorted({int(r["n_objects"]) for r in lines})
        ax.set_xticks(sizes, [str(n) for n in sizes])
        ax.xaxis.set_minor_formatter(NullFormatter())
        values = [v for line in ax.get_lines() for v in line.get_ydata() if v > 0]
        if log_y and values and max(values) > 10 * min(values):  # log only over decades
            ax.set_yscale("log")
            ax.yaxis.set_major_formatter(ScalarFormatter())
            ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("objects")
        ax.grid(True, alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    axes.flat[5].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def write_scaling_report(settings: ScalingSettings, out_dir: Path) -> Path:
    """Time the belief updates and write ``scaling.md``, ``scaling.json`` and ``scaling.png``."""
    rows = read_rows(out_dir)
    if not rows:
        raise UserError(f"{out_dir / ROWS_NAME} has no finished episodes yet")
    sizes = sorted({int(r["n_objects"]) for r in rows})
    update_ms = {
        (space.value, n): belief_update_ms(n, settings.update_repeats, space)
        for space in SPACES
        for n in sizes
    }
    lines = summarize(rows, update_ms)
    loads = [float(r["load_average_1min"]) for r in rows if math.isfinite(r["load_average_1min"])]
    info = {**machine(), "load_min": min(loads), "load_max": max(loads)}
    plot(lines, out_dir / "scaling.png")
    report = out_dir / "scaling.md"
    report.write_text(
        markdown(lines, settings, info) + "\n![scaling](scaling.png)\n", encoding="utf-8"
    )

    def plain(x: Any) -> Any:
        if dataclasses.is_dataclass(x) and not isinstance(x, type):
            return dataclasses.asdict(x)
        return x

    payload = {
        "settings": dataclasses.asdict(settings),
        "machine": info,
        "lines": [{k: plain(v) for k, v in r.items()} for r in lines],
    }
    (out_dir / "scaling.json").write_text(
        json.dumps(payload, indent=1, default=list) + "\n", encoding="utf-8"
    )
    return report
