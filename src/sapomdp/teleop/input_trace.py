"""The input trace of a teleop session, ``inputs.jsonl``, and its replay.

Every session writes, beside ``episode.jsonl``, one JSON object per control step (and one
for presses after the last step), in order:

``{"actions": ["+x", "grasp", ...], "velocity_mps": [vx, vy, vz] | null, "step": true}``

- ``actions``: the :class:`~sapomdp.teleop.keymap.Action` values handled since the previous
  line, in order (key and button presses: moves, ``grasp``, ``assistance``, ``reset``,
  ``help``, ``quit``);
- ``velocity_mps``: the analog command held at that step (m/s, workspace frame; ``null`` for a
  key device);
- ``step``: a control step followed (``false`` only on a last line of presses after the last
  step, e.g. the quit).

Replaying the lines (:func:`replay_trace`: handle the actions, hold the velocity, step) with
the recorded ``config.json`` gives the same ``episode.jsonl`` byte for byte: the loop is
deterministic given its inputs, whatever the wall clock did while they were recorded.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Protocol

from sapomdp.autonomy.run_directory import read_json_lines
from sapomdp.errors import UserError
from sapomdp.teleop.devices import InputFrame, Velocity
from sapomdp.teleop.keymap import Action

INPUTS_FILE = "inputs.jsonl"

#: Largest analog command a trace may hold, m/s (larger means a corrupt file).
MAX_TRACE_SPEED_MPS = 100.0


@dataclass(frozen=True)
class TraceLine:
    """One line of ``inputs.jsonl``: the presses handled since the last line, the analog
    command the session held then (the device's latest, m/s; ``None`` without one), and whether
    a control step followed."""

    frame: InputFrame
    step: bool


class InputTraceWriter:
    """Appends :class:`TraceLine` s to ``out_dir/inputs.jsonl``, flushed line by line."""

    def __init__(self, out_dir: Path) -> None:
        out_dir.mkdir(parents=True, exist_ok=True)
        self._file: IO[str] = (out_dir / INPUTS_FILE).open("w", encoding="utf-8")

    def write(self, actions: Sequence[Action], velocity_mps: Velocity | None, step: bool) -> None:
        line = {
            "actions": [a.value for a in actions],
            "velocity_mps": None if velocity_mps is None else list(velocity_mps),
            "step": step,
        }
        self._file.write(json.dumps(line) + "\n")
        self._file.flush()

    def close(self) -> None:
        self._file.close()


def _velocity(raw: Any, where: str) -> Velocity | None:
    if raw is None:
        return None
    if not isinstance(raw, list) or len(raw) != 3:
        raise UserError(f"{where}: velocity_mps must be null or 3 numbers (m/s), got {raw!r}")
    for v in raw:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise UserError(f"{where}: velocity_mps {raw!r} must hold finite numbers (m/s)")
        if abs(v) > MAX_TRACE_SPEED_MPS:
            raise UserError(f"{where}: velocity_mps {raw!r} exceeds {MAX_TRACE_SPEED_MPS} m/s")
    return (float(raw[0]), float(raw[1]), float(raw[2]))


def _actions(raw: Any, where: str) -> tuple[Action, ...]:
    valid = [a.value for a in Action]
    if not isinstance(raw, list):
        raise UserError(f"{where}: actions must be a list of {', '.join(valid)}")
    for value in raw:
        if value not in valid:
            raise UserError(f"{where}: action {value!r} is not one of {', '.join(valid)}")
    return tuple(Action(v) for v in raw)


def read_trace(path: Path) -> list[TraceLine]:
    """The lines of an ``inputs.jsonl``.

    Raises:
        UserError: the file is missing or unreadable, or a line is malformed (one line naming
            the file, the line and what is allowed).
    """
    lines = []
    for where, raw in read_json_lines(path, f"input trace {path} does not exist"):
        if set(raw) != {"actions", "velocity_mps", "step"}:
            raise UserError(f"{where}: expected an object with actions, velocity_mps and step")
        if not isinstance(raw["step"], bool):
            raise UserError(f"{where}: step must be true or false")
        frame = InputFrame(_actions(raw["actions"], where), _velocity(raw["velocity_mps"], where))
        lines.append(TraceLine(frame, raw["step"]))
    if not lines:
        raise UserError(f"input trace {path} has no input lines (nothing to replay)")
    return lines


class ReplayTarget(Protocol):
    """What a trace is replayed into (a :class:`~sapomdp.teleop.session.TeleopSession`)."""

    def apply(self, frame: InputFrame) -> None: ...

    def step(self) -> object: ...


def replay_trace(session: ReplayTarget, lines: Sequence[TraceLine]) -> int:
    """Feed ``lines`` to ``session`` as recorded (no waiting); returns the control steps run."""
    steps = 0
    for line in lines:
        session.apply(line.frame)
        if line.step:
            session.step()
            steps += 1
    return steps
