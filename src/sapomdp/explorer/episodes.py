"""What the explorer opens: the episodes of a run directory, a teleop session, or every run
directory under a study (or any directory holding run directories), read through
:mod:`sapomdp.autonomy.run_directory`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sapomdp.autonomy.run_directory import (
    EPISODE_FILE,
    TIMINGS_FILE,
    StepRecord,
    read_json_lines,
    read_step_lines,
)
from sapomdp.config import SAConfig, read_run_config
from sapomdp.errors import UserError

#: The video ``sapomdp demo`` renders on the Sawyer (:data:`sapomdp.robot.video.VIDEO_NAME`).
VIDEO_FILE = "episode.mp4"


@dataclass(frozen=True)
class Timing:
    """One line of ``timings.jsonl``: wall-clock planning time (ms) of the decision at the
    end of step ``t`` and what the planner reported of its root (``None`` when it did not)."""

    t: int
    planning_ms: float
    simulations: int | None = None
    visits: tuple[int, ...] | None = None
    q_values: tuple[float, ...] | None = None
    arbitration_weight: float | None = None


@dataclass(frozen=True)
class Episode:
    """One episode to show.

    Attributes:
        label: how the viewer names it (the run directory relative to what was opened, and
            the session's episode number for a teleop session).
        run_dir: its run directory.
        number: the ``episode`` index of a teleop session's steps (1 otherwise).
        config: the run's configuration.
        records: its steps, in order.
        timings: planning time and root statistics by step ``t``.
        video: the camera video of the episode, or ``None``.
        assistance: per step, whether assistance was on (a teleop session's ``assistance``;
            always on in other runs).
    """

    label: str
    run_dir: Path
    number: int
    config: SAConfig
    records: tuple[StepRecord, ...]
    timings: dict[int, Timing]
    video: Path | None
    assistance: tuple[bool, ...]


def _timing(line: dict[str, Any], where: str) -> Timing:
    try:
        visits, q = line.get("visits"), line.get("q_values")
        weight = line.get("arbitration_weight")
        simulations = line.get("simulations")
        return Timing(
            t=int(line["t"]),
            planning_ms=float(line["planning_ms"]),
            simulations=None if simulations is None else int(simulations),
            visits=None if visits is None else tuple(int(v) for v in visits),
            q_values=None if q is None else tuple(float(v) for v in q),
            arbitration_weight=None if weight is None else float(weight),
        )
    except KeyError as exc:
        raise UserError(f"{where}: timing has no {exc.args[0]!r}") from None
    except (TypeError, ValueError) as exc:
        raise UserError(f"{where}: malformed timing ({exc})") from None


def read_timings(run_dir: Path) -> dict[int, Timing]:
    """``timings.jsonl`` by step (empty when the run has none)."""
    path = run_dir / TIMINGS_FILE
    if not path.exists():
        return {}
    lines = read_json_lines(path, f"{path} is missing")
    return {timing.t: timing for timing in (_timing(line, where) for where, line in lines)}


def read_run(run_dir: Path, label: str) -> list[Episode]:
    """The episodes of one run directory (a teleop session may hold several).

    Raises:
        UserError: not a run directory, or a malformed ``episode.jsonl`` (file and line).
    """
    config = read_run_config(run_dir)
    grouped: dict[int, list[StepRecord]] = {}
    assisted: dict[int, list[bool]] = {}
    for where, line in read_step_lines(run_dir):
        number, assistance = line.get("episode", 1), line.get("assistance", True)
        if not isinstance(number, int):
            raise UserError(f"{where}: episode must be an integer, got {number!r}")
        if not isinstance(assistance, bool):
            raise UserError(f"{where}: assistance must be true or false, got {assistance!r}")
        grouped.setdefault(number, []).append(StepRecord.from_json(line, where))
        assisted.setdefault(number, []).append(assistance)
    if not grouped:
        raise UserError(f"{run_dir / EPISODE_FILE}: no steps")
    timings = read_timings(run_dir)
    video = run_dir / VIDEO_FILE
    single = len(grouped) == 1
    return [
        Episode(
            label=label if single else f"{label} episode {number}",
            run_dir=run_dir,
            number=number,
            config=config,
            records=tuple(records),
            timings=timings if single else {},
            video=video if single and video.exists() else None,
            assistance=tuple(assisted[number]),
        )
        for number, records in sorted(grouped.items())
    ]


def find_episodes(path: Path) -> list[Episode]:
    """Every episode under ``path``: a run directory itself, or every run directory below it
    (a study's trials, a folder of runs), in path order.

    Raises:
        UserError: ``path`` does not exist, holds no run directory, or a run is malformed.
    """
    if not path.exists():
        raise UserError(f"{path} does not exist")
    if not path.is_dir():
        raise UserError(f"{path} is not a run directory (a directory with {EPISODE_FILE})")
    if (path / EPISODE_FILE).exists():
        return read_run(path, path.name or str(path))
    runs = sorted(p.parent for p in path.rglob(EPISODE_FILE) if ".partial" not in str(p.parent))
    if not runs:
        raise UserError(
            f"{path} is not a run directory: no {EPISODE_FILE} in it or below it (a sweep "
            "keeps per-episode metrics only; open the run directories of demo, teleop or a "
            "study)"
        )
    episodes: list[Episode] = []
    for run_dir in runs:
        episodes.extend(read_run(run_dir, str(run_dir.relative_to(path))))
    return episodes
