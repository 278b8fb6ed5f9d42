"""The loop's belief filter as a part: the prior, the update with keys and silences, and goal
points that move between steps (the belief's, not the filter's)."""

from __future__ import annotations

import numpy as np
import pytest

from sapomdp.autonomy.belief_filter import make_belief_filter
from sapomdp.autonomy.config import load_config
from sapomdp.autonomy.model import SharedAutonomyPOMDP

#: the paper's objects, each moved by a few centimetres
MOVED = [
    'scene.objects=[{name="bowl", position=[0.55, -0.05, 0.83]}, '
    '{name="spoon", position=[0.45, 0.25, 0.81]}, '
    '{name="lemon", position=[0.75, 0.1, 0.83]}]'
]


@pytest.mark.parametrize("silence", ["ignore", "reactive", "adaptive"])
def test_moved_goal_points_filter_as_a_filter_built_for_them(silence: str) -> None:
    """Replacing the goal points of a running belief (``with_goals``) and updating it gives
    exactly what a filter built for a scene with the objects there gives: the goal set can
    change between steps without another filter or loop."""
    overrides = ['episode.backend="kinematic"', f'belief.silence="{silence}"']
    config = load_config(None, overrides)
    moved = load_config(None, [*overrides, *MOVED])
    here = make_belief_filter(config, SharedAutonomyPOMDP.from_config(config))
    there = make_belief_filter(moved, SharedAutonomyPOMDP.from_config(moved))
    ee = np.asarray(config.scene.ee_start)
    belief = here.with_goals(here.initial(ee), there.goal_points)
    expected = there.initial(ee)
    np.testing.assert_array_equal(belief.log_joint, expected.log_joint)
    moves = [
        (np.array([0.01, 0, 0]), 1),
        (np.array([0.02, 0, 0]), 0),
        (np.array([0.02, 0.01, 0]), 3),
    ]
    for offset, operator_input in moves:
        ee_after = ee + offset
        belief = here.update(belief, ee_after, operator_input)
        expected = there.update(expected, ee_after, operator_input)
        np.testing.assert_array_equal(belief.log_joint, expected.log_joint)
    with pytest.raises(ValueError, match="shape"):
        here.with_goals(belief, there.goal_points[:2])


def test_the_seed_likelihood_has_no_operator_modes_and_no_direction_model() -> None:
    config = load_config(None, ['belief.likelihood="seed"', "belief.inconsistency_prior=0.3"])
    belief_filter = make_belief_filter(config, SharedAutonomyPOMDP.from_config(config))
    assert belief_filter.inconsistency_prior == 0.0 and belief_filter.direction_likelihood is None
    belief = belief_filter.initial(np.asarray(config.scene.ee_start))
    assert belief.p_inconsistent == 0.0
