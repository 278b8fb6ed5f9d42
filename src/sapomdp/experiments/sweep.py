"""Run a sweep: expand the spec, skip finished episodes, run the rest, append each result.

:func:`run_sweep` is what ``sapomdp sweep SPEC.toml`` calls. Rerunning the same command resumes
an interrupted sweep (see :mod:`sapomdp.experiments.results`). Episodes are handed out
seed-major (every configuration's first seed, then every second seed, ...), so an interrupted
sweep has covered all configurations evenly.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from sapomdp.errors import UserError
from sapomdp.experiments.backends import BackendKind, TaskOutcome, run_local, run_ray
from sapomdp.experiments.results import ResultsStore, curves_path, results_columns
from sapomdp.experiments.spec import (
    Configuration,
    SweepSpec,
    SweepTask,
    expand,
    format_value,
    load_spec,
    spec_id,
    tasks,
)


def default_results_path(spec_file: Path) -> Path:
    """Where results go without ``--out``: ``runs/sweeps/<spec stem>.csv``."""
    return Path("runs") / "sweeps" / f"{spec_file.stem}.csv"


def _duration(seconds: float) -> str:
    s = round(seconds)
    return (
        f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"
    )


class Progress:
    """A one-line progress display with ETA on ``stream`` (redrawn in place on a terminal,
    else printed every ``every_s`` seconds and at the end)."""

    def __init__(
        self, total: int, already: int, stream: IO[str] | None = None, every_s: float = 10.0
    ) -> None:
        self.total = total
        self.done = already
        self.already = already
        self.stream = sys.stderr if stream is None else stream
        self.tty = self.stream.isatty()
        self.every_s = every_s
        self.start = time.perf_counter()
        self._last = -float("inf")
        self.show(force=True)

    def line(self) -> str:
        elapsed = time.perf_counter() - self.start
        ran = self.done - self.already
        remaining = self.total - self.done
        eta = "0:00" if remaining == 0 else _duration(elapsed / ran * remaining) if ran else "?"
        pct = 100.0 * self.done / self.total if self.total else 100.0
        resumed = f" ({self.already} resumed)" if self.already else ""
        return (
            f"sweep: {self.done}/{self.total} episodes{resumed} {pct:3.0f}% "
            f"elapsed {_duration(elapsed)} ETA {eta}"
        )

    def show(self, force: bool = False) -> None:
        now = time.perf_counter()
        if self.tty:
            self.stream.write("\r" + self.line() + "\x1b[K")
            self.stream.flush()
        elif force or now - self._last >= self.every_s:
            self.stream.write(self.line() + "\n")
            self.stream.flush()
            self._last = now

    def advance(self) -> None:
        self.done += 1
        self.show(force=self.done == self.total)

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


@dataclass(frozen=True)
class SweepOutcome:
    """What a finished :func:`run_sweep` did."""

    spec_id: str
    results: Path
    curves: Path
    configurations: int
    episodes: int
    skipped: int
    ran: int
    elapsed_s: float


def sweep_meta(spec: SweepSpec, sid: str, configurations: list[Configuration]) -> dict[str, Any]:
    """The ``.spec.json`` sidecar: what produced the results file."""
    return {
        "spec_id": sid,
        "spec_file": str(spec.path),
        "spec_text": spec.path.read_text(encoding="utf-8") if spec.path.exists() else "",
        "description": spec.description,
        "scenario": spec.scenario,
        "swept_keys": list(spec.swept_keys),
        "seeds": list(spec.seeds),
        "configurations": [
            {
                "config_id": c.config_id,
                "index": c.index,
                "scenario": c.scenario,
                "values": {k: format_value(v) for k, v in c.values.items()},
            }
            for c in configurations
        ],
    }


def plan_sweep(spec: SweepSpec) -> tuple[str, list[Configuration], list[SweepTask]]:
    """Spec id, configurations and tasks (seed-major order) of a spec."""
    configurations = expand(spec)
    sid = spec_id(spec, configurations)
    ordered = sorted(tasks(spec, configurations), key=lambda t: (t.seed, t.index))
    return sid, configurations, ordered


def run_sweep(
    spec_file: str | Path | SweepSpec,
    out: str | Path | None = None,
    *,
    backend: BackendKind = BackendKind.POOL,
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> SweepOutcome:
    """Run (or resume) the sweep in ``spec_file`` (a path, a shipped name or a parsed spec),
    appending to ``out`` (a CSV path).

    ``workers``: processes (local; default all cores) or CPUs of a local Ray instance.
    """
    spec = spec_file if isinstance(spec_file, SweepSpec) else load_spec(spec_file)
    sid, configurations, all_tasks = plan_sweep(spec)
    results = Path(out) if out is not None else default_results_path(spec.path)
    if workers is not None and workers < 1:
        raise UserError(f"--workers {workers} must be >= 1")
    if address is not None and backend is not BackendKind.RAY:
        raise UserError("--address needs --backend ray")
    by_id = {c.config_id: c for c in configurations}
    store = ResultsStore(results, sid, results_columns(spec.swept_keys))
    done = store.open(sweep_meta(spec, sid, configurations))
    todo = [t for t in all_tasks if t.key not in done]
    start = time.perf_counter()
    bar = Progress(len(all_tasks), len(all_tasks) - len(todo)) if progress else None

    def record(outcome: TaskOutcome) -> None:
        c = by_id[outcome.config_id]
        row: dict[str, Any] = {
            "spec_id": sid,
            "config_id": c.config_id,
            "config_index": c.index,
            "scenario": c.scenario,
            **{k: format_value(v) for k, v in c.values.items() if k != "scenario"},
            "seed": outcome.seed,
            **outcome.metrics,
        }
        store.append(row, outcome.curves)
        if on_row is not None:
            on_row(row)
        if bar is not None:
            bar.advance()

    try:
        if backend is BackendKind.RAY:
            run_ray(todo, workers, record, address)
        else:
            import os

            run_local(todo, workers or os.cpu_count() or 1, record)
    finally:
        store.close()
        if bar is not None:
            bar.close()
    return SweepOutcome(
        spec_id=sid,
        results=results,
        curves=curves_path(results),
        configurations=len(configurations),
        episodes=len(all_tasks),
        skipped=len(all_tasks) - len(todo),
        ran=len(todo),
        elapsed_s=time.perf_counter() - start,
    )
