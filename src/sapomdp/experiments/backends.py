"""Where sweep episodes run: a local process pool, or Ray (locally or on a cluster).

Both run :func:`run_task` on the same :class:`~sapomdp.experiments.spec.SweepTask` objects and
hand each outcome to a callback in the driver as soon as it finishes, so results are written
one by one. Episodes depend only on their config and seed (planners must use simulation-count
budgets, ``planner.budget_seconds = 0``), so either backend gives the same rows, apart from the
timing columns (:data:`~sapomdp.experiments.metrics.TIMING_COLUMNS`).
"""

from __future__ import annotations

import importlib.util
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

from sapomdp.assembly import run_config
from sapomdp.errors import UserError
from sapomdp.experiments.metrics import episode_curves, episode_metrics
from sapomdp.experiments.spec import SweepTask

#: The one line for a Ray backend without Ray installed.
RAY_MISSING = "--backend ray needs Ray: pip install 'sapomdp[ray]'"


def require_backend(kind: BackendKind) -> None:
    """Raise the one-line :class:`UserError` of a backend whose library is not installed, before
    a sweep creates anything."""
    if kind is BackendKind.RAY and importlib.util.find_spec("ray") is None:
        raise UserError(RAY_MISSING)


class BackendKind(StrEnum):
    POOL = "pool"  #: a pool of local processes (``--workers``, default all cores)
    RAY = "ray"  #: Ray tasks; ``ray.init()`` locally or ``--address`` of a running cluster


@dataclass(frozen=True)
class TaskOutcome:
    """What a worker sends back for one episode."""

    config_id: str
    seed: int
    metrics: dict[str, Any]
    curves: dict[str, Any]


def run_task(task: SweepTask) -> TaskOutcome:
    """Run one sweep episode (in a worker process) and compute its metrics and curves."""
    result = run_config(task.config)
    return TaskOutcome(
        task.config_id,
        task.seed,
        episode_metrics(result, task.config.model.dt),
        episode_curves(result),
    )


OnOutcome = Callable[[TaskOutcome], None]


def run_local(tasks: Sequence[SweepTask], workers: int, on_outcome: OnOutcome) -> None:
    """Run ``tasks`` on ``workers`` local processes (1: in this process, no pool).

    Outcomes reach ``on_outcome`` in completion order. On an error or Ctrl-C the pending tasks
    are cancelled and the exception propagates; finished outcomes have been delivered.
    """
    if workers < 1:
        raise UserError(f"--workers {workers} must be >= 1")
    if workers == 1:
        for task in tasks:
            on_outcome(run_task(task))
        return
    # fork: workers start at once and need no importable __main__ (scripts, notebooks, tests);
    # the driver holds no threads or locks at this point.
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
    try:
        pending: set[Future[TaskOutcome]] = {pool.submit(run_task, t) for t in tasks}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                on_outcome(future.result())
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _source_root() -> str:
    """The directory ``sapomdp`` is imported from, so local Ray workers import the same code."""
    import sapomdp

    return str(Path(sapomdp.__file__).resolve().parents[1])


#: Ray's node waits a fixed 30 s for its raylet to register (``ray/_private/node.py``, not
#: configurable); on a busy machine it can miss that, so a local start is tried this often.
RAY_START_ATTEMPTS = 3
RAY_START_TIMEOUT = "timed out during startup"


def _start_local_ray(ray: Any, **init_kwargs: Any) -> None:
    """``ray.init(**init_kwargs)``, started again (after a shutdown, with a line on stderr) when
    Ray's own start-up deadline passes; any other failure is raised at once."""
    for attempt in range(1, RAY_START_ATTEMPTS + 1):
        try:
            ray.init(**init_kwargs)
            return
        except Exception as error:  # Ray raises a bare Exception for its start-up deadline
            if RAY_START_TIMEOUT not in str(error) or attempt == RAY_START_ATTEMPTS:
                raise
            ray.shutdown()
            print(
                f"sapomdp: Ray's node missed Ray's 30 s start-up deadline (a busy machine); "
                f"starting it again ({attempt + 1} of {RAY_START_ATTEMPTS})",
                file=sys.stderr,
            )


def run_ray(
    tasks: Sequence[SweepTask],
    workers: int | None,
    on_outcome: OnOutcome,
    address: str | None = None,
) -> None:
    """Run ``tasks`` as Ray tasks (one CPU each) and deliver outcomes as they finish.

    Without ``address`` a local Ray instance is started with ``workers`` CPUs (default: all),
    no dashboard, and workers given this process's ``sapomdp`` source on ``PYTHONPATH``; with
    ``address`` (e.g. ``ray://head:10001`` or ``auto``) the cluster's nodes must have sapomdp
    installed. A Ray instance started here is shut down afterwards.
    """
    try:
        import ray
    except ImportError:
        raise UserError(RAY_MISSING) from None
    started = False
    if not ray.is_initialized():
        if address is None:
            path = os.pathsep.join(
                p for p in (_source_root(), os.environ.get("PYTHONPATH", "")) if p
            )
            _start_local_ray(
                ray,
                num_cpus=workers,
                include_dashboard=False,
                log_to_driver=False,
                runtime_env={"env_vars": {"PYTHONPATH": path}},
            )
        else:
            ray.init(address=address, log_to_driver=False)
        started = True
    pending: list[Any] = []
    try:
        remote = ray.remote(num_cpus=1)(run_task)
        pending = [remote.remote(t) for t in tasks]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                on_outcome(ray.get(ref))
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()
