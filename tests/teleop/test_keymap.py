"""Key bindings: no clash with the MuJoCo viewer, every action reachable, help generated."""

from __future__ import annotations

from pathlib import Path

import pytest

from sapomdp.teleop.keymap import (
    TERMINAL_KEYMAP,
    VIEWER_KEYMAP,
    VIEWER_RESERVED_CODES,
    Action,
    KeyBinding,
    KeyMap,
)


def test_viewer_keys_avoid_the_viewers_own_shortcuts() -> None:
    import mujoco  # not at module level: the OpenGL backend is chosen before MuJoCo loads

    # The viewer's visualisation / rendering toggles, straight from MuJoCo.
    shortcut_chars = {row[2] for row in (*mujoco.mjVISSTRING, *mujoco.mjRNDSTRING) if row[2]}
    viewer_codes = {ord(c.upper()) for c in shortcut_chars}
    assert viewer_codes <= VIEWER_RESERVED_CODES
    assert not VIEWER_KEYMAP.codes() & VIEWER_RESERVED_CODES


@pytest.mark.parametrize("keymap", [VIEWER_KEYMAP, TERMINAL_KEYMAP])
def test_every_action_has_a_key_and_appears_in_the_help(keymap: KeyMap) -> None:
    help_lines = keymap.help_lines()
    assert len(help_lines) == len(Action)
    for action, line in zip(Action, help_lines, strict=True):
        assert keymap.keys_for(action)
        assert keymap.keys_for(action)[0] in line
    assert keymap.action_for(keymap.bindings[0].code) is keymap.bindings[0].action
    assert keymap.action_for("no such key") is None
    assert keymap.markdown_table().count("\n") == len(Action) + 1


def test_duplicate_codes_are_rejected() -> None:
    with pytest.raises(ValueError, match="bound twice"):
        KeyMap((KeyBinding("w", "w", Action.MOVE_POS_X), KeyBinding("w", "w", Action.QUIT)))


@pytest.mark.parametrize("keymap", [VIEWER_KEYMAP, TERMINAL_KEYMAP])
def test_the_teleop_tutorial_shows_the_generated_key_tables(keymap: KeyMap) -> None:
    page = (Path(__file__).resolve().parents[2] / "docs/tutorials/teleop.md").read_text("utf-8")
    assert keymap.markdown_table() in page
