"""Recorded episodes as arrays, the one input of every dataset writer.

A run directory of ``sapomdp demo`` holds one episode; one of ``sapomdp teleop`` holds one per
``"episode"`` index of its ``episode.jsonl``. Sweeps keep per-episode metrics (a results CSV and
curves), not steps, so they cannot be exported: :func:`read_run_episodes` says so.

Arrays follow the Gymnasium environment (:mod:`sapomdp.envs`): observation ``k`` is the state
*after* control step ``k`` (``k = 0``: the start, the end effector at ``scene.ee_start``, the
prior belief, no input), action ``k`` (``k < n``) the step taken from it. Positions are in the
workspace frame, m.

- ``ee_position`` (n+1, 3), ``belief`` (n+1, N), ``operator_input`` (n+1,): observations;
- ``robot_action`` (n,): the SAPOMDP action index the robot applied (``grasp`` during the grasp
  motion); ``command`` (n, 3): the assisted displacement after arbitration, m;
- ``intent`` (n+1,): the operator's goal index at each step (``intent[k]`` is the goal during
  step ``k``; the last repeats the final goal); when the run did not record it (a person at
  the keys) the object the episode grasped, else −1 (``intent_source`` says which);
- ``reward`` (n,): the SAPOMDP's reward of each real transition toward the intent (0 during the
  grasp motion and when the intent is unknown); ``terminated``: the episode ended in a grasp.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sapomdp.autonomy.belief_filter import initial_goal_belief
from sapomdp.autonomy.config import SAConfig, config_from_mapping
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.run_directory import (
    CONFIG_FILE,
    EPISODE_FILE,
    StepRecord,
    read_step_lines,
    read_summary,
    summary_says_interrupted,
)
from sapomdp.errors import UserError
from sapomdp.robot.video import VIDEO_NAME

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: ``grasp_phase`` codes: 0 before the grasp, then the grasp motion's phases.
GRASP_PHASES: tuple[str, ...] = ("none", "decide", "approach", "descend", "close", "lift")


class IntentSource(StrEnum):
    RECORDED = "recorded"  #: the simulated operator's goal, step by step
    HINDSIGHT = "hindsight"  #: not recorded (a person drove): the object grasped
    UNKNOWN = "unknown"  #: neither: ``intent`` is −1


@dataclass(frozen=True)
class DatasetEpisode:
    """One episode as arrays (see the module doc for shapes and frames)."""

    run_dir: Path
    episode: int
    config: SAConfig
    object_names: tuple[str, ...]
    goal_positions: FloatArray
    action_names: tuple[str, ...]
    input_names: tuple[str, ...]
    time_s: FloatArray
    ee_position: FloatArray
    belief: FloatArray
    operator_input: IntArray
    intent: IntArray
    intent_source: IntentSource
    robot_action: IntArray
    command: FloatArray
    grasp_phase: IntArray
    reward: FloatArray
    terminated: bool
    truncated: bool
    grasped: str | None
    video: Path | None
    #: the run was stopped (Ctrl-C, SIGTERM) during this, its last episode: ``truncated``
    interrupted: bool = False

    @property
    def steps(self) -> int:
        return len(self.robot_action)


def _index(names: Sequence[str], value: str, what: str, where: str) -> int:
    if value not in names:
        raise UserError(f"{where}: {what} {value!r} is not one of {', '.join(names)}")
    return names.index(value)


def _belief_row(record: StepRecord, names: Sequence[str], where: str) -> list[float]:
    """The step's belief in the order of ``names``; every object must be in it."""
    missing = [g for g in names if g not in record.belief]
    if missing:
        raise UserError(f"{where}: step {record.t} has no belief for {', '.join(missing)}")
    return [record.belief[g] for g in names]


def _read_config(run_dir: Path) -> SAConfig:
    path = run_dir / CONFIG_FILE
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UserError(f"{run_dir} is not a run directory: {CONFIG_FILE} is missing") from None
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise UserError(f"{path}: cannot read JSON ({exc})") from None
    return config_from_mapping(raw)


def _check_exportable(run_dir: Path) -> None:
    if run_dir.is_file() or (run_dir.is_dir() and not (run_dir / EPISODE_FILE).exists()):
        csvs = [run_dir] if run_dir.suffix == ".csv" else sorted(run_dir.glob("*.csv"))
        if run_dir.is_file() or csvs:
            raise UserError(
                f"{run_dir} looks like a sweep's results: sweeps keep per-episode metrics, not "
                "steps; exportable runs are run directories of `sapomdp demo` and "
                "`sapomdp teleop` (with episode.jsonl)"
            )
    if not run_dir.exists():
        raise UserError(f"run directory {run_dir} does not exist")


