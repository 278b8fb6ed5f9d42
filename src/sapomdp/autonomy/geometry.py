"""Directions, goal points and distances of the shared-autonomy workspace.

Robot actions and operator inputs share one set of unit directions: index 0 is "stay" (robot) or
"none" (operator); 1..4 are ±x, ±y; 5..6 are ±z in 3D.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from sapomdp.config import SAConfig, Space

FloatArray = NDArray[np.float64]

_ALL_DIRECTIONS = np.array(
    [[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
    dtype=np.float64,
)
_ALL_SUFFIXES = ("", "+x", "-x", "+y", "-y", "+z", "-z")


def directions(space: Space) -> FloatArray:
    """Unit displacement per action/input index, shape (A, 3): 5 in 2D, 7 in 3D."""
    return _ALL_DIRECTIONS[: 5 if space is Space.TWO_D else 7].copy()


def action_names(space: Space) -> tuple[str, ...]:
    n = 5 if space is Space.TWO_D else 7
    return ("stay", *_ALL_SUFFIXES[1:n])


def input_names(space: Space) -> tuple[str, ...]:
    n = 5 if space is Space.TWO_D else 7
    return ("none", *_ALL_SUFFIXES[1:n])


def goal_points(config: SAConfig) -> FloatArray:
    """The point each object is reached at, shape (N, 3), workspace frame, m.

    ``hover_height`` above the object; in 2D projected onto the plane of ``ee_start``.
    """
    pts = np.array([o.position for o in config.scene.objects], dtype=np.float64)
    pts[:, 2] += config.scene.hover_height
    if config.scene.space is Space.TWO_D:
        pts[:, 2] = config.scene.ee_start[2]
    return pts


def distances(ee: FloatArray, goals: FloatArray) -> FloatArray:
    """Euclidean distance (m) from one point ``ee`` (3,) to every goal (N, 3)."""
    return np.sqrt(np.sum((goals - ee) ** 2, axis=-1))


#: Positions on the action lattice can land exactly on the threshold; 1 nm decides for "reached".
REACH_TOLERANCE = 1e-9


def reached_index(ee: FloatArray, goals: FloatArray, threshold: float) -> int | None:
    """Index of the nearest goal within ``threshold`` m of ``ee``, or ``None``."""
    d = distances(ee, goals)
    i = int(np.argmin(d))
    return i if d[i] <= threshold + REACH_TOLERANCE else None


def greedy_direction(ee: FloatArray, goal: FloatArray, dirs: FloatArray, step: float) -> int:
    """The action index whose step of ``step`` m brings ``ee`` closest to ``goal`` (0 if none
    improves)."""
    after = ee + step * dirs
    return int(np.argmin(np.sum((after - goal) ** 2, axis=1)))
