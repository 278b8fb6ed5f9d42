"""Silence as evidence: the reactive silence model in the filter."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.autonomy.silence_setup import CENTRE, DIRS, GOALS, SILENCE, STEP

from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.likelihood import ProgressLikelihood, key_log_probs
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.silence import ReactiveSilence
from sapomdp.config import load
from sapomdp.core.belief import CategoricalBelief

coordinate = st.floats(-0.5, 0.5, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate).map(lambda p: np.array(p) + CENTRE)


def test_the_config_selects_the_model_and_ignore_means_none() -> None:
    ignore = load(None, ['belief.silence="ignore"'])
    assert ReactiveSilence.from_config(ignore) is None
    model = SharedAutonomyPOMDP.from_config(ignore)
    assert model.silence is None and model.compiled_model().state_size == 3
    reactive = ReactiveSilence.from_config(load(None, ['belief.silence="reactive"']))
    assert reactive is not None
    assert reactive.delay_steps == 2 and reactive.history_length == 3
    assert reactive.tolerance == 0.5 * STEP


@settings(max_examples=60, deadline=None)
@given(history=st.lists(point, min_size=3, max_size=3), ee=point)
def test_factors_are_finite_and_normalised_over_the_inputs_of_each_goal(
    history: list[np.ndarray], ee: np.ndarray
) -> None:
    h = np.array(history)
    none = SILENCE.log_factors(h, ee, 0, GOALS)
    press = SILENCE.log_factors(h, ee, 1, GOALS)
    assert np.all(np.isfinite(none)) and np.all(np.isfinite(press))
    keys = key_log_probs(ee, GOALS, DIRS, STEP, 0.01)  # (N, K), given a press
    total = np.exp(none) + np.exp(press) * np.exp(keys).sum(axis=1)
    np.testing.assert_allclose(total.ravel(), 1.0, rtol=1e-12)


def test_silence_favours_the_goals_the_robot_went_toward_and_a_press_the_others() -> None:
    start = np.array([0.5, 0.0, 0.9])
    toward_first = start + STEP * (GOALS[0] - start) / np.linalg.norm(GOALS[0] - start)
    history = np.array([start, toward_first, toward_first])  # the motion seen: start → there
    none = SILENCE.log_factors(history, toward_first, 0, GOALS)
    press = SILENCE.log_factors(history, toward_first, 1, GOALS)
    assert none[0] > none[1] and none[0] > none[2]
    assert press[0] < press[1] and press[0] < press[2]
    # at a goal the operator asks for the grasp: silence there is evidence against it
    at_goal = np.array([GOALS[1]] * 3)
    assert SILENCE.log_factors(at_goal, GOALS[1], 0, GOALS)[1] == np.log1p(-0.9)


def _updaters() -> tuple[GoalBeliefUpdater, GoalBeliefUpdater]:
    likelihood = ProgressLikelihood(0.01, STEP, DIRS)
    plain = GoalBeliefUpdater(likelihood, 0.001, n_keys=6, grasp_input=7, grasp_threshold=0.02)
    reactive = GoalBeliefUpdater(
        likelihood, 0.001, n_keys=6, grasp_input=7, grasp_threshold=0.02, silence=SILENCE
    )
    return plain, reactive


def _belief(silence: ReactiveSilence | None) -> GoalBelief:
    prior = CategoricalBelief.uniform(3)
    names = ("a", "b", "c")
    return GoalBelief.from_prior(np.array([0.5, 0.0, 0.9]), prior, names, GOALS, 0.1, silence)


@settings(max_examples=40, deadline=None)
@given(
    moves=st.lists(st.tuples(st.integers(0, 6), point), min_size=1, max_size=8),
)
def test_ignore_is_the_old_update_and_reactive_stays_finite(
    moves: list[tuple[int, np.ndarray]],
) -> None:
    plain, reactive = _updaters()
    old = _belief(None)
    new = _belief(SILENCE)
    assert old.history is None
    for operator_input, ee_after in moves:
        before = old
        old = plain.update(old, ee_after, operator_input)
        new = reactive.update(new, ee_after, operator_input)
        # ignore: silence changes only the prediction (no evidence), as before
        if operator_input == 0:
            np.testing.assert_allclose(old.log_joint, plain._predict(before.log_joint))
        assert np.all(np.isfinite(new.log_joint))
        np.testing.assert_allclose(new.goals.probs.sum(), 1.0, rtol=1e-12)
    assert new.history is not None and new.history.shape == (3, 3)
    left = moves[-2][1] if len(moves) > 1 else np.array([0.5, 0.0, 0.9])
    np.testing.assert_array_equal(new.history[-1], left)  # the position the last step left


def test_silence_while_the_robot_heads_to_a_goal_concentrates_the_belief() -> None:
    _, reactive = _updaters()
    belief = _belief(SILENCE)
    ee = belief.ee
    for _ in range(10):
        ee = ee + STEP * (GOALS[1] - ee) / np.linalg.norm(GOALS[1] - ee)
        belief = reactive.update(belief, ee, 0)  # the robot goes, the operator lets it
    assert belief.goals.probs[1] > 0.95
    assert belief.p_inconsistent < 0.2  # silent stalls at the start say nothing about the mode
    plain, _ = _updaters()
    flat = _belief(None)
    for _ in range(10):
        flat = plain.update(flat, ee, 0)
    np.testing.assert_allclose(flat.goals.probs, 1 / 3, rtol=1e-9)  # ignore: no evidence


def test_evidence_scored_outside_the_updater_gets_the_same_silence_factor() -> None:
    """The continuous-input path (update_with_evidence) takes the silence factor and moves the
    history on, as update does for a key."""
    plain, reactive = _updaters()
    belief = _belief(SILENCE)
    ee = belief.ee + np.array([0.01, 0.0, 0.0])
    assert plain.silence_factors(_belief(None), 0) is None
    factors = reactive.silence_factors(belief, 0)
    assert factors is not None
    outside = reactive.update_with_evidence(belief, ee, np.zeros(3), 0.0, factors)
    inside = reactive.update(belief, ee, 0)  # no key: the progress likelihood adds nothing
    np.testing.assert_array_equal(outside.log_joint, inside.log_joint)
    assert outside.history is not None and inside.history is not None
    np.testing.assert_array_equal(outside.history, inside.history)
