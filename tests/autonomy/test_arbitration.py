"""The arbitrator: the loop's part that combines the operator's input with the robot's action
(fixed blend, confidence blend, direct teleoperation) and says when the robot may act."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from tests.conftest import kinematic_loop

from sapomdp.assembly import build
from sapomdp.autonomy.arbitration import ArbitrationMode, Arbitrator, arbitration_mode
from sapomdp.autonomy.config import AssistFrom, PlannerKind, load_config
from sapomdp.solvers.assistance import BlendPolicy, WeightedPolicy

U = np.array([1.0, 0.0, 0.0])  # the operator's key, step units
A = np.array([0.0, 1.0, 0.0])  # the robot's action, step units


def test_each_mode_combines_as_documented() -> None:
    fixed = Arbitrator(ArbitrationMode.FIXED, 0.3)
    np.testing.assert_allclose(fixed.command(U, True, A, 0.01, None), [0.007, 0.003, 0.0])
    np.testing.assert_allclose(fixed.command(0 * U, False, A, 0.01, None), [0.0, 0.01, 0.0])
    confidence = Arbitrator(ArbitrationMode.CONFIDENCE, 0.3)
    np.testing.assert_allclose(confidence.command(U, True, A, 0.01, 0.8), [0.002, 0.008, 0.0])
    direct = fixed.direct()
    assert direct.mode is ArbitrationMode.OPERATOR_ONLY and not direct.robot_acts
    np.testing.assert_allclose(direct.command(U, True, A, 0.01, None), [0.01, 0.0, 0.0])
    with pytest.raises(ValueError, match="weight"):
        confidence.command(U, True, A, 0.01, None)


def test_the_robot_waits_for_the_first_input_only_when_asked_to() -> None:
    start = Arbitrator(ArbitrationMode.FIXED, 0.3, AssistFrom.START)
    first = Arbitrator(ArbitrationMode.FIXED, 0.3, AssistFrom.FIRST_INPUT)
    assert not start.robot_waits(operator_has_acted=False)
    assert first.robot_waits(operator_has_acted=False)
    assert not first.robot_waits(operator_has_acted=True)


@pytest.mark.parametrize("kind", list(PlannerKind))
def test_build_makes_the_arbitrator_of_the_planner_and_the_config(kind: PlannerKind) -> None:
    config = load_config(
        None,
        [
            'episode.backend="kinematic"',
            f'planner.kind="{kind.value}"',
            "arbitration.weight=0.45",
            'arbitration.assist_from="first_input"',
            'scene.space="2d"',  # PBVI's grid is planar
        ],
    )
    run = build(config)
    assert run.arbitrator == Arbitrator(arbitration_mode(kind), 0.45, AssistFrom.FIRST_INPUT)
    assert (kind is PlannerKind.BLEND) == isinstance(run.policy, WeightedPolicy)


def test_the_confidence_blend_uses_the_weight_the_policy_chose() -> None:
    loop = kinematic_loop('planner.kind="blend"')
    assert isinstance(loop.policy, BlendPolicy)
    decision = loop.policy.weighted_action(loop.belief)
    assert decision.info["arbitration_weight"] == decision.arbitration_weight  # the record's
    record = loop.step(1)  # +x pressed
    a = loop.model.directions[decision.action]
    expected = 0.01 * (
        (1 - decision.arbitration_weight) * loop.model.directions[1]
        + (decision.arbitration_weight * a)
    )
    np.testing.assert_allclose(record.command, expected)


def test_confidence_arbitration_needs_a_policy_that_chooses_the_weight() -> None:
    config = load_config(None, ['episode.backend="kinematic"', 'planner.kind="hindsight"'])
    run = build(config)
    confident = dataclasses.replace(run, arbitrator=Arbitrator(ArbitrationMode.CONFIDENCE, 0.3))
    with pytest.raises(ValueError, match="WeightedPolicy"):
        confident.loop()
