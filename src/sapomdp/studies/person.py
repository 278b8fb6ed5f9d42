"""A person's trial: the ``sapomdp teleop`` session (:mod:`sapomdp.teleop`) on the Sawyer,
recorded into the trial's run directory, then summarised as one episode.

The participant is told the object to grasp, presses Enter to start, drives with the
viewer's keypad or the terminal's keys, and ends the trial with the quit key once the grasp
is over (the viewer also ends it after the protocol's ``trial_seconds``). The session writes
``episode.jsonl`` (each line with its ``episode`` index and ``assistance`` flag), and its own
summary, kept as ``session.json``; the trial's ``summary.json`` is an
:class:`~sapomdp.autonomy.run_directory.EpisodeSummary` of the session's first episode with the
instructed target as the true goal. Later episodes (the reset key) stay in ``episode.jsonl``
and are not analysed. The session does not report the lift height, so a person's grasp of the
target counts as a success whatever the lift; planning times come from ``timings.jsonl``
(the first plan, made at reset, is not recorded and counts as the first step's).
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import replace
from enum import StrEnum
from pathlib import Path
from typing import TextIO

from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.run_directory import (
    SUMMARY_FILE,
    TIMINGS_FILE,
    EpisodeSummary,
    StepRecord,
    read_step_lines,
    summarize,
)
from sapomdp.errors import UserError
from sapomdp.teleop.keymap import VIEWER_KEYMAP, Action, terminal_keymap

SESSION_FILE = "session.json"


class ParticipantInput(StrEnum):
    """Where a participant's key presses come from (as in ``sapomdp teleop --input``)."""

    VIEWER = "viewer"  #: the MuJoCo viewer window (needs a display)
    TERMINAL = "terminal"  #: keys typed in this terminal


def quit_key(source: ParticipantInput, config: SAConfig) -> str:
    """How the help text names the key that ends a trial."""
    viewer = source is ParticipantInput.VIEWER
    keymap = VIEWER_KEYMAP if viewer else terminal_keymap(config.teleop.terminal_keys)
    return " / ".join(keymap.keys_for(Action.QUIT))


def check_input_available(source: ParticipantInput) -> None:
    """Fail with one line before any trial when the input cannot work here (no display)."""
    if source is ParticipantInput.VIEWER:
        from sapomdp.teleop.viewer import require_display

        require_display()


def wait_until_ready(stdin: TextIO) -> None:
    """Block until the participant presses Enter."""
    if not stdin.readline():
        raise UserError("the input ended while waiting for the participant to press Enter")


def _planning_ms(out_dir: Path) -> list[float]:
    path = out_dir / TIMINGS_FILE
    if not path.exists():
        return []
    return [
        float(json.loads(line)["planning_ms"])
        for line in path.read_text(encoding="utf-8").splitlines()
        if line.strip()
    ]


def first_episode_summary(config: SAConfig, out_dir: Path, wall_s: float) -> EpisodeSummary:
    """The :class:`EpisodeSummary` of the recorded session's first episode, the instructed
    target (``operator.goal``) as the true goal."""
    timings = _planning_ms(out_dir)
    records: list[StepRecord] = []
    for i, (where, line) in enumerate(read_step_lines(out_dir)):
        if int(line.get("episode", 1)) != 1:
            break
        record = StepRecord.from_json(line, where)
        records.append(replace(record, planning_ms=timings[i]) if i < len(timings) else record)
    first_plan = records[0].planning_ms if records else 0.0
    return summarize(config, records, config.operator.goal, first_plan, wall_s)


def run_person_trial(
    config: SAConfig, out_dir: Path, source: ParticipantInput, max_seconds: float | None
) -> EpisodeSummary:
    """Run the teleop session for one trial into ``out_dir``; returns (and writes to
    ``summary.json``) the trial's summary."""
    start = time.perf_counter()
    if source is ParticipantInput.VIEWER:
        from sapomdp.teleop.viewer import run_viewer_teleop

        run_viewer_teleop(config, out_dir, max_seconds=max_seconds)
    else:
        from sapomdp.teleop.devices import InputSource
        from sapomdp.teleop.runner import open_device, run_device_teleop

        device, keymap = open_device(InputSource.TERMINAL, config)
        run_device_teleop(config, out_dir, device, keymap)
    wall_s = time.perf_counter() - start
    os.replace(out_dir / SUMMARY_FILE, out_dir / SESSION_FILE)
    summary = first_episode_summary(config, out_dir, wall_s)
    (out_dir / SUMMARY_FILE).write_text(json.dumps(summary.to_json(), indent=2) + "\n")
    return summary
