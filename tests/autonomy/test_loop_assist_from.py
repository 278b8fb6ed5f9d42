"""``arbitration.assist_from``: with ``first_input`` the robot holds still and grasps nothing
until the operator first acts in an episode; ``start`` (the default) assists from step one."""

from __future__ import annotations

import numpy as np
import pytest
from tests.conftest import kinematic_loop


def test_by_default_a_silent_start_is_assisted_on_the_prior() -> None:
    loop = kinematic_loop()
    start = loop.ee_position
    records = [loop.step(0) for _ in range(5)]
    assert not loop.robot_waiting
    assert float(np.linalg.norm(loop.ee_position - start)) > 0.02
    assert all(r.robot_action != "stay" for r in records)


def test_first_input_holds_the_robot_until_the_operator_acts_then_assists() -> None:
    loop = kinematic_loop('arbitration.assist_from="first_input"')
    start = loop.ee_position
    silent = [loop.step(0) for _ in range(20)]
    assert loop.robot_waiting and not loop.finished
    np.testing.assert_array_equal(loop.ee_position, start)
    assert {r.robot_action for r in silent} == {"stay"} and all(r.grasp is None for r in silent)
    assert silent[-1].next_action != "stay"  # the planner keeps planning on the belief
    pressed = loop.step(1)  # +x: from here on the robot assists
    assert not loop.robot_waiting and pressed.robot_action != "stay"
    after = [loop.step(0) for _ in range(3)]
    assert all(r.robot_action != "stay" for r in after)
    assert float(np.linalg.norm(loop.ee_position - start)) > 0.02
    loop.reset()  # a new episode waits again
    assert loop.robot_waiting


def test_first_input_gates_an_outside_agents_action_and_a_grasp_request_counts() -> None:
    loop = kinematic_loop(
        'arbitration.assist_from="first_input"', "scene.ee_start=[0.7, 0.16, 0.88]"
    )
    start = loop.ee_position
    record = loop.step(0, robot_action=loop.model.grasp)  # over the lemon, operator silent
    assert record.grasp is None and not loop.finished
    np.testing.assert_array_equal(loop.ee_position, start)
    record = loop.step(loop.model.grasp)  # the operator asks to grasp: that is acting
    assert record.grasp == "lemon" and loop.finished


@pytest.mark.parametrize(
    "overrides",
    [
        (),
        ('belief.silence="reactive"',),
        ('belief.likelihood="seed"',),
        ('model.prior="uniform"',),
    ],
    ids=["progress", "reactive silence", "seed", "uniform prior"],
)
def test_nothing_in_the_belief_moves_before_the_first_input(overrides: tuple[str, ...]) -> None:
    """Before the operator acts, 300 silent steps leave the belief exactly the prior (the
    goal-switch prediction alone used to pull the default goal from 0.60 to 0.53 by step 192);
    the first key press is the first evidence."""
    loop = kinematic_loop('arbitration.assist_from="first_input"', *overrides)
    prior = loop.belief
    records = [loop.step(0) for _ in range(300)]
    assert loop.robot_waiting
    assert all(r.belief == prior.as_dict() for r in records)
    np.testing.assert_array_equal(loop.belief.log_joint, prior.log_joint)
    pressed = loop.step(3)  # +y
    assert not loop.robot_waiting
    assert pressed.belief != prior.as_dict()


def test_with_first_input_the_first_pressed_step_matches_a_fresh_start() -> None:
    """Waiting changes nothing that follows: after N silent steps, the first press updates the
    belief exactly as it does on the very first step of an episode."""
    waited = kinematic_loop('arbitration.assist_from="first_input"')
    for _ in range(50):
        waited.step(0)
    fresh = kinematic_loop('arbitration.assist_from="first_input"')
    assert waited.step(3).belief == fresh.step(3).belief
