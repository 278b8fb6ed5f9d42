"""inputs.jsonl: written by every session, read back with one-line errors, replayed to the same
episode.jsonl (kinematic arm) by the library and by ``sapomdp teleop --input replay``."""

from __future__ import annotations

from pathlib import Path

import pytest
from tests.teleop.conftest import run_sapomdp

from sapomdp.assembly import make_arm
from sapomdp.config import load
from sapomdp.errors import UserError
from sapomdp.teleop.devices import InputFrame
from sapomdp.teleop.input_trace import INPUTS_FILE, read_trace, replay_trace
from sapomdp.teleop.keymap import Action
from sapomdp.teleop.session import TeleopSession

OVERRIDES = ['episode.backend="kinematic"', 'planner.kind="hindsight"']


def _record(out: Path) -> None:
    """A session with keys, an analog push, a reset and a quit after the last step."""
    config = load(None, OVERRIDES)
    session = TeleopSession(config, make_arm(config), out)
    frames = [InputFrame((Action.MOVE_POS_Y,))] + [InputFrame()] * 4
    frames += [InputFrame(velocity_mps=(0.08, 0.06, -0.05))] * 6
    frames += [InputFrame((Action.TOGGLE_ASSISTANCE, Action.RESET), (0.0, 0.0, 0.0))]
    frames += [InputFrame((Action.MOVE_NEG_X,))] * 3
    for frame in frames:
        session.apply(frame)
        session.step()
    session.apply(InputFrame((Action.QUIT,)))
    session.close()


def test_a_replay_reproduces_episode_jsonl_byte_for_byte(tmp_path: Path) -> None:
    _record(tmp_path / "recorded")
    lines = read_trace(tmp_path / "recorded" / INPUTS_FILE)
    assert len(lines) == 16 and not lines[-1].step and lines[-1].frame.actions == (Action.QUIT,)
    config = load(None, OVERRIDES)
    session = TeleopSession(config, make_arm(config), tmp_path / "replayed")
    assert replay_trace(session, lines) == 15
    session.close()
    for name in ("episode.jsonl", INPUTS_FILE):
        recorded = (tmp_path / "recorded" / name).read_bytes()
        assert (tmp_path / "replayed" / name).read_bytes() == recorded


def test_the_cli_replays_with_the_recorded_config(tmp_path: Path) -> None:
    _record(tmp_path / "recorded")
    done = run_sapomdp(
        "teleop",
        "--input",
        "replay",
        str(tmp_path / "recorded" / INPUTS_FILE),
        "--out",
        str(tmp_path / "cli"),
    )
    assert done.returncode == 0, done.stderr
    assert "replayed" in done.stdout and "(15 steps)" in done.stdout
    recorded = (tmp_path / "recorded" / "episode.jsonl").read_bytes()
    assert (tmp_path / "cli" / "episode.jsonl").read_bytes() == recorded


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("not json", "not JSON"),
        ('{"actions": []}', "expected an object with actions, velocity_mps and step"),
        ('{"actions": ["jump"], "velocity_mps": null, "step": true}', "'jump' is not one of"),
        ('{"actions": [], "velocity_mps": [1, 2], "step": true}', "3 numbers"),
        ('{"actions": [], "velocity_mps": [1e9, 0, 0], "step": true}', "exceeds"),
        ('{"actions": [], "velocity_mps": null, "step": 1}', "step must be true or false"),
    ],
)
def test_malformed_lines_are_one_line_errors(tmp_path: Path, line: str, message: str) -> None:
    path = tmp_path / INPUTS_FILE
    path.write_text('{"actions": [], "velocity_mps": null, "step": true}\n' + line + "\n")
    with pytest.raises(UserError, match=message) as err:
        read_trace(path)
    assert f"{path}:2" in str(err.value) and "\n" not in str(err.value)


def test_a_missing_trace_or_config_is_exit_2(tmp_path: Path) -> None:
    (tmp_path / INPUTS_FILE).write_text('{"actions": [], "velocity_mps": null, "step": true}\n')
    for trace, expected in (
        (tmp_path / "nope.jsonl", "does not exist"),
        (tmp_path / INPUTS_FILE, "config.json is missing"),
    ):
        done = run_sapomdp(
            "teleop", "--input", "replay", str(trace), "--out", str(tmp_path / "out")
        )
        assert done.returncode == 2 and expected in done.stderr
        assert len(done.stderr.strip().splitlines()) == 1


def test_an_empty_trace_is_refused(tmp_path: Path) -> None:
    (tmp_path / INPUTS_FILE).write_text("", encoding="utf-8")
    with pytest.raises(UserError, match="has no input lines"):
        read_trace(tmp_path / INPUTS_FILE)


def test_a_reset_drops_the_held_analog_command(tmp_path: Path) -> None:
    config = load(None, OVERRIDES)
    session = TeleopSession(config, make_arm(config), tmp_path / "s")
    session.apply(InputFrame(velocity_mps=(0.08, 0.0, 0.0)))
    session.step()
    session.apply(InputFrame((Action.RESET,)))
    assert session.velocity_mps is None
    record = session.step()
    assert record is not None and record.operator_velocity is None
    session.close()
