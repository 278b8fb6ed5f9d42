"""Goal-belief update time for a given number of goals."""

from __future__ import annotations

import statistics
import time

import numpy as np

from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.geometry import directions
from sapomdp.autonomy.likelihood import ProgressLikelihood
from sapomdp.config import Space
from sapomdp.core.belief import CategoricalBelief


def belief_update_ms(n_goals: int, repeats: int, space: Space = Space.THREE_D) -> float:
    """Median wall time of one ``GoalBeliefUpdater.update`` with ``n_goals`` goals in ``space``
    (progress likelihood, β = 0.01 m; in 2D the goals lie in the end effector's plane) over
    ``repeats`` timed updates (after 3 untimed ones), ms."""
    rng = np.random.default_rng(n_goals)
    dirs = directions(space)
    ee = np.array([0.5, 0.0, 1.0])
    goals = rng.uniform([0.3, -0.5, 0.8], [0.9, 0.5, 0.9], (n_goals, 3))
    if space is Space.TWO_D:
        goals[:, 2] = ee[2]
    names = tuple(f"goal{i}" for i in range(n_goals))
    belief = GoalBelief.from_prior(ee, CategoricalBelief.uniform(n_goals), names, goals, 0.1)
    updater = GoalBeliefUpdater(ProgressLikelihood(0.01, 0.01, dirs), 0.001, len(dirs) - 1)
    times = []
    for i in range(repeats + 3):
        key = 1 + i % (len(dirs) - 1)
        after = belief.ee + 0.01 * dirs[key]
        start = time.perf_counter()
        belief = updater.update(belief, after, key)
        times.append(time.perf_counter() - start)
    return 1000.0 * float(statistics.median(times[3:]))
