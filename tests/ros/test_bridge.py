"""The transport-independent bridge: Twist → command rule, payload layouts."""

from __future__ import annotations

import math
import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sapomdp.ros.bridge import (
    DEFAULT_FRAME_ID,
    NO_COMMAND,
    MalformedObjects,
    MalformedTwist,
    MarkerAction,
    MarkerNamespace,
    ObjectMarker,
    StepState,
    TwistMapping,
    TwistValue,
    belief_layout_label,
    objects_from_markers,
    parse_belief_label,
    split_stamp,
    step_messages,
    twist_to_velocity,
)

finite = st.floats(min_value=-5.0, max_value=5.0, allow_nan=False)
MAPPING = TwistMapping()


@given(st.tuples(finite, finite, finite))
def test_the_linear_velocity_above_the_deadband_is_the_command(
    linear: tuple[float, float, float],
) -> None:
    command = twist_to_velocity(TwistValue(linear), MAPPING)
    if math.hypot(*linear) <= MAPPING.deadband:
        assert command == NO_COMMAND
    else:
        assert command == linear  # every axis kept: a diagonal stays diagonal


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 1e9])
@pytest.mark.parametrize("slot", range(6))
def test_non_finite_or_huge_components_are_rejected(bad: float, slot: int) -> None:
    values = [0.5, 0.0, 0.0, 0.0, 0.0, 0.0]
    values[slot] = bad
    with pytest.raises(MalformedTwist):
        twist_to_velocity(TwistValue(tuple(values[:3]), tuple(values[3:])), MAPPING)  # type: ignore[arg-type]


def test_teleop_keys_and_2d() -> None:
    assert twist_to_velocity(TwistValue((0, 0, 0), (0, 0, 1.0)), MAPPING) == (0.0, 1.0, 0.0)
    assert twist_to_velocity(TwistValue((0, 0, 0), (0, 0, -1.0)), MAPPING) == (0.0, -1.0, 0.0)
    no_yaw = TwistMapping(yaw_as_y=False)
    assert twist_to_velocity(TwistValue((0, 0, 0), (0, 0, 1.0)), no_yaw) == NO_COMMAND
    flat = TwistMapping(space_dims=2)
    assert twist_to_velocity(TwistValue((0.1, 0.0, -0.5)), flat) == (0.1, 0.0, 0.0)
    assert twist_to_velocity(TwistValue((0.0, 0.0, -0.5)), flat) == NO_COMMAND
    small = TwistValue((0.04, 0.04, 0.0))  # each axis inside 0.05 m/s, together beyond it
    assert twist_to_velocity(small, MAPPING) == (0.04, 0.04, 0.0)


def _state(probs: tuple[float, ...]) -> StepState:
    return StepState(
        t=3,
        time_s=0.3,
        ee_position=(0.5, 0.0, 1.0),
        operator_input="+x",
        robot_action="+y",
        command_m=(0.01, 0.0, 0.0),
        dt=0.1,
        goal_names=("bowl", "spoon", "lemon"),
        goal_positions=((0.62, -0.15, 0.83), (0.48, 0.2, 0.81), (0.7, 0.16, 0.83)),
        probs=probs,
        entropy_bits=1.0,
        cross_entropy_bits=None,
    )


def test_step_messages_layout() -> None:
    msgs = step_messages(_state((0.1, 0.2, 0.7)), stamp_s=12.5)
    assert msgs.belief.label == "bowl,spoon,lemon"
    assert parse_belief_label(msgs.belief.label) == ("bowl", "spoon", "lemon")
    assert msgs.goal_position == (0.7, 0.16, 0.83)
    assert msgs.command_linear == pytest.approx((0.1, 0.0, 0.0))  # 1 cm per 0.1 s
    spheres = [m for m in msgs.markers if m.ns is MarkerNamespace.OBJECTS]
    assert [m.id for m in spheres] == [0, 1, 2]
    assert spheres[2].scale[0] > spheres[1].scale[0] > spheres[0].scale[0]
    assert spheres[2].rgba[3] > spheres[0].rgba[3]
    assert split_stamp(12.5) == (12, 500_000_000)


def test_names_that_would_break_the_label_are_rejected() -> None:
    with pytest.raises(ValueError, match="must not contain"):
        belief_layout_label(["a,b", "c"])


def _marker(
    text: str,
    position: tuple[float, float, float] = (0.6, 0.0, 0.83),
    action: int = MarkerAction.ADD,
    ns: str = "objects",
    marker_id: int = 0,
    frame_id: str = DEFAULT_FRAME_ID,
) -> ObjectMarker:
    return ObjectMarker(ns, marker_id, int(action), text, frame_id, position)


def test_a_marker_array_is_the_complete_set_of_objects_named_by_text_or_ns_and_id() -> None:
    markers = [
        _marker("bowl", (0.62, -0.15, 0.83)),
        _marker("", (0.5, 0.1, 0.8), ns="seen", marker_id=7),  # no text: <ns>_<id>
        _marker("spoon", action=MarkerAction.DELETE),  # deleted: not present
    ]
    objects = objects_from_markers(markers, DEFAULT_FRAME_ID)
    assert objects == {"bowl": (0.62, -0.15, 0.83), "seen_7": (0.5, 0.1, 0.8)}
    # RViz's convention: DELETEALL drops what came before it in the array
    after_clear = objects_from_markers(
        [_marker("bowl"), _marker("", action=MarkerAction.DELETEALL), _marker("cup")],
        DEFAULT_FRAME_ID,
    )
    assert list(after_clear) == ["cup"]
    assert objects_from_markers([], DEFAULT_FRAME_ID) == {}


@pytest.mark.parametrize(
    ("markers", "problem"),
    [
        ([_marker("bowl", frame_id="map")], "frame 'map'"),
        ([_marker("bowl", (math.nan, 0.0, 0.8))], "not finite"),
        ([_marker("a,b")], "must not contain ','"),
        ([_marker("bowl"), _marker("bowl", marker_id=1)], "two markers"),
        ([_marker("bowl", action=5)], "action 5"),
    ],
)
def test_an_object_message_the_node_cannot_use_names_its_problem(
    markers: list[ObjectMarker], problem: str
) -> None:
    with pytest.raises(MalformedObjects, match=re.escape(problem)):
        objects_from_markers(markers, DEFAULT_FRAME_ID)
