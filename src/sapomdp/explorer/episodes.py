"""What the explorer opens: the episodes of a run directory, a teleop session, or every run
directory under a study (or any directory holding run directories), read through
:mod:`sapomdp.autonomy.run_directory`.

``timings.jsonl`` is written line for line with ``episode.jsonl`` (one timing per step), so a
teleop session's timings, whose ``t`` restarts every episode, are paired with its steps by
line."""

from __future__ import annotations

import math
from collections.abc import Mapping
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

#: Object name → goal point (m, workspace frame), in the belief's order.
GoalPoints = dict[str, tuple[float, float, float]]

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
        goal_points: per step, the goal points it recorded (objects that moved, appeared or
            vanished), or ``None`` where they were the configured ones.
    """

    label: str
    run_dir: Path
    number: int
    config: SAConfig
    records: tuple[StepRecord, ...]
    timings: dict[int, Timing]
    video: Path | None
    assistance: tuple[bool, ...]
    goal_points: tuple[GoalPoints | None, ...]


def goal_points_of(line: Mapping[str, Any], where: str = "step") -> GoalPoints | None:
    """A step's ``goal_points`` (``episode.jsonl``: object name → [x, y, z], m), or ``None``
    when it has none (the configured goal points were in force).

    Raises:
        UserError: they are not a mapping of names to three finite numbers.
    """
    raw = line.get("goal_points")
    if raw is None:
        return None
    try:
        points = {str(name): (float(p[0]), float(p[1]), float(p[2])) for name, p in raw.items()}
    except (AttributeError, TypeError, ValueError, IndexError, KeyError):
        raise UserError(f"{where}: goal_points must map names to [x, y, z]") from None
    if not points or not all(math.isfinite(x) for p in points.values() for x in p):
        raise UserError(f"{where}: goal_points must be finite and name at least one object")
    return points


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


def read_timings(run_dir: Path) -> list[Timing]:
    """``timings.jsonl``, line by line (empty when the run has none)."""
    path = run_dir / TIMINGS_FILE
    if not path.exists():
        return []
    return [_timing(line, where) for where, line in read_json_lines(path, f"{path} is missing")]


def read_run(run_dir: Path, label: str) -> list[Episode]:
    """The episodes of one run directory (a teleop session may hold several).

    Raises:
        UserError: not a run directory, or a malformed ``episode.jsonl`` (file and line).
    """
    config = read_run_config(run_dir)
    grouped: dict[int, list[StepRecord]] = {}
    assisted: dict[int, list[bool]] = {}
    goals: dict[int, list[GoalPoints | None]] = {}
    steps: list[tuple[int, int]] = []  # (episode, t) of each line
    for where, line in read_step_lines(run_dir):
        number, assistance = line.get("episode", 1), line.get("assistance", True)
        if not isinstance(number, int):
            raise UserError(f"{where}: episode must be an integer, got {number!r}")
        if not isinstance(assistance, bool):
            raise UserError(f"{where}: assistance must be true or false, got {assistance!r}")
        grouped.setdefault(number, []).append(StepRecord.from_json(line, where))
        assisted.setdefault(number, []).append(assistance)
        goals.setdefault(number, []).append(goal_points_of(line, where))
        steps.append((number, grouped[number][-1].t))
    if not grouped:
        raise UserError(f"{run_dir / EPISODE_FILE}: no steps")
    timings = _timings_by_episode(run_dir, steps)
    video = run_dir / VIDEO_FILE
    single = len(grouped) == 1
    return [
        Episode(
            label=label if single else f"{label} episode {number}",
            run_dir=run_dir,
            number=number,
            config=config,
            records=tuple(records),
            timings=timings.get(number, {}),
            video=video if single and video.exists() else None,
            assistance=tuple(assisted[number]),
            goal_points=tuple(goals[number]),
        )
        for number, records in sorted(grouped.items())
    ]


def _timings_by_episode(
    run_dir: Path, steps: list[tuple[int, int]]
) -> dict[int, dict[int, Timing]]:
    """Each episode's timings by step, from ``steps`` = (episode, ``t``) of every line of
    ``episode.jsonl``: paired line by line when ``timings.jsonl`` has one line per step with
    the same ``t`` (as :class:`~sapomdp.autonomy.run_directory.RunWriter` writes them), else
    by ``t`` for a single episode (and none for a session's episodes)."""
    timings = read_timings(run_dir)
    if len(timings) == len(steps) and all(
        timing.t == t for timing, (_, t) in zip(timings, steps, strict=True)
    ):
        out: dict[int, dict[int, Timing]] = {}
        for timing, (number, t) in zip(timings, steps, strict=True):
            out.setdefault(number, {})[t] = timing
        return out
    numbers = {number for number, _ in steps}
    if len(numbers) == 1:
        return {numbers.pop(): {timing.t: timing for timing in timings}}
    return {}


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
