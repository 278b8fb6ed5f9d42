"""The filter with two goal-switch rates (``belief.fast_switch_probability``): the regime is
learnt from how well each rate predicts the operator, exactly, in log space."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.belief_filter import BeliefFilter, make_belief_filter
from sapomdp.autonomy.geometry import directions
from sapomdp.autonomy.goal_set import with_goal_set
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.config import Space, load

STEP = 0.01  #: the model's step, m
#: the model's key directions, by input index (0: none)
DIRECTIONS = directions(Space.THREE_D)
#: input indices of the keys: +x, +y, -y
PLUS_X, PLUS_Y, MINUS_Y = 1, 3, 4
SILENCES = ["ignore", "reactive", "adaptive"]


def _filter(silence: str, *overrides: str) -> tuple[BeliefFilter, np.ndarray]:
    config = load(None, ['episode.backend="kinematic"', f'belief.silence="{silence}"', *overrides])
    return (
        make_belief_filter(config, SharedAutonomyPOMDP.from_config(config)),
        np.asarray(config.scene.ee_start, dtype=np.float64),
    )


def _steer(
    belief_filter: BeliefFilter, belief: GoalBelief, keys: list[int]
) -> tuple[GoalBelief, list[float]]:
    """The belief after the keys (the arm moves a step along each, none for 0), and the fast
    regime's probability after every step."""
    p_fast = []
    for key in keys:
        ee_after = belief.ee + STEP * DIRECTIONS[key]
        belief = belief_filter.update(belief, ee_after, key)
        p_fast.append(belief.p_fast_switching)
    return belief, p_fast


def _keys_toward(belief: GoalBelief, goal: str, steps: int) -> list[int]:
    """The key of each step that most reduces the horizontal distance to ``goal``, from
    ``belief.ee`` on, for ``steps`` steps or until within a step of it."""
    ee = belief.ee.copy()
    target = belief.positions[belief.names.index(goal)]
    keys = []
    for _ in range(steps):
        if float(np.linalg.norm((target - ee)[:2])) < STEP:
            break
        key = min(
            (PLUS_X, PLUS_Y, MINUS_Y),
            key=lambda k: np.linalg.norm((target - ee - STEP * DIRECTIONS[k])[:2]),
        )
        keys.append(key)
        ee = ee + STEP * DIRECTIONS[key]
    return keys


@pytest.mark.parametrize("silence", SILENCES)
def test_the_default_filter_has_one_regime(silence: str) -> None:
    belief_filter, ee = _filter(silence)
    belief = belief_filter.initial(ee)
    assert belief.switch_regimes == 1 and belief.p_fast_switching == 0.0
    assert belief.log_joint.shape[0] == (3 if silence == "adaptive" else 2)


@pytest.mark.parametrize("silence", SILENCES)
def test_two_equal_rates_filter_as_one(silence: str) -> None:
    """A 'fast' rate equal to the model's cannot be told apart from it: the regime stays at
    its prior and the goal belief is the one-rate filter's, to rounding."""
    one, ee = _filter(silence)
    two, _ = _filter(
        silence, "belief.fast_switch_probability=0.001", "belief.fast_switch_prior=0.3"
    )
    keys = [PLUS_X, 0, PLUS_Y, PLUS_Y, MINUS_Y, 0, PLUS_X, PLUS_Y]
    b1, _ = _steer(one, one.initial(ee), keys)
    b2, p_fast = _steer(two, two.initial(ee), keys)
    assert b2.switch_regimes == 2 and b2.log_joint.shape[0] == 2 * b1.log_joint.shape[0]
    np.testing.assert_allclose(p_fast, 0.3, atol=1e-12)
    np.testing.assert_allclose(b2.goals.probs, b1.goals.probs, atol=1e-12)
    np.testing.assert_allclose(b2.hidden_probs, b1.hidden_probs, atol=1e-12)
    assert b2.p_inconsistent == pytest.approx(b1.p_inconsistent, abs=1e-12)
    assert b2.p_reactive == pytest.approx(b1.p_reactive, abs=1e-12)


# Under reactive silence a key says the robot is not heading the operator's way; these steer
# the arm along the keys, which only the open-loop reading takes as steering toward a goal.
@pytest.mark.parametrize("silence", ["ignore", "adaptive"])
def test_an_operator_who_keeps_to_a_goal_makes_the_slow_rate_likely(silence: str) -> None:
    """Keys toward the lemon (30 of the 35 steps there; the last ones zigzag onto its goal
    point): the slow rate, whose belief stays concentrated, predicts them better, so its
    regime gains, and the belief ends sharper than under the fast rate alone."""
    learnt, ee = _filter(silence, "belief.fast_switch_probability=0.01")
    fast_only, _ = _filter(silence, "model.goal_switch_probability=0.01")
    start = learnt.initial(ee)
    keys = _keys_toward(start, "lemon", 30)
    belief, p_fast = _steer(learnt, start, keys)
    fast_belief, _ = _steer(fast_only, fast_only.initial(ee), keys)
    lemon = belief.names.index("lemon")
    assert len(keys) == 30 and p_fast[-1] < p_fast[len(p_fast) // 2] < 0.5
    assert belief.goals.probs[lemon] > fast_belief.goals.probs[lemon] > 0.95


@pytest.mark.parametrize("silence", ["ignore", "adaptive"])
def test_an_operator_who_turns_away_makes_the_fast_rate_likely(silence: str) -> None:
    """Toward the lemon, then toward the bowl: the fast rate, which kept more mass off the
    lemon, predicted the turn better."""
    learnt, ee = _filter(silence, "belief.fast_switch_probability=0.01")
    start = learnt.initial(ee)
    at_lemon, p_fast = _steer(learnt, start, _keys_toward(start, "lemon", 30))
    belief, turned = _steer(learnt, at_lemon, _keys_toward(at_lemon, "bowl", 15))
    assert max(turned) > 0.6 > 0.5 > p_fast[-1]
    assert belief.goals.probs[belief.names.index("bowl")] > 0.95


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    silence=st.sampled_from(SILENCES),
    keys=st.lists(st.sampled_from([0, PLUS_X, PLUS_Y, MINUS_Y]), min_size=1, max_size=60),
    fast=st.floats(0.0005, 0.5),
    prior=st.floats(1e-6, 1 - 1e-6),
)
def test_the_two_rate_joint_stays_a_distribution(
    silence: str, keys: list[int], fast: float, prior: float
) -> None:
    learnt, ee = _filter(
        silence, f"belief.fast_switch_probability={fast!r}", f"belief.fast_switch_prior={prior!r}"
    )
    belief, p_fast = _steer(learnt, learnt.initial(ee), keys)
    assert np.all(np.isfinite(belief.log_joint))
    assert float(np.exp(np.logaddexp.reduce(belief.log_joint.ravel()))) == pytest.approx(1.0)
    assert belief.goals.probs.sum() == pytest.approx(1.0)
    assert all(0.0 <= p <= 1.0 for p in p_fast)
    # an object appearing keeps the regime's probability: it changes the goals, not the operator
    grown = with_goal_set(
        belief,
        [*belief.names, "cup"],
        np.vstack([belief.positions, [[0.6, 0.0, 0.83]]]),
    )
    assert grown.switch_regimes == 2
    assert grown.p_fast_switching == pytest.approx(belief.p_fast_switching, abs=1e-12)
    assert grown.goals.probs.sum() == pytest.approx(1.0)