def read_run_episodes(run_dir: Path) -> list[DatasetEpisode]:
    """Every episode of a demo or teleop run directory.

    Raises:
        UserError: not a run directory (e.g. a sweep's results), or a malformed file.
    """
    _check_exportable(run_dir)
    config = _read_config(run_dir)
    interrupted = summary_says_interrupted(read_summary(run_dir))  # finished or interrupted
    grouped: dict[int, list[StepRecord]] = {}
    for where, line in read_step_lines(run_dir):
        grouped.setdefault(int(line.get("episode", 1)), []).append(
            StepRecord.from_json(line, where)
        )
    if not grouped:
        raise UserError(f"{run_dir / EPISODE_FILE}: no steps")
    video = run_dir / VIDEO_NAME
    single = len(grouped) == 1
    last = max(grouped)
    return [
        _episode(
            run_dir,
            number,
            records,
            config,
            video if single and video.exists() else None,
            interrupted=interrupted and number == last,
        )
        for number, records in sorted(grouped.items())
    ]


def _episode(
    run_dir: Path,
    number: int,
    records: list[StepRecord],
    config: SAConfig,
    video: Path | None,
    interrupted: bool = False,
) -> DatasetEpisode:
    model = SharedAutonomyPOMDP.from_config(config)
    names = config.object_names
    actions, inputs = tuple(model.action_names()), tuple(model.observation_names())
    where = str(run_dir / EPISODE_FILE)
    n = len(records)
    ee = np.array([config.scene.ee_start, *(r.ee_position for r in records)], dtype=np.float64)
    prior = initial_goal_belief(config).probs
    belief = np.array([prior, *(_belief_row(r, names, where) for r in records)], dtype=np.float64)
    operator_input = np.array(
        [0, *(_index(inputs, r.operator_input, "operator_input", where) for r in records)]
    )
    robot_action = np.array([_index(actions, r.robot_action, "action", where) for r in records])
    grasped = next((r.grasp for r in records if r.grasp is not None), None)
    recorded = [r.operator_goal for r in records]
    if all(g is not None for g in recorded):
        source = IntentSource.RECORDED
        goals = [_index(names, str(g), "operator_goal", where) for g in recorded]
    elif grasped is not None:
        source, goals = IntentSource.HINDSIGHT, [_index(names, grasped, "grasp", where)] * n
    else:
        source, goals = IntentSource.UNKNOWN, [-1] * n
    phases = np.array(
        [
            _index(GRASP_PHASES, r.grasp_phase, "grasp_phase", where)
            if r.grasp_phase is not None
            else (1 if r.grasp is not None else 0)
            for r in records
        ]
    )
    reward = np.zeros(n)
    for k, (record, goal) in enumerate(zip(records, goals, strict=True)):
        if goal < 0 or phases[k] > 1:
            continue
        if record.grasp is not None:
            reward[k] = model.grasp_reward(names.index(record.grasp), goal)
        else:
            reward[k] = model.move_reward(ee[k], ee[k + 1], goal)
    terminated = grasped is not None
    return DatasetEpisode(
        run_dir=run_dir,
        episode=number,
        config=config,
        object_names=names,
        goal_positions=model.environment.goals.copy(),
        action_names=actions,
        input_names=inputs,
        time_s=np.arange(n + 1) * model.dt,
        ee_position=ee,
        belief=belief,
        operator_input=operator_input.astype(np.int64),
        intent=np.array([*goals, goals[-1]], dtype=np.int64),
        intent_source=source,
        robot_action=robot_action.astype(np.int64),
        command=np.array([r.command for r in records], dtype=np.float64),
        grasp_phase=phases.astype(np.int64),
        reward=reward,
        terminated=terminated,
        truncated=not terminated and (n >= config.episode.max_steps or interrupted),
        grasped=grasped,
        video=video,
        interrupted=interrupted,
    )


def read_episodes(run_dirs: Sequence[Path]) -> list[DatasetEpisode]:
    """The episodes of every run directory, in order; all must have the same objects."""
    seen: set[Path] = set()
    for run_dir in run_dirs:
        resolved = Path(run_dir).resolve()
        if resolved in seen:
            raise UserError(f"{run_dir} is given twice; export each run once")
        seen.add(resolved)
    episodes = [e for d in run_dirs for e in read_run_episodes(d)]
    first = episodes[0]
    for e in episodes[1:]:
        if e.object_names != first.object_names or e.action_names != first.action_names:
            raise UserError(
                f"{e.run_dir}: objects {', '.join(e.object_names)} and {len(e.action_names)} "
                f"actions differ from {first.run_dir}'s ({', '.join(first.object_names)}, "
                f"{len(first.action_names)}); export runs of one scene together"
            )
    return episodes


def summary_of(episode: DatasetEpisode) -> dict[str, Any]:
    """Per-episode metadata every format stores."""
    return {
        "run_dir": str(episode.run_dir),
        "episode": episode.episode,
        "steps": episode.steps,
        "grasped": episode.grasped,
        "intent_source": episode.intent_source.value,
        "true_goal": (
            episode.object_names[int(episode.intent[-1])] if episode.intent[-1] >= 0 else None
        ),
        "return": float(episode.reward.sum()),
        "seed": episode.config.episode.seed,
        "planner": episode.config.planner.kind.value,
        "operator": episode.config.operator.kind.value,
        "backend": episode.config.episode.backend.value,
    }
