"""The loop's goals follow the objects an arm senses (docs/moving-goals.md): a moved object is
planned for where it is by POMCP's compiled model, hindsight and blend; objects that appear and
vanish change the goal set with the belief a distribution throughout; PBVI says once that it
cannot follow. The arm is the ROS node's external arm without ROS (its pose answered at once by
integrating the commanded velocity; its objects fed as the object topic would)."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from tests.autonomy.goals_setup import PAPER, integrating_arm

from sapomdp.assembly import build
from sapomdp.autonomy.belief_filter import make_belief_filter
from sapomdp.autonomy.loop import SharedControlLoop
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.config import load
from sapomdp.ros.external_arm import ExternalArm
from sapomdp.solvers.pomcp import FastPOMCPPlanner, POMCPSolver, SearchBackend

PUSH = np.array([0.0, 0.10, 0.0])  # 10 cm along +y
HOVER = np.array([0.0, 0.0, 0.05])


def _loop(planner: str, *extra: str) -> SharedControlLoop:
    config = load(None, [f'planner.kind="{planner}"', "planner.budget_simulations=300", *extra])
    arm = integrating_arm(config.scene.ee_start, config.model.dt)
    return build(config, arm=arm).loop()


def _feed(loop: SharedControlLoop, objects: dict[str, tuple[float, float, float]]) -> None:
    assert isinstance(loop.arm, ExternalArm)
    loop.arm.on_objects(objects)


def _sums_to_one(record: StepRecord) -> None:
    assert sum(record.belief.values()) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("planner", ["pomcp", "hindsight", "blend"])
def test_a_pushed_object_is_planned_for_where_it_is(planner: str) -> None:
    loop = _loop(planner)
    _feed(loop, PAPER)
    still = [loop.step(0) for _ in range(2)]
    assert all(r.goal_points is None for r in still)  # where configured: nothing recorded
    pushed = {**PAPER, "bowl": tuple(np.add(PAPER["bowl"], PUSH))}
    _feed(loop, pushed)
    record = loop.step(0)
    assert record.goal_points is not None
    np.testing.assert_allclose(record.goal_points["bowl"], np.add(pushed["bowl"], HOVER))
    np.testing.assert_allclose(record.goal_points["lemon"], np.add(PAPER["lemon"], HOVER))
    goals = loop.model.environment.goals
    np.testing.assert_allclose(goals[0], np.add(pushed["bowl"], HOVER))
    np.testing.assert_array_equal(loop.belief.positions, goals)
    # the policy plans in that model: the next action is the one a planner built for a scene
    # with the bowl there chooses from the same belief (and, for POMCP, the same seed)
    moved_config = load(
        None,
        [
            f'planner.kind="{planner}"',
            "planner.budget_simulations=300",
            "scene.objects=["
            + ", ".join(f'{{name="{n}", position={list(p)}}}' for n, p in pushed.items())
            + "]",
        ],
    )
    fresh = build(moved_config, arm=integrating_arm(moved_config.scene.ee_start, 0.1)).policy
    if isinstance(fresh, FastPOMCPPlanner):
        assert isinstance(loop.policy, FastPOMCPPlanner)
        np.testing.assert_array_equal(loop.policy.model.data.goals, fresh.model.data.goals)
        fresh.rng.bit_generator.state = loop.policy.rng.bit_generator.state
    assert loop.policy.action_info(loop.belief)[0] == fresh.action_info(loop.belief)[0]
    loop.reset()  # a new episode starts from the configured goals (the objects are back)
    np.testing.assert_allclose(loop.model.environment.goals[0], np.add(pushed["bowl"], HOVER))
    _feed(loop, PAPER)
    loop.reset()
    np.testing.assert_allclose(loop.model.environment.goals[0], np.add(PAPER["bowl"], HOVER))


def test_the_compiled_planner_for_a_moved_model_is_a_planner_solved_for_it() -> None:
    """``for_model`` leaves no trace of the old goals: the same decisions, values (the exact
    root grasp value too) and visits as a planner solved for the moved model with the same
    generator state."""
    config = load(None)
    model = SharedAutonomyPOMDP.from_config(config)
    points = model.environment.goals + np.array([[0.0, 0.1, 0.0], [0.0, 0.0, 0.0], [-0.1, 0, 0]])
    moved = model.with_goals(model.goal_names, points)
    solver = POMCPSolver(
        max_simulations=400, seed=7, backend=SearchBackend.NUMBA, exact_root_values=True
    )
    here = solver.solve(model)
    assert isinstance(here, FastPOMCPPlanner)
    there = solver.solve(moved)
    follower = here.for_model(moved)
    belief = make_belief_filter(config, model).initial(np.asarray(config.scene.ee_start))
    # at the moved bowl's goal point: its grasp's exact value is the moved model's (the old
    # model has nothing within reach there)
    belief = type(belief)(points[0], belief.log_joint, belief.names, points)
    for _ in range(3):
        mine, theirs = follower.action_info(belief), there.action_info(belief)
        assert mine[0] == theirs[0]
        assert mine[1]["visits"] == theirs[1]["visits"]
        np.testing.assert_array_equal(mine[1]["q_values"], theirs[1]["q_values"])


@pytest.mark.parametrize("silence", ["ignore", "adaptive"])
def test_objects_that_appear_and_vanish_change_the_goal_set(silence: str) -> None:
    loop = _loop("pomcp", f'belief.silence="{silence}"')
    _feed(loop, PAPER)
    records = [loop.step(1)]
    _feed(loop, {**PAPER, "cup": (0.55, 0.0, 0.83)})
    records.append(loop.step(0))  # the step after the object came: a goal, planned for
    assert tuple(records[-1].belief) == ("bowl", "spoon", "lemon", "cup")
    assert records[-1].belief["cup"] == pytest.approx(0.25, abs=1e-12)  # 1/(n + 1)
    assert loop.model.n_goals == 4 and loop.model.goal_names == loop.names
    records += [loop.step(k) for k in (1, 3, 0)]
    _feed(loop, {n: p for n, p in PAPER.items() if n != "lemon"} | {"cup": (0.55, 0.0, 0.83)})
    records.append(loop.step(0))
    assert tuple(records[-1].belief) == ("bowl", "spoon", "cup")
    assert records[-1].goal_points is not None and set(records[-1].goal_points) == {
        "bowl",
        "spoon",
        "cup",
    }
    records += [loop.step(k) for k in (1, 1, 0)]
    for record in records:
        _sums_to_one(record)
        assert all(np.isfinite(p) for p in record.belief.values())
    last = records[-1].goal_points
    line = StepRecord.from_json(records[-1].to_json())  # episode.jsonl keeps them (9 digits)
    assert line.goal_points is not None and line.goal_points.keys() == last.keys()
    for name, point in last.items():
        np.testing.assert_allclose(line.goal_points[name], point, atol=1e-9)


def test_pbvi_cannot_follow_and_says_so_once(caplog: pytest.LogCaptureFixture) -> None:
    loop = _loop("pbvi", "planner.pbvi_iterations=20", "planner.pbvi_resolution=0.05")
    pushed = {**PAPER, "bowl": tuple(np.add(PAPER["bowl"], PUSH))}
    _feed(loop, pushed)
    with caplog.at_level(logging.WARNING, logger="sapomdp.autonomy.loop"):
        records = [loop.step(0) for _ in range(3)]
    said = [r.getMessage() for r in caplog.records if "cannot follow" in r.getMessage()]
    assert len(said) == 1 and "configured" in said[0]
    assert all(r.goal_points is None for r in records)  # the goals stay as configured
    np.testing.assert_allclose(loop.model.environment.goals[0], np.add(PAPER["bowl"], HOVER))
