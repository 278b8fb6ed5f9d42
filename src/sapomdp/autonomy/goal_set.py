"""Goals that follow the world: the goal set from the objects' live poses, and what the belief
does when objects move, appear or vanish (docs/moving-goals.md).

An arm that senses its scene (:class:`~sapomdp.autonomy.arm.ObjectSensingArm`: the simulated
robosuite arm's bodies, the ROS node's object topic) reports each object's position in the
frame and reference point of ``scene.objects[].position`` (workspace frame, m). At every
control step, after the belief update and before planning, the loop asks
:meth:`GoalTracker.follow` for the belief over the objects as they are now:

- **moved**: an object keeps its probability; its goal point (the position raised by
  ``scene.hover_height``; in 2D at the height of ``ee_start``) moves to the live pose once the
  object is more than ``scene.follow_tolerance`` from the point in use (smaller motions, such
  as a body settling on the table, change nothing, so a run where nothing moves is the run with
  configured goals, byte for byte);
- **appeared**: ``k`` new objects among ``n`` kept ones get the prior share ``1/(n + k)`` each,
  the kept ones keep their ratios (``b ← n/(n + k)·b ⊕ 1/(n + k)`` per new object), and each new
  object's operator-mode probabilities are the belief's;
- **vanished**: an object's probability is removed and the rest renormalised; if the vanished
  objects held all the mass, the belief falls back to the uniform prior over the remaining ones
  (the operator-mode probabilities kept).

Everything is in log space (no NaN, no underflow to an empty belief). The kept objects stay in
the belief's order, new ones follow in the order they were reported, and every name stays with
its probability. An observation with no objects changes nothing: a goal set is never empty, so
the robot keeps the last goals it knew.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.geometry import FloatArray
from sapomdp.config import GoalPoints, SAConfig, Space

#: Object name → position (3,), m, workspace frame, in the reference point of
#: ``scene.objects[].position`` (the object's centre).
ObjectPositions = Mapping[str, Sequence[float] | FloatArray]


def with_goal_set(belief: GoalBelief, names: Sequence[str], points: FloatArray) -> GoalBelief:
    """``belief`` over the goal set ``names`` at the goal points ``points`` (N, 3), m: the rule
    of this module for objects that vanished (not in ``names``) and appeared (not in
    ``belief.names``); the points of every kept object are replaced by the given ones.

    The result lists the kept objects in ``belief``'s order, then the new ones in ``names``'
    order.

    Raises:
        ValueError: ``names`` is empty, has duplicates, or does not match ``points``.
    """
    given = list(names)
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if not given or len(set(given)) != len(given) or len(given) != len(pts):
        raise ValueError(
            f"a goal set needs one point (3 numbers) per name, at least one name and no "
            f"duplicate; got {given} and {len(pts)} points"
        )
    point_of = dict(zip(given, pts, strict=True))
    if set(given) == set(belief.names):  # only moved: the probabilities stay, bit for bit
        moved = np.array([point_of[name] for name in belief.names], dtype=np.float64)
        return dataclasses.replace(belief, positions=moved)
    kept = [i for i, name in enumerate(belief.names) if name in point_of]
    added = [name for name in given if name not in belief.names]
    out_names = tuple(belief.names[i] for i in kept) + tuple(added)
    positions = np.array([point_of[name] for name in out_names], dtype=np.float64)
    joint = belief.log_joint
    with np.errstate(divide="ignore", invalid="ignore"):
        total = np.logaddexp.reduce(joint.ravel())
        mode = np.logaddexp.reduce(joint, axis=1, keepdims=True) - total  # (modes, 1)
        kept_joint = joint[:, kept]
        kept_mass = np.logaddexp.reduce(kept_joint.ravel()) if kept else -np.inf
    n, k = len(kept), len(added)
    if n and np.isfinite(kept_mass):
        kept_joint = kept_joint - kept_mass
    else:
        # nothing kept, or the vanished objects held all the mass: the uniform prior over
        # the remaining objects, with the belief's operator modes
        kept_joint = np.broadcast_to(mode - np.log(n) if n else mode[:, :0], (len(mode), n))
    if k:
        new = np.broadcast_to(mode - np.log(n + k), (len(mode), k))  # 1/(n + k) each
        kept_part = kept_joint + (np.log(n / (n + k)) if n else 0.0)
        log_joint = np.concatenate([kept_part, new], axis=1)
    else:
        log_joint = np.array(kept_joint, dtype=np.float64)
    return dataclasses.replace(
        belief, log_joint=np.ascontiguousarray(log_joint), names=out_names, positions=positions
    )


@dataclass(frozen=True)
class GoalTracker:
    """How a scene's live object positions become the goal set
    (``scene.goal_points = "follow"``).

    Attributes:
        hover_height: a goal point is the object's position raised by this, m.
        plane_z: in 2D the height of every goal point (``ee_start``'s), m; ``None`` in 3D.
        tolerance: a kept object's goal point moves once the object is farther than this from
            it (measured on the goal point the live pose gives), m.
    """

    hover_height: float
    plane_z: float | None
    tolerance: float

    @classmethod
    def from_config(cls, config: SAConfig) -> GoalTracker | None:
        """The tracker of ``config.scene``, or ``None`` with ``goal_points = "configured"``."""
        scene = config.scene
        if scene.goal_points is GoalPoints.CONFIGURED:
            return None
        plane = scene.ee_start[2] if scene.space is Space.TWO_D else None
        return cls(scene.hover_height, plane, scene.follow_tolerance)

    def goal_point(self, position: Sequence[float] | FloatArray) -> FloatArray:
        """The goal point (3,) of an object at ``position`` (m, workspace frame)."""
        point = np.array(position, dtype=np.float64).reshape(3)
        point[2] = point[2] + self.hover_height if self.plane_z is None else self.plane_z
        return point

    def follow(self, belief: GoalBelief, objects: ObjectPositions) -> GoalBelief:
        """``belief`` over ``objects`` as they are now (the rule of this module); ``belief``
        itself when no goal point moved beyond the tolerance and no object appeared or
        vanished, or when ``objects`` is empty.

        Raises:
            ValueError: a position is not 3 finite numbers.
        """
        if not objects:
            return belief
        live = {name: self.goal_point(p) for name, p in objects.items()}
        for name, point in live.items():
            if not np.all(np.isfinite(point)):
                raise ValueError(f"object {name!r}: position {point.tolist()} is not finite")
        order = [n for n in belief.names if n in live] + [n for n in live if n not in belief.names]
        points = []
        moved = False
        for name in order:
            point = live[name]
            if name in belief.names:
                used = belief.positions[belief.names.index(name)]
                if float(np.linalg.norm(point - used)) <= self.tolerance:
                    point = used
                else:
                    moved = True
            points.append(point)
        if set(live) == set(belief.names) and not moved:
            return belief
        return with_goal_set(belief, order, np.array(points))
