"""The run directory: what a run writes, and the one reader and writer of it.

A run directory holds ``episode.jsonl`` (one deterministic JSON object per step, flushed as it
is written, so an interrupted run keeps every finished step), ``timings.jsonl`` (wall-clock
planning time per step and the decision's root statistics, :data:`PLANNER_INFO_KEYS`; kept
apart so ``episode.jsonl`` is reproducible), ``summary.json`` (an
:class:`EpisodeSummary`, or a teleop session's list of them) and ``config.json`` (the exact
configuration, as :func:`sapomdp.config.config_to_json` writes it and
:func:`sapomdp.config.read_run_config` reads it back). Demo, sweeps, teleop, bag export and
dataset export all go through here.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np

from sapomdp.config import CONFIG_FILE, SAConfig, config_to_json
from sapomdp.errors import UserError

EPISODE_FILE = "episode.jsonl"
TIMINGS_FILE = "timings.jsonl"
SUMMARY_FILE = "summary.json"
#: What ``timings.jsonl`` keeps of a decision's planner info, when the planner reports it:
#: POMCP's simulations and per-root-action visits and mean values (action order of the
#: model), and the blend policy's arbitration weight (the robot's share).
PLANNER_INFO_KEYS = ("simulations", "visits", "q_values", "arbitration_weight")


@dataclass(frozen=True)
class StepRecord:
    """What happened in one control step. Positions in the workspace frame, m.

    ``planning_ms`` is the time spent choosing the *next* action at the end of this step; it is
    the only wall-clock field (kept out of ``episode.jsonl`` so runs are reproducible).

    ``reached`` is the object within the goal threshold (hovering ends nothing). ``grasp`` is
    the object being grasped: set on the step that decided the grasp and on every control
    step of the grasp motion, whose phase is ``grasp_phase`` (approach, descend, close, lift;
    ``None`` on the deciding step). ``grasp_ignored``: the operator requested a grasp with no
    object within reach. ``operator_velocity`` is a continuous operator command as given
    (m/s, workspace frame: a stick, a SpaceMouse, a ROS Twist; ``None`` for keys and simulated
    operators, and then absent from ``episode.jsonl``); ``operator_input`` is then its nearest
    key (:meth:`~sapomdp.autonomy.loop.SharedControlLoop.step_velocity`).

    ``goal_points`` are the goal points the belief and the planner used for this step's update
    and next action, object name → point (m), when they are not the configured ones (objects
    moved, appeared or vanished: docs/moving-goals.md); ``None`` otherwise, and then absent
    from ``episode.jsonl``. ``belief`` is over the same goals.

    ``operator_model`` is what the filter believes about the operator beside the goal, after
    this step's update: ``inconsistent`` (the probability that they press keys at random),
    ``reactive`` (under adaptive silence: that they press when the robot does not go their
    way) and ``fast_switching`` (with ``belief.fast_switch_probability`` > 0: that they change
    goals at that rate). ``None`` (absent from ``episode.jsonl``) in records that predate it.
    """

    t: int
    time_s: float
    ee_position: tuple[float, float, float]
    operator_input: str
    operator_goal: str | None
    robot_action: str
    command: tuple[float, float, float]
    belief: dict[str, float]
    entropy_bits: float
    cross_entropy_bits: float | None
    reached: str | None
    next_action: str
    planning_ms: float
    planner_info: dict[str, Any]
    grasp: str | None = None
    grasp_phase: str | None = None
    grasp_ignored: bool = False
    operator_velocity: tuple[float, float, float] | None = None
    goal_points: dict[str, tuple[float, float, float]] | None = None
    operator_model: dict[str, float] | None = None

    def to_json(self) -> dict[str, Any]:
        """The deterministic part, one line of ``episode.jsonl``."""
        line: dict[str, Any] = {
            "t": self.t,
            "time_s": round(self.time_s, 6),
            "ee_position": [round(x, 9) for x in self.ee_position],
            "operator_input": self.operator_input,
            "operator_goal": self.operator_goal,
            "robot_action": self.robot_action,
            "command": [round(x, 9) for x in self.command],
            "belief": {k: round(v, 12) for k, v in self.belief.items()},
            "entropy_bits": round(self.entropy_bits, 12),
            "cross_entropy_bits": (
                None if self.cross_entropy_bits is None else round(self.cross_entropy_bits, 12)
            ),
            "reached": self.reached,
            "next_action": self.next_action,
            "grasp": self.grasp,
            "grasp_phase": self.grasp_phase,
            "grasp_ignored": self.grasp_ignored,
        }
        if self.operator_velocity is not None:
            line["operator_velocity"] = list(self.operator_velocity)
        if self.goal_points is not None:
            line["goal_points"] = {
                name: [round(x, 9) for x in point] for name, point in self.goal_points.items()
            }
        if self.operator_model is not None:
            line["operator_model"] = {k: round(v, 12) for k, v in self.operator_model.items()}
        return line

    @classmethod
    def from_json(cls, line: Mapping[str, Any], where: str = "episode.jsonl") -> StepRecord:
        """A step read back from ``episode.jsonl`` (``planning_ms`` 0, no planner info).

        Raises:
            UserError: a field is missing or of the wrong type (``where`` names the line).
        """
        try:
            ee, command = line["ee_position"], line["command"]
            ce = line["cross_entropy_bits"]
            return cls(
                t=int(line["t"]),
                time_s=_finite(line["time_s"]),
                ee_position=(_finite(ee[0]), _finite(ee[1]), _finite(ee[2])),
                operator_input=str(line["operator_input"]),
                operator_goal=line["operator_goal"],
                robot_action=str(line["robot_action"]),
                command=(_finite(command[0]), _finite(command[1]), _finite(command[2])),
                belief={str(k): _finite(v) for k, v in line["belief"].items()},
                entropy_bits=_finite(line["entropy_bits"]),
                cross_entropy_bits=None if ce is None else _finite(ce),
                reached=line["reached"],
                next_action=str(line["next_action"]),
                planning_ms=0.0,
                planner_info={},
                grasp=line.get("grasp"),
                grasp_phase=line.get("grasp_phase"),
                grasp_ignored=bool(line.get("grasp_ignored", False)),
                operator_velocity=_velocity(line.get("operator_velocity")),
                goal_points=_goal_points(line.get("goal_points")),
                operator_model=_operator_model(line.get("operator_model")),
            )
        except KeyError as exc:
            raise UserError(f"{where}: step has no {exc.args[0]!r}") from None
        except (TypeError, ValueError, IndexError, AttributeError) as exc:
            raise UserError(f"{where}: malformed step ({exc})") from None


def _finite(raw: Any) -> float:
    """A recorded number; NaN and infinities are malformed (``float`` would accept them)."""
    value = float(raw)
    if not math.isfinite(value):
        raise ValueError(f"{raw!r} is not a finite number")
    return value


def _velocity(raw: Any) -> tuple[float, float, float] | None:
    """A recorded ``operator_velocity`` (three numbers, m/s) or ``None``."""
    if raw is None:
        return None
    return (_finite(raw[0]), _finite(raw[1]), _finite(raw[2]))


def _goal_points(raw: Any) -> dict[str, tuple[float, float, float]] | None:
    """Recorded ``goal_points`` (name → three numbers, m) or ``None``."""
    if raw is None:
        return None
    return {str(name): (_finite(p[0]), _finite(p[1]), _finite(p[2])) for name, p in raw.items()}


def _operator_model(raw: Any) -> dict[str, float] | None:
    """Recorded ``operator_model`` (name → probability) or ``None``."""
    if raw is None:
        return None
    return {str(name): _finite(p) for name, p in raw.items()}


@dataclass(frozen=True)
class EpisodeSummary:
    """``summary.json`` of one episode.

    Attributes:
        success: the operator's final goal was grasped and (on an arm with physics) lifted at
            least :data:`MIN_LIFT_M`.
        grasped: the object grasped, or ``None`` (no grasp before ``episode.max_steps``).
        lift_height_m: how far the grasped object rose above its rest, m; ``None`` without a
            grasp or on an arm without physics.
        wrong_grasp: an object other than the operator's final goal was grasped.
        grasp_requests_ignored: the operator's grasp requests with no object within reach.
        reached: the object within reach at the last step (hovering), or ``None``.
        true_goal: the operator's goal at the end.
        steps, time_s: length in control steps and in simulated s.
        wall_time_s, setup_s, real_time_factor: wall-clock s of the control steps, of the
            reset and first plan; simulated / wall time (``None`` if no time passed).
        user_inputs: steps with an operator input.
        final_belief: the belief after the last step, object name → probability.
        mean_entropy_bits, mean_cross_entropy_bits, final_cross_entropy_bits: bits.
        planner, likelihood, operator, backend, space, seed: the configuration's choices.
        planning_ms_mean, planning_ms_max: wall-clock planning time per decision, ms.
        objects: name and position (workspace frame, m) of every object.
        interrupted: the run was stopped (Ctrl-C, SIGTERM) before the episode ended; the
            summary covers the ``steps`` done. Absent from summaries written before it existed
            (read as ``False``).
    """

    success: bool
    grasped: str | None
    lift_height_m: float | None
    wrong_grasp: bool
    grasp_requests_ignored: int
    reached: str | None
    true_goal: str
    steps: int
    time_s: float
    wall_time_s: float
    setup_s: float
    real_time_factor: float | None
    user_inputs: int
    final_belief: dict[str, float]
    mean_entropy_bits: float
    mean_cross_entropy_bits: float | None
    final_cross_entropy_bits: float | None
    planner: str
    likelihood: str
    operator: str
    backend: str
    space: str
    seed: int
    planning_ms_mean: float
    planning_ms_max: float
    objects: list[dict[str, Any]]
    interrupted: bool = False

    def to_json(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_json(cls, raw: Mapping[str, Any], where: str = SUMMARY_FILE) -> EpisodeSummary:
        """Raises :class:`UserError` naming the first missing field (a field with a default
        may be absent)."""
        fields = dataclasses.fields(cls)
        required = [f.name for f in fields if f.default is dataclasses.MISSING]
        missing = [n for n in required if n not in raw]
        if missing:
            raise UserError(f"{where}: summary has no {missing[0]!r}")
        return cls(**{f.name: raw[f.name] for f in fields if f.name in raw})


#: The least lift, m, for a grasp on an arm with physics to count as a success.
MIN_LIFT_M = 0.05


def summarize(
    config: SAConfig,
    records: Sequence[StepRecord],
    true_goal: str,
    initial_planning_ms: float,
    wall_s: float,
    setup_s: float = 0.0,
    lift_height_m: float | None = None,
    interrupted: bool = False,
) -> EpisodeSummary:
    """The summary of a finished (or ``interrupted``) episode.

    ``wall_s`` is the wall-clock time of the control steps (operator, planning, arm, belief,
    recording); ``setup_s`` that of resetting the arm and planning the first action;
    ``lift_height_m`` the grasped object's lift (``None`` without physics).
    """
    reached = records[-1].reached if records else None
    grasped = next((r.grasp for r in records if r.grasp is not None), None)
    lifted = lift_height_m is None or lift_height_m >= MIN_LIFT_M
    planning = [initial_planning_ms] + [r.planning_ms for r in records[:-1]]
    ce = [r.cross_entropy_bits for r in records if r.cross_entropy_bits is not None]
    return EpisodeSummary(
        success=grasped == true_goal and lifted and not interrupted,
        grasped=grasped,
        lift_height_m=None if lift_height_m is None else round(lift_height_m, 6),
        wrong_grasp=grasped is not None and grasped != true_goal,
        grasp_requests_ignored=sum(r.grasp_ignored for r in records),
        reached=reached,
        true_goal=true_goal,
        steps=len(records),
        time_s=round(len(records) * config.model.dt, 6),
        wall_time_s=round(wall_s, 3),
        setup_s=round(setup_s, 3),
        real_time_factor=round(len(records) * config.model.dt / wall_s, 3) if wall_s else None,
        user_inputs=sum(r.operator_input != "none" for r in records),
        final_belief=records[-1].belief if records else {},
        mean_entropy_bits=float(np.mean([r.entropy_bits for r in records])) if records else 0.0,
        mean_cross_entropy_bits=float(np.mean(ce)) if ce else None,
        final_cross_entropy_bits=ce[-1] if ce else None,
        planner=config.planner.kind.value,
        likelihood=config.belief.likelihood.value,
        operator=config.operator.kind.value,
        backend=config.episode.backend.value,
        space=config.scene.space.value,
        seed=config.episode.seed,
        planning_ms_mean=float(np.mean(planning)),
        planning_ms_max=float(np.max(planning)),
        objects=[{"name": o.name, "position": list(o.position)} for o in config.scene.objects],
        interrupted=interrupted,
    )


class RunWriter:
    """Writes a run directory: ``config.json`` on opening, each step to ``episode.jsonl`` and
    its timing to ``timings.jsonl`` (both flushed), ``summary.json`` at the end.

    ``extra`` fields (e.g. a teleop session's ``episode`` index and ``assistance``) are added
    to each step's line by :meth:`write_step`.
    """

    def __init__(self, out_dir: Path, config: SAConfig) -> None:
        self.out_dir = out_dir
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / CONFIG_FILE).write_text(json.dumps(config_to_json(config), indent=2))
        self._episode: IO[str] = (out_dir / EPISODE_FILE).open("w", encoding="utf-8")
        self._timings: IO[str] = (out_dir / TIMINGS_FILE).open("w", encoding="utf-8")

    def write_step(self, record: StepRecord, extra: Mapping[str, Any] | None = None) -> None:
        line = record.to_json() if extra is None else {**extra, **record.to_json()}
        self._episode.write(json.dumps(line) + "\n")
        self._episode.flush()
        timing: dict[str, Any] = {"t": record.t, "planning_ms": round(record.planning_ms, 4)}
        timing |= {k: record.planner_info[k] for k in PLANNER_INFO_KEYS if k in record.planner_info}
        self._timings.write(json.dumps(timing) + "\n")
        self._timings.flush()

    def write_summary(self, summary: EpisodeSummary | Mapping[str, Any]) -> None:
        raw = summary.to_json() if isinstance(summary, EpisodeSummary) else dict(summary)
        (self.out_dir / SUMMARY_FILE).write_text(json.dumps(raw, indent=2) + "\n")

    def close(self) -> None:
        self._episode.close()
        self._timings.close()


def summary_says_interrupted(summary: Mapping[str, Any]) -> bool:
    """``summary.json`` marks a run stopped before its episode ended (Ctrl-C, SIGTERM)."""
    return summary.get("interrupted") is True


def read_summary(run_dir: Path) -> dict[str, Any]:
    """``summary.json`` as a JSON object.

    Raises:
        UserError: missing, unreadable or not an object (one line naming the file).
    """
    path = run_dir / SUMMARY_FILE
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise UserError(f"{run_dir} is not a run directory: {SUMMARY_FILE} is missing") from exc
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise UserError(f"{path}: cannot read JSON ({exc})") from exc
    if not isinstance(summary, dict):
        raise UserError(f"{path}: expected a JSON object")
    return summary


def read_json_lines(path: Path, missing: str) -> Iterator[tuple[str, dict[str, Any]]]:
    """Each non-blank line of the JSON-lines file ``path`` as ``(file:line, object)``.

    Raises:
        UserError: ``missing`` when there is no such file; an unreadable file, a line that is
            not a JSON object.
    """
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError as exc:
        raise UserError(missing) from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"{path}: cannot read ({exc})") from exc
    for lineno, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        where = f"{path}:{lineno}"
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            raise UserError(f"{where}: not JSON ({exc.msg})") from exc
        if not isinstance(record, dict):
            raise UserError(f"{where}: expected a JSON object per line")
        yield where, record


def read_step_lines(run_dir: Path) -> Iterator[tuple[str, dict[str, Any]]]:
    """Each non-blank line of ``episode.jsonl`` as ``(file:line, object)``.

    Raises:
        UserError: missing or unreadable file, a line that is not a JSON object.
    """
    missing = f"{run_dir} is not a run directory: {EPISODE_FILE} is missing"
    return read_json_lines(run_dir / EPISODE_FILE, missing)


def read_steps(run_dir: Path) -> list[StepRecord]:
    """``episode.jsonl`` as :class:`StepRecord` s (validated line by line)."""
    return [StepRecord.from_json(line, where) for where, line in read_step_lines(run_dir)]
