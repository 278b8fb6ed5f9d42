"""PBVI on the arm: the workspace grid, the MOMDP solve, and the demo end to end."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.grid import GridPBVISolver, WorkspaceGrid, discretise
from sapomdp.autonomy.model import Environment, SharedAutonomyPOMDP
from sapomdp.cli import main
from sapomdp.config import Space
from sapomdp.core.belief import CategoricalBelief
from sapomdp.solvers.momdp_pbvi import GridMOMDP, MOMDPPBVISolver

WS_LOW, WS_HIGH = (0.0, -1.0, 0.0), (2.0, 1.0, 2.0)


def _grid(space: Space, points: list[tuple[float, float, float]], margin: float) -> WorkspaceGrid:
    return WorkspaceGrid.around(
        (0.5, 0.0, 1.0),
        np.array(points),
        space=space,
        resolution=0.02,
        margin=margin,
        workspace_low=WS_LOW,
        workspace_high=WS_HIGH,
    )


def test_grid_3d_covers_the_box_anchored_at_the_start() -> None:
    grid = _grid(Space.THREE_D, [(0.6, 0.1, 0.9)], margin=0.02)
    # x 0.48..0.62 (8), y -0.02..0.12 (8), z 0.88..1.02 (8)
    assert grid.shape == (8, 8, 8) and grid.n_cells == 512
    np.testing.assert_allclose(grid.low, [0.48, -0.02, 0.88])
    centres = grid.centres()
    assert centres.shape == (512, 3)
    start = grid.snap(np.array([[0.5, 0.0, 1.0]]))[0]
    np.testing.assert_allclose(centres[start], [0.5, 0.0, 1.0])
    # snapping rounds to the nearest centre and clips outside points to the border
    near = grid.snap(np.array([[0.509, 0.011, 0.989], [5.0, -5.0, 0.0]]))
    np.testing.assert_allclose(centres[near[0]], [0.5, 0.02, 0.98])
    np.testing.assert_allclose(centres[near[1]], [0.62, -0.02, 0.88])


def test_grid_2d_keeps_the_start_height_and_is_clipped_to_the_workspace() -> None:
    grid = WorkspaceGrid.around(
        (0.5, 0.0, 1.0),
        np.array([[0.6, 0.95, 1.0]]),
        space=Space.TWO_D,
        resolution=0.02,
        margin=0.1,
        workspace_low=WS_LOW,
        workspace_high=WS_HIGH,
    )
    # x 0.40..0.70 (16); y -0.10..1.00, clipped to the workspace's 1.0 (56)
    assert grid.shape == (16, 56)
    assert np.all(grid.centres()[:, 2] == 1.0)
    assert grid.high[1] == pytest.approx(1.0)
    idx, w = grid.interpolate(np.array([[0.51, 0.005, 1.0]]))
    assert idx.shape == (1, 4)
    np.testing.assert_allclose(w.sum(axis=1), 1.0)
    np.testing.assert_allclose(w @ grid.centres()[idx[0]], [[0.51, 0.005, 1.0]])


def _line_model() -> SharedAutonomyPOMDP:
    """Two goals left and right of the start, in 2D; no goal switching."""
    goals = np.array([[0.40, 0.0, 1.0], [0.60, 0.0, 1.0]])
    env = Environment(np.array(WS_LOW), np.array(WS_HIGH), goals)
    return SharedAutonomyPOMDP(
        env, ["left", "right"], space=Space.TWO_D, goal_switch_probability=0.0
    )


def _known_goal_values(m: GridMOMDP, goal: int, sweeps: int = 300) -> np.ndarray:
    """Value iteration of the MDP in which the goal is known (the grid's own tables)."""
    v = np.zeros(m.n_cells)
    for _ in range(sweeps):
        arrive = np.where(m.terminal, m.arrival[:, goal], m.discount * v)
        q = m.rewards[:, goal, :].copy()  # (C, A)
        for o in range(m.n_observations):
            q += m.obs_probs[:, goal, o, None] * (arrive[m.successors] @ m.slot_weights[:, o, :].T)
        v = np.where(m.terminal, 0.0, q.max(axis=1))
    return v


def test_pbvi_at_a_certain_belief_matches_known_goal_value_iteration() -> None:
    model = _line_model()
    solver = GridPBVISolver(anchor=(0.5, 0.0, 1.0), resolution=0.02, margin=0.02)
    policy = solver.solve(model)
    momdp = discretise(model, policy.grid)
    assert (
        momdp.terminal.sum() >= 2
        and not momdp.terminal[policy.grid.snap(np.array([[0.5, 0, 1]]))[0]]
    )
    for goal in (0, 1):
        exact = _known_goal_values(momdp, goal)
        onehot = np.eye(2)[goal]
        pbvi = np.array([policy.values.value(c, onehot) for c in range(momdp.n_cells)])
        np.testing.assert_allclose(pbvi, exact, atol=1e-2)
        belief = GoalBelief.from_prior(
            np.array([0.5, 0.0, 1.0]),
            CategoricalBelief.from_probs(onehot),
            model.goal_names,
            model.environment.goals,
        )
        action, info = policy.action_info(belief)
        assert model.action_names()[action] == ("-x" if goal == 0 else "+x")
        assert info["grid_cells"] == policy.grid.n_cells and info["solve_s"] > 0


def test_uncertain_value_lies_between_and_below_the_known_goal_values() -> None:
    model = _line_model()
    policy = GridPBVISolver(anchor=(0.5, 0.0, 1.0), resolution=0.02, margin=0.02).solve(model)
    cell = int(policy.grid.snap(np.array([[0.5, 0.0, 1.0]]))[0])
    known = [policy.values.value(cell, np.eye(2)[g]) for g in (0, 1)]
    assert policy.values.value(cell, np.array([0.5, 0.5])) <= float(np.mean(known)) + 1e-9


def test_solver_stops_on_its_own_criterion() -> None:
    model = _line_model()
    grid = _grid(Space.TWO_D, [(0.4, 0.0, 1.0), (0.6, 0.0, 1.0)], margin=0.02)
    values = MOMDPPBVISolver(tolerance=1e-4).solve(discretise(model, grid))
    assert values.residual <= 1e-4 and values.iterations < 200
    assert len(values.beliefs) <= MOMDPPBVISolver().max_beliefs


def _demo(tmp_path: Path, name: str, *extra: str) -> dict[str, object]:
    out = tmp_path / name
    args = ["demo", "--planner", "pbvi", "--backend", "kinematic", "--out", str(out)]
    assert main([*args, "--quiet", "--no-video", *extra]) == 0
    summary: dict[str, object] = json.loads((out / "summary.json").read_text())
    return summary


def test_demo_pbvi_switching_operator_grasps_the_lemon(tmp_path: Path) -> None:
    s = _demo(tmp_path, "switching")
    assert s["success"] and s["grasped"] == "lemon"


CONFIDENT_PRIOR = ("--set", "model.default_goal_prior=0.95")


def test_demo_pbvi_silent_operator_is_taken_to_the_bowl_and_pbvi_grasps_it(
    tmp_path: Path,
) -> None:
    s = _demo(tmp_path, "silent", "--operator", "silent", *CONFIDENT_PRIOR)
    assert s["success"] and s["grasped"] == "bowl" and s["user_inputs"] == 0


def test_demo_pbvi_silent_operator_at_the_paper_prior_hovers_without_grasping(
    tmp_path: Path,
) -> None:
    # b(bowl) = 0.6 never changes without input; in PBVI's model waiting for the operator's
    # grasp request is worth more than grasping at 0.6 (0.6·R − 0.4·P = 2).
    s = _demo(tmp_path, "silent", "--operator", "silent", "--set", "episode.max_steps=60")
    assert s["reached"] == "bowl" and s["grasped"] is None and not s["success"]


@pytest.mark.parametrize("operator,goal", [("switching", "lemon"), ("silent", "bowl")])
def test_demo_pbvi_2d(tmp_path: Path, operator: str, goal: str) -> None:
    extra = CONFIDENT_PRIOR if operator == "silent" else ()
    s = _demo(tmp_path, operator, "--operator", operator, "--set", 'scene.space="2d"', *extra)
    assert s["success"] and s["grasped"] == goal


def test_reactive_silence_in_the_grid_silence_over_an_object_is_evidence_against_it() -> None:
    """The memoryless part of reactive silence: within reach of g the grasp request comes with
    press_when_stalled (0.9); elsewhere the grid keeps input_probability (module docstring).
    Adaptive silence (the default) mixes the two kinds at their prior: 0.5·0.9 + 0.5·0.5; a
    one-hot kind prior gives the reactive or the open-loop (``ignore``) grid exactly."""
    from sapomdp.autonomy.grid import operator_input_probs
    from sapomdp.config import load

    def model(*overrides: str) -> SharedAutonomyPOMDP:
        return SharedAutonomyPOMDP.from_config(load(None, list(overrides)))

    ignore = model('belief.silence="ignore"')
    reactive = model('belief.silence="reactive"')
    adaptive = model()
    goals = reactive.environment.goals
    points = np.array([goals[0], (0.5, 0.0, 1.0)])
    for m in (ignore, reactive, adaptive):
        probs = operator_input_probs(m, points)  # (P, N, O)
        np.testing.assert_allclose(probs.sum(axis=2), 1.0, rtol=1e-12)
        np.testing.assert_array_equal(probs[1], operator_input_probs(ignore, points)[1])
    at_bowl = operator_input_probs(reactive, points)[0, 0]
    assert at_bowl[reactive.grasp] == pytest.approx(0.9) and at_bowl[0] == pytest.approx(0.1)
    assert operator_input_probs(ignore, points)[0, 0, ignore.grasp] == pytest.approx(0.5)
    assert operator_input_probs(adaptive, points)[0, 0, adaptive.grasp] == pytest.approx(0.7)
    for prior, matched in (("1.0", reactive), ("0.0", ignore)):
        one_hot = model(f"belief.reactive_prior={prior}")
        np.testing.assert_allclose(
            operator_input_probs(one_hot, points), operator_input_probs(matched, points)
        )


def test_the_configured_solve_is_bounded_by_sweeps_not_the_clock() -> None:
    """``planner.pbvi_iterations`` bounds the solve and no wall-clock cap is set by default, so
    the same seed gives the same policy on a loaded machine."""
    from sapomdp.autonomy.planners import make_policy
    from sapomdp.config import load

    config = load(None, ['planner.kind="pbvi"', 'scene.space="2d"', "planner.pbvi_iterations=2"])
    assert config.planner.pbvi_time_s == 0.0
    model = SharedAutonomyPOMDP.from_config(config)
    first, _ = make_policy(config, model, seed=0)
    second, _ = make_policy(config, model, seed=0)
    assert first.values.iterations == second.values.iterations == 2
    np.testing.assert_array_equal(first.values.alphas, second.values.alphas)
