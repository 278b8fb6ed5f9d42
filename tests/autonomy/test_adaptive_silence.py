"""Adaptive silence: the filter infers the operator's kind (open-loop, reactive, inconsistent)
with the goal, and the planners' model plans with the same mixture."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from tests.autonomy.silence_setup import CENTRE, DIRS, GOALS, STEP
from tests.autonomy.silence_setup import SILENCE as REACTIVE

from sapomdp.assembly import run_config
from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.likelihood import ProgressLikelihood
from sapomdp.autonomy.loop import SharedControlLoop
from sapomdp.autonomy.model import SAState, SharedAutonomyPOMDP
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.autonomy.silence import ReactiveSilence
from sapomdp.config import load
from sapomdp.core.belief import CategoricalBelief
from sapomdp.errors import UserError

coordinate = st.floats(-0.3, 0.3, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate).map(lambda p: np.array(p) + CENTRE)
#: a step: the operator's input (0 none, 1..6 keys, 7 the grasp request) and where the arm went
steps = st.lists(st.tuples(st.integers(0, 7), point), min_size=1, max_size=10)


def _adaptive(
    reactive_prior: float, open_loop_press: float = 0.5, hold_steps: int = 1
) -> ReactiveSilence:
    return dataclasses.replace(
        REACTIVE,
        adaptive=True,
        open_loop_press=open_loop_press,
        reactive_prior=reactive_prior,
        hold_steps=hold_steps,
    )


def _updater(silence: ReactiveSilence | None) -> GoalBeliefUpdater:
    likelihood = ProgressLikelihood(0.01, STEP, DIRS)
    return GoalBeliefUpdater(
        likelihood, 0.001, n_keys=6, grasp_input=7, grasp_threshold=0.02, silence=silence
    )


def _belief(
    silence: ReactiveSilence | None, inconsistency: float, prior: CategoricalBelief
) -> GoalBelief:
    return GoalBelief.from_prior(CENTRE, prior, ("a", "b", "c"), GOALS, inconsistency, silence)


def _run(silence: ReactiveSilence | None, inconsistency: float, moves: list) -> GoalBelief:
    updater = _updater(silence)
    belief = _belief(silence, inconsistency, CategoricalBelief.from_probs([0.6, 0.3, 0.1]))
    for operator_input, ee_after in moves:
        belief = updater.update(belief, ee_after, operator_input)
    return belief


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    moves=steps,
    reactive_prior=st.floats(0.0, 1.0),
    inconsistency=st.floats(0.0, 0.9),
    open_loop_press=st.floats(0.01, 0.99),
    hold_steps=st.integers(1, 3),
)
def test_the_joint_stays_a_finite_distribution(
    moves: list,
    reactive_prior: float,
    inconsistency: float,
    open_loop_press: float,
    hold_steps: int,
) -> None:
    silence = _adaptive(reactive_prior, open_loop_press, hold_steps)
    belief = _run(silence, inconsistency, moves)
    assert belief.log_joint.shape == (3, 3)
    assert not np.any(np.isnan(belief.log_joint))
    total = np.logaddexp.reduce(belief.log_joint.ravel())
    assert total == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.isfinite(belief.goals.log_probs))
    np.testing.assert_allclose(belief.goals.probs.sum(), 1.0, rtol=1e-12)
    np.testing.assert_allclose(belief.hidden_probs.sum(), 1.0, rtol=1e-9)
    assert 0.0 <= belief.p_reactive <= 1.0 + 1e-12
    # a kind the prior rules out stays ruled out, exactly (the inconsistent mode is open-loop)
    if reactive_prior == 0.0:
        assert belief.p_reactive == 0.0
    if reactive_prior == 1.0 and inconsistency == 0.0:
        assert belief.p_reactive == 1.0


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(moves=steps, hold_steps=st.integers(1, 3))
def test_a_one_hot_kind_prior_is_the_ignore_or_the_reactive_filter(
    moves: list, hold_steps: int
) -> None:
    """No inconsistent mode and the kind prior one-hot: open-loop is ``ignore`` (its factor is
    the same for every goal), reactive is ``reactive``; a held key changes nothing then (it
    only keeps the kind where it was)."""
    open_loop = _run(_adaptive(0.0, hold_steps=hold_steps), 0.0, moves)
    ignore = _run(None, 0.0, moves)
    np.testing.assert_allclose(open_loop.goals.probs, ignore.goals.probs, rtol=1e-9, atol=1e-15)
    reactive = _run(_adaptive(1.0, hold_steps=hold_steps), 0.0, moves)
    matched = _run(REACTIVE, 0.0, moves)
    np.testing.assert_allclose(reactive.goals.probs, matched.goals.probs, rtol=1e-9, atol=1e-15)
    assert reactive.history is not None and matched.history is not None
    np.testing.assert_array_equal(reactive.history, matched.history)


def test_presses_while_the_robot_goes_the_operators_way_say_open_loop() -> None:
    """The robot heads to goal b; an operator who keeps pressing keys toward b (an open-loop
    presser) is not reactive, one who stays silent is (after the first steps, where the
    reactive operator would have pressed at an arm seen standing still)."""
    updater = _updater(_adaptive(0.5))
    ee = CENTRE.copy()
    pressing = silent = _belief(_adaptive(0.5), 0.1, CategoricalBelief.uniform(3))
    for _ in range(20):
        step = STEP * (GOALS[1] - ee) / np.linalg.norm(GOALS[1] - ee)
        toward_b = 1 + int(np.argmax(DIRS[1:] @ step))
        ee = ee + step
        pressing = updater.update(pressing, ee, toward_b)
        silent = updater.update(silent, ee, 0)
    assert pressing.p_reactive < 0.05 < 0.95 < silent.p_reactive
    assert pressing.goals.probs[1] > 0.9 and silent.goals.probs[1] > 0.9


def test_a_held_key_is_one_press_for_the_kind() -> None:
    """The robot heads to goal b (silent operator: reactive-looking), then the operator presses
    a key toward a, holding it: with a hold of two steps the repeat moves the goal belief but
    leaves every mode's probability as the first press left it; the key pressed a third time
    is a new press and counts again. Without a hold each repeat counts."""
    toward_a = 1 + int(np.argmax(DIRS[1:] @ (GOALS[0] - CENTRE)))
    beliefs = {}
    for hold in (1, 2):
        silence = _adaptive(0.5, hold_steps=hold)
        updater = _updater(silence)
        belief = _belief(silence, 0.1, CategoricalBelief.uniform(3))
        ee = CENTRE.copy()
        for _ in range(6):
            ee = ee + STEP * (GOALS[1] - ee) / np.linalg.norm(GOALS[1] - ee)
            belief = updater.update(belief, ee, 0)
        trail = [belief]
        for _ in range(3):
            ee = ee + STEP * (GOALS[1] - ee) / np.linalg.norm(GOALS[1] - ee)
            trail.append(updater.update(trail[-1], ee, toward_a))
        beliefs[hold] = trail
    held = beliefs[2]
    modes = [np.logaddexp.reduce(b.log_joint, axis=1) for b in held]
    assert held[1].held_key == toward_a and held[1].hold_left == 1
    assert not np.allclose(modes[1], modes[0])  # the press: evidence about the kind
    np.testing.assert_allclose(modes[2], modes[1], rtol=0, atol=1e-12)  # its repeat: none
    assert held[2].hold_left == 0 and held[3].hold_left == 1  # the third is a new press
    assert not np.allclose(modes[3], modes[2])
    assert held[2].goals.probs[0] > held[1].goals.probs[0]  # the repeat still says "goal a"
    assert beliefs[1][2].p_reactive < held[2].p_reactive  # counted twice without a hold
    assert beliefs[1][1].p_reactive == pytest.approx(held[1].p_reactive, rel=1e-12)


def test_the_planners_state_carries_the_kind() -> None:
    """``sample`` draws (kind, goal) from the joint; the model's open-loop operator presses at
    ``input_probability`` whatever the motion, the reactive one from the motion seen."""
    config = load(None, ['belief.silence="adaptive"'])
    model = SharedAutonomyPOMDP.from_config(config)
    assert model.silence is not None and model.silence.adaptive
    belief = GoalBelief.from_prior(
        np.asarray(config.scene.ee_start),
        CategoricalBelief.uniform(3),
        config.object_names,
        model.environment.goals,
        0.1,
        model.silence,
    )
    assert belief.hidden_probs.shape == (6,)
    np.testing.assert_allclose(belief.hidden_probs[3:].sum(), 0.45)  # (1 − 0.1)·0.5
    rng = np.random.default_rng(0)
    kinds = [belief.sample(rng).reactive for _ in range(400)]
    assert 0.35 < np.mean(kinds) < 0.55
    # a still arm seen: the reactive operator presses with press_when_stalled (0.9)
    ee, history = belief.ee, belief.history
    assert history is not None
    rates = []
    for reactive in (False, True):
        state = SAState(ee, 0, history, reactive)
        presses = [model.step(state, 0, rng).observation != 0 for _ in range(2000)]
        assert all(model.step(state, 0, rng).next_state.reactive == reactive for _ in range(5))
        rates.append(np.mean(presses))
    assert rates[0] == pytest.approx(0.5, abs=0.05) and rates[1] == pytest.approx(0.9, abs=0.03)


class _KindWatcher:
    """Keeps the loop's ``p_reactive`` after every step."""

    def __init__(self) -> None:
        self.p_reactive: list[float] = []

    def on_step(self, record: StepRecord, loop: SharedControlLoop) -> None:
        self.p_reactive.append(loop.belief.p_reactive)

    def close(self) -> None:
        pass


