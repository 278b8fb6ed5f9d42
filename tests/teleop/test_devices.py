"""The device protocol's pieces: the deadband, the viewer's key queue, the device key maps."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sapomdp.autonomy.config import GamepadConfig, SpaceMouseConfig
from sapomdp.teleop.devices import KeyQueue, apply_deadband
from sapomdp.teleop.gamepad import gamepad_keymap
from sapomdp.teleop.keymap import VIEWER_KEYMAP, Action
from sapomdp.teleop.spacemouse import spacemouse_keymap


@given(st.floats(-1.5, 1.5), st.floats(0.0, 0.9))
def test_the_deadband_is_continuous_odd_and_reaches_full_scale(value: float, band: float) -> None:
    out = apply_deadband(value, band)
    assert -1.0 <= out <= 1.0
    assert apply_deadband(-value, band) == -out
    if abs(value) <= band:
        assert out == 0.0
    assert apply_deadband(1.0, band) == 1.0


def test_the_key_queue_hands_over_bound_keys_in_order() -> None:
    queue = KeyQueue(VIEWER_KEYMAP)
    for code in (328, 65, 335):  # Keypad 8, 'A' (the viewer's own), Keypad Enter
        queue.push_code(code)
    assert queue.poll().actions == (Action.MOVE_POS_X, Action.GRASP)
    assert queue.poll().actions == ()


@pytest.mark.parametrize(
    ("keymap", "expected"),
    [
        (
            gamepad_keymap(GamepadConfig()),
            {Action.MOVE_POS_X: "left stick up", Action.GRASP: "A button"},
        ),
        (
            spacemouse_keymap(SpaceMouseConfig()),
            {Action.MOVE_POS_Y: "cap left", Action.GRASP: "left button"},
        ),
    ],
)
def test_device_key_maps_name_the_controls(keymap: object, expected: dict[Action, str]) -> None:
    for action, label in expected.items():
        assert keymap.keys_for(action) == [label]  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    "keymap", [gamepad_keymap(GamepadConfig()), spacemouse_keymap(SpaceMouseConfig())]
)
def test_the_teleop_tutorial_shows_the_generated_device_tables(keymap: object) -> None:
    page = (Path(__file__).resolve().parents[2] / "docs/tutorials/teleop.md").read_text("utf-8")
    assert keymap.markdown_table("control") in page  # type: ignore[attr-defined]
