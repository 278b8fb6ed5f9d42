"""The latest valid Twist command holds until it times out; malformed ones are counted and
dropped."""

from __future__ import annotations

import pytest

from sapomdp.ros.bridge import NO_COMMAND, MalformedTwist, TwistMapping, TwistValue
from sapomdp.ros.input_latch import InputLatch

MAPPING = TwistMapping(deadband=0.05, max_abs=10.0, space_dims=3, yaw_as_y=True)


def test_an_input_holds_until_the_timeout() -> None:
    latch = InputLatch(MAPPING, timeout_s=0.3)
    assert latch.current(0.0) == NO_COMMAND  # nothing received yet
    diagonal = latch.offer(TwistValue((0.1, 0.1, 0.0)), now_s=10.0)
    assert diagonal == (0.1, 0.1, 0.0)
    assert latch.current(10.29) == diagonal
    assert latch.current(10.31) == NO_COMMAND
    assert latch.accepted == 1 and latch.dropped == 0


def test_a_malformed_twist_is_counted_and_keeps_the_last_input() -> None:
    latch = InputLatch(MAPPING, timeout_s=1.0)
    minus_z = latch.offer(TwistValue((0.0, 0.0, -0.5)), now_s=0.0)
    assert minus_z == (0.0, 0.0, -0.5)
    with pytest.raises(MalformedTwist):
        latch.offer(TwistValue((float("nan"), 0.0, 0.0)), now_s=0.1)
    with pytest.raises(MalformedTwist):
        latch.offer(TwistValue((0.0, 0.0, 0.0), (0.0, 0.0, 99.0)), now_s=0.2)
    assert (latch.accepted, latch.dropped) == (1, 2)
    assert latch.current(0.5) == minus_z