@pytest.mark.parametrize(("kind", "reactive"), [("reactive", True), ("switching", False)])
def test_the_loop_infers_a_reactive_operator_and_an_open_loop_one(
    kind: str, reactive: bool
) -> None:
    """The whole loop on the kinematic arm (paper scene, hindsight): a reactive operator is
    recognised as reactive, a switching (open-loop) one as not, within the episode."""
    config = load(
        None,
        [
            'episode.backend="kinematic"',
            'belief.silence="adaptive"',
            'planner.kind="hindsight"',
            f'operator.kind="{kind}"',
            "episode.seed=3",
        ],
    )
    watcher = _KindWatcher()
    result = run_config(config, observers=[watcher])
    assert result.summary.success
    assert watcher.p_reactive[0] == pytest.approx(0.5, abs=0.2)
    final = watcher.p_reactive[-1]
    assert final > 0.9 if reactive else final < 0.1


def test_bad_adaptive_settings_are_refused_in_one_line() -> None:
    with pytest.raises(UserError, match="reactive_prior"):
        load(None, ["belief.reactive_prior=1.5"])
    with pytest.raises(UserError, match="silence_hold"):
        load(None, ["belief.silence_hold=-0.1"])


def test_a_reactive_prior_of_one_stays_exactly_one() -> None:
    """Found by the property above: the reactive mass was read without dividing by the joint's
    total (1 up to rounding), so a certain reactive operator came out 0.9999999999999999."""
    silence = _adaptive(1.0, 0.5, 1)
    moves = [(1, CENTRE + np.array([0.01, 0.0, 0.0])), (0, CENTRE), (3, CENTRE)]
    assert _run(silence, 0.0, moves).p_reactive == 1.0
