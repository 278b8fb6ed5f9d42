"""Run one shared-autonomy episode with a simulated operator, recorded to a run directory
(:mod:`sapomdp.autonomy.run_directory`)."""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Protocol

from sapomdp.autonomy.loop import SharedControlLoop
from sapomdp.autonomy.run import Run
from sapomdp.autonomy.run_directory import EpisodeSummary, RunWriter, StepRecord, summarize


class StepObserver(Protocol):
    """Receives every step as it happens (recorders, video writers, progress displays)."""

    def on_step(self, record: StepRecord, loop: SharedControlLoop) -> None: ...

    def close(self) -> None: ...


class _RecorderObserver:
    """A :class:`RunWriter` as a step observer."""

    def __init__(self, writer: RunWriter) -> None:
        self.writer = writer

    def on_step(self, record: StepRecord, loop: SharedControlLoop) -> None:
        self.writer.write_step(record)

    def close(self) -> None:
        self.writer.close()


@dataclass(frozen=True)
class EpisodeResult:
    records: tuple[StepRecord, ...]
    summary: EpisodeSummary


class EpisodeInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM, which the CLI turns into the same) stopped :func:`run_episode`
    between two steps. The run directory is complete for the steps done: ``summary.json``
    (marked ``interrupted``) and every observer closed (the video finalised). ``result``
    holds those steps, for the caller's figures and report."""

    def __init__(self, result: EpisodeResult) -> None:
        super().__init__(f"interrupted after {result.summary.steps} steps")
        self.result = result


#: The signals a run stops on, between two steps.
INTERRUPT_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def _interrupts_between_steps() -> Iterator[None]:
    """Hold SIGINT/SIGTERM that arrive while a step is recorded and observed, and raise
    :class:`KeyboardInterrupt` once it is done: the records, the files and the video always
    agree on the steps done. Outside the main thread (where Python cannot set handlers) a
    no-op."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def hold(signum: int, frame: FrameType | None) -> None:
        pending.append(signum)

    previous = {s: signal.signal(s, hold) for s in INTERRUPT_SIGNALS}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    if pending:
        raise KeyboardInterrupt


def run_episode(
    run: Run,
    out_dir: Path | None = None,
    *,
    observers: Sequence[StepObserver] = (),
    on_progress: Callable[[StepRecord], None] | None = None,
) -> EpisodeResult:
    """Run the operator, planner and arm of ``run`` until an object is grasped (the grasp
    motion's steps included) or ``episode.max_steps``; record to ``out_dir`` if given. Same
    config (seed) → same records. The arm stays open (the run owns it)."""
    config, operator = run.config, run.operator
    operator_rng = run.streams.operator_rng()
    writer = None if out_dir is None else RunWriter(out_dir, config)
    sinks: list[StepObserver] = list(observers)
    if writer is not None:
        sinks.insert(0, _RecorderObserver(writer))
    records: list[StepRecord] = []
    decisions = 0  # control steps with an operator input (the grasp motion's are not)
    setup_start = time.perf_counter()
    try:
        loop = run.loop()

        def emit(record: StepRecord) -> None:
            with _interrupts_between_steps():
                for sink in sinks:
                    sink.on_step(record, loop)
                records.append(record)
            if on_progress is not None:
                on_progress(record)

        initial_planning_ms = loop.last_planning_ms
        start = time.perf_counter()
        setup_s = start - setup_start
        interrupted = False
        try:
            for t in range(config.episode.max_steps):
                operator_input = operator.act(t, loop.ee_position, operator_rng)
                emit(loop.step(operator_input, true_goal=operator.goal_at(t)))
                decisions = t + 1
                if loop.finished:
                    for grasp_record in loop.grasp_records(operator.goal_at(t)):
                        emit(grasp_record)
                    break
        except KeyboardInterrupt:
            interrupted = True
    finally:
        for sink in sinks:
            sink.close()
    true_goal = config.object_names[operator.goal_at(decisions)]
    grasp = loop.grasp_result
    lift = None if grasp is None or interrupted else grasp.lift_height_m
    summary = summarize(
        config,
        records,
        true_goal,
        initial_planning_ms,
        time.perf_counter() - start,
        setup_s,
        lift,
        interrupted=interrupted,
    )
    if writer is not None:
        writer.write_summary(summary)
    result = EpisodeResult(tuple(records), summary)
    if interrupted:
        raise EpisodeInterrupted(result)
    return result
