"""The viewer panel's lines fit the window: the long post-grasp line wraps instead of running
off the right edge (the picture itself: tests/teleop/test_viewer_picture.py)."""

from __future__ import annotations

from sapomdp.teleop.overlay import CHAR_PX, MARGIN_PX, fit_lines

POST_GRASP = (
    "episode over, 2 keys ignored: grasped the lemon, lifted 10 cm - "
    "Keypad .: new episode, Keypad -: quit"
)


def test_a_long_line_breaks_at_its_dash_then_between_words() -> None:
    lines = fit_lines(["belief", POST_GRASP], 480)
    columns = (480 - 2 * MARGIN_PX) // CHAR_PX
    assert lines[0] == "belief" and all(len(line) <= columns for line in lines)
    assert lines[1:] == [
        "episode over, 2 keys ignored: grasped the lemon, lifted",
        "  10 cm",
        "  Keypad .: new episode, Keypad -: quit",
    ]


def test_lines_that_fit_are_left_alone() -> None:
    assert fit_lines([POST_GRASP], 1280) == [POST_GRASP]
