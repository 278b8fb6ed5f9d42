"""The rule for goal sets that change (docs/moving-goals.md): objects that appear get the prior
share ``1/(n + k)``, objects that vanish give their mass to the rest (or, if they held all of
it, the uniform prior over the rest), names stay with their probabilities, and the belief stays
a finite distribution in log space; goal points follow objects beyond the tolerance only."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.belief_filter import make_belief_filter
from sapomdp.autonomy.goal_set import GoalTracker, with_goal_set
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.config import load

NAMES = ("a", "b", "c", "d", "e", "f")
RELAXED = settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))


def _belief(log_weights: list[float], modes: int, mode_logs: list[float]) -> GoalBelief:
    """A normalised joint (modes × N) from unnormalised log weights (very unequal ones too)."""
    n = len(log_weights)
    joint = np.array(mode_logs[:modes])[:, None] + np.array(log_weights)[None, :]
    joint = joint - np.logaddexp.reduce(joint.ravel())
    points = np.arange(3 * n, dtype=np.float64).reshape(n, 3) / 10.0
    return GoalBelief(np.zeros(3), joint, NAMES[:n], points)


def _marginal(belief: GoalBelief) -> dict[str, float]:
    return dict(zip(belief.names, belief.goals.probs, strict=True))


beliefs = st.builds(
    _belief,
    st.lists(st.floats(-800.0, 0.0), min_size=1, max_size=4),
    st.sampled_from([2, 3]),
    st.lists(st.floats(-50.0, 0.0), min_size=3, max_size=3),
)


def _assert_distribution(belief: GoalBelief) -> None:
    assert not np.any(np.isnan(belief.log_joint))
    assert belief.log_joint.shape[1] == len(belief.names) == len(belief.positions)
    assert np.logaddexp.reduce(belief.log_joint.ravel()) == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.isfinite(belief.goals.log_probs))


@RELAXED
@given(belief=beliefs, keep=st.lists(st.booleans(), min_size=4, max_size=4), new=st.integers(0, 2))
def test_a_changed_goal_set_is_a_distribution_with_the_names_attached(
    belief: GoalBelief, keep: list[bool], new: int
) -> None:
    kept = [name for name, k in zip(belief.names, keep, strict=False) if k]
    added = [f"new{i}" for i in range(new)]
    if not kept and not added:
        added = ["new0"]
    names = [*reversed(kept), *added]  # the observation's order does not reorder the belief
    points = np.full((len(names), 3), 0.5)
    after = with_goal_set(belief, names, points)
    _assert_distribution(after)
    assert after.names == (*kept, *added)
    now = _marginal(after)
    n, k = len(kept), len(added)
    for name in added:  # each new object: the prior share 1/(n + k)
        assert now[name] == pytest.approx(1.0 / (n + k), rel=1e-9)
    log_before = dict(zip(belief.names, belief.goals.log_probs, strict=True))
    log_now = dict(zip(after.names, after.goals.log_probs, strict=True))
    kept_mass = np.logaddexp.reduce([log_before[name] for name in kept]) if kept else -np.inf
    if kept_mass > -500:  # the kept ones keep their ratios (in log space)
        for name in kept:
            expected = log_before[name] - kept_mass + np.log(n / (n + k))
            assert log_now[name] == pytest.approx(expected, abs=1e-9)
    # each new object gets the belief's operator-mode probabilities
    mode = np.exp(np.logaddexp.reduce(belief.log_joint, axis=1))
    for j in range(n, n + k):
        column = np.exp(after.log_joint[:, j])
        np.testing.assert_allclose(column / column.sum(), mode, rtol=1e-9, atol=1e-300)


def test_when_the_vanished_object_held_all_the_mass_the_rest_get_the_uniform_prior() -> None:
    with np.errstate(divide="ignore"):
        joint = np.log(np.array([[0.0, 0.0, 0.9], [0.0, 0.0, 0.1]]))
        belief = GoalBelief(np.zeros(3), joint, ("a", "b", "c"), np.zeros((3, 3)))
    after = with_goal_set(belief, ["a", "b"], np.zeros((2, 3)))
    _assert_distribution(after)
    np.testing.assert_allclose(after.goals.probs, [0.5, 0.5])
    np.testing.assert_allclose(np.exp(np.logaddexp.reduce(after.log_joint, axis=1)), [0.9, 0.1])


@RELAXED
@given(belief=beliefs)
def test_an_object_that_comes_and_goes_leaves_the_belief_as_it_was(belief: GoalBelief) -> None:
    arrived = with_goal_set(
        belief, [*belief.names, "visitor"], np.vstack([belief.positions, np.ones((1, 3))])
    )
    left = with_goal_set(arrived, belief.names, belief.positions)
    assert left.names == belief.names
    np.testing.assert_allclose(left.log_joint, belief.log_joint, atol=1e-9)


def test_a_bad_goal_set_is_refused() -> None:
    belief = _belief([0.0, 0.0], 2, [0.0, -1.0, 0.0])
    for names, n_points in ((["a", "a"], 2), ([], 0), (["a", "b"], 3)):
        with pytest.raises(ValueError, match="one point"):
            with_goal_set(belief, names, np.zeros((n_points, 3)))


def _paper_prior() -> tuple[GoalTracker, GoalBelief, dict[str, np.ndarray]]:
    config = load(None, ['episode.backend="kinematic"'])
    tracker = GoalTracker.from_config(config)
    assert tracker is not None
    model = SharedAutonomyPOMDP.from_config(config)
    belief = make_belief_filter(config, model).initial(np.asarray(config.scene.ee_start))
    objects = {o.name: np.array(o.position) for o in config.scene.objects}
    return tracker, belief, objects


def test_goal_points_follow_an_object_beyond_the_tolerance_only() -> None:
    tracker, belief, objects = _paper_prior()
    assert tracker.tolerance == 0.01 and tracker.hover_height == 0.05
    assert tracker.follow(belief, objects) is belief  # where configured: the same belief
    settled = {**objects, "lemon": objects["lemon"] + [0.004, 0.006, -0.006]}  # 9.5 mm
    assert tracker.follow(belief, settled) is belief
    pushed = {**objects, "bowl": objects["bowl"] + [0.0, 0.10, 0.0]}
    after = tracker.follow(belief, pushed)
    assert after.names == belief.names
    np.testing.assert_array_equal(after.log_joint, belief.log_joint)  # moving is no evidence
    np.testing.assert_allclose(after.positions[0], objects["bowl"] + [0.0, 0.10, 0.05])
    np.testing.assert_array_equal(after.positions[1:], belief.positions[1:])
    assert tracker.follow(belief, {}) is belief  # nothing seen: the goals stay


def test_in_2d_goal_points_stay_in_the_plane_of_the_start() -> None:
    config = load("paper-2d")
    tracker = GoalTracker.from_config(config)
    assert tracker is not None and tracker.plane_z == config.scene.ee_start[2]
    np.testing.assert_allclose(tracker.goal_point((0.6, 0.1, 0.8)), (0.6, 0.1, 1.0))
    assert GoalTracker.from_config(load(None, ['scene.goal_points="configured"'])) is None
