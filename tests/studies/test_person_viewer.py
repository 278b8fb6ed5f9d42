"""A person's session through the MuJoCo viewer under Xvfb: keypad presses injected with
xdotool, Enter and the questionnaires piped into stdin, the trial time limit of the protocol
ending the second trial."""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path

import pytest

from sapomdp.autonomy.run_directory import EpisodeSummary, read_step_lines, read_summary
from tests.experiments.conftest import cli_command
from tests.processes import HANG_CEILING_S, die_with_parent, kill_group
from tests.studies.conftest import conditions, write_protocol
from tests.teleop.conftest import teleop_env, xdotool
from tests.teleop.conftest import xvfb as xvfb  # the fixture

pytestmark = pytest.mark.slow

#: trial_seconds (wall clock, the protocol's limit): 20 s leaves a loaded machine time to open
#: the window and show the press before the first trial's limit (it was 8 s).
PROTOCOL = """
scenarios = ["paper"]
trials_per_condition = 1
trial_seconds = 20
[set]
"planner.budget_simulations" = 100
""" + conditions("teleop", "blend")


def _wait(predicate: object, what: str, timeout_s: float = HANG_CEILING_S) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():  # type: ignore[operator]
            return
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


def _first_trial_inputs(study: Path) -> list[str]:
    """The operator inputs of the complete lines of the (first, only) trial's episode so far."""
    files = sorted(study.rglob("episode.jsonl"))
    if not files:
        return []
    lines = files[0].read_text().splitlines(keepends=True)
    return [json.loads(line)["operator_input"] for line in lines if line.endswith("\n")]


def test_a_person_runs_the_protocol_in_the_viewer(xvfb: str, tmp_path: Path) -> None:
    spec = write_protocol(tmp_path, PROTOCOL)
    study = tmp_path / "study"
    log = tmp_path / "stdout.txt"
    answers = "\n" + "30\n" * 6 + "\n" + "10\n" * 6 + "B A\n"  # Enter, TLX, Enter, TLX, ranking
    with log.open("w") as out:
        app = subprocess.Popen(
            cli_command("study", "run", str(spec), "--participant", "P11", "--out", str(study)),
            env=teleop_env(xvfb),
            stdin=subprocess.PIPE,
            stdout=out,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,
            preexec_fn=die_with_parent,
        )
        try:
            assert app.stdin is not None
            app.stdin.write(answers)
            app.stdin.flush()
            _wait(lambda: xdotool(xvfb, "search", "--name", "MuJoCo"), "the viewer window")
            window = xdotool(xvfb, "search", "--name", "MuJoCo").splitlines()[0]
            xdotool(xvfb, "windowfocus", "--sync", window)
            # Paced by the trial's record, not the clock: press once the trial is stepping,
            # and end it once the press shows (before, on a loaded machine, the presses and
            # the quit key all came before the trial's first step: no +x recorded).
            _wait(lambda: bool(_first_trial_inputs(study)), "the first trial's first step")
            pressed_at = 0
            while "+x" not in _first_trial_inputs(study):
                inputs = _first_trial_inputs(study)
                if len(inputs) >= pressed_at + 30 or pressed_at == 0:  # lost press: again
                    pressed_at = len(inputs)
                    xdotool(xvfb, "key", "KP_8")  # +x
                assert app.poll() is None, log.read_text()[-3000:]
                time.sleep(0.05)
            xdotool(xvfb, "key", "KP_Subtract")  # end the first trial
            # the second trial (blend) ends by itself after trial_seconds
            assert app.wait(timeout=HANG_CEILING_S) == 0, log.read_text()[-3000:]
        finally:
            if app.poll() is None:
                kill_group(app)
    entry = json.loads((study / "manifest.json").read_text())["participants"]["P11"]
    assert entry["mode"] == "person:viewer"
    assert [t["status"] for t in entry["trials"]] == ["finished", "finished"]
    assert [entry["questionnaires"][c]["raw_tlx"] for c in ("teleop", "blend")] == [30.0, 10.0]
    assert entry["preference"]["ranking"] == ["blend", "teleop"]
    first = study / entry["trials"][0]["dir"]
    moves = [line["operator_input"] for _, line in read_step_lines(first)]
    assert "+x" in moves
    second = EpisodeSummary.from_json(read_summary(study / entry["trials"][1]["dir"]))
    assert second.planner == "blend" and second.user_inputs == 0
    assert 0 < second.time_s < 20.5  # at most trial_seconds of wall clock at 10 Hz
