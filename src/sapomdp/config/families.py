"""Scenario families: a scenario's ``[family]`` table describes random table layouts, and
``episode.seed`` draws one, so every seed is a new table.

A family replaces ``scene.objects``, ``scene.default_goal`` and the operator's goals
(``operator.initial_goal``, ``operator.goal``, ``operator.switch_step``) by draws from an
explicit :class:`numpy.random.Generator` seeded from ``(episode.seed, LAYOUT_STREAM)``, a stream
of its own, so the layout does not depend on the planner, the operator kind or anything else
in the config: every planner of a benchmark meets the same table at the same seed (paired
comparisons). The same seed always gives the same layout, and so the same ``episode.jsonl``.

The keys are the fields of :class:`FamilySpec` (each with its meaning, unit and bounds);
positions are in the SAPOMDP workspace frame, m. For example::

    [family]
    arrangement = "inline"
    n_objects = [3, 6]
    min_spacing = 0.04
    initial_goal = "far"
    default_goal = "initial"

Distances are measured in the space the arm moves in: x/y when ``scene.space = "2d"`` (the goal
points are then the objects' x/y at ``ee_start``'s height), x/y/z otherwise. ``near``/``far``
are the objects whose goal points (position + ``scene.hover_height``) are nearest to / farthest
from ``ee_start``; in the ``inline`` arrangement they are the near object on the way and the far
one. The inline near object sits where its goal point is on the way (so above the table, as on a
box; it is exempt from the region's z range but not from its x/y range).

The region must lie in the scene's workspace and, on the Sawyer (``episode.backend =
"robosuite"``), on its table (:data:`TABLE_TOP_WS`). Objects are
named ``o1 .. oN`` in the order drawn. A layout that cannot be completed is started again;
after :data:`MAX_RESTARTS` restarts the spacing is taken to be impossible in the region (a
:class:`~sapomdp.errors.UserError`, one line).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, ClassVar, TypeVar

import numpy as np

from sapomdp.config.sections import ArmKind, SceneConfig, Space
from sapomdp.config.settings import Section, setting
from sapomdp.config.tables import config_from_mapping
from sapomdp.errors import UserError

#: The top of the arms' table (robosuite's Lift table, the same for every arm) in the
#: workspace frame, ``(low, high)`` m: where objects can stand (x, y in the box, z at or above
#: ``low[2]``). The arms' own statement of it, from their world frame, is
#: ``sapomdp.robot.robosuite_arm.TABLE_TOP_REGION_WS`` (``tests/robot/test_frames.py`` checks
#: that the two agree).
TABLE_TOP_WS = ((0.16, -0.4, 0.8), (0.96, 0.4, 0.8))

#: Second entropy word of the layout's seed sequence: ``SeedSequence([episode.seed, this])``.
LAYOUT_STREAM = 0x1A_7E_57
#: Candidate positions drawn at once when placing one object.
BATCH = 512
#: Batches tried for one object before the layout is started again.
BATCHES_PER_OBJECT = 8
#: Restarts of a layout before the family is declared impossible.
MAX_RESTARTS = 64


class Arrangement(StrEnum):
    SCATTER = "scatter"  #: every object uniformly in the region (with the spacing rules)
    INLINE = "inline"  #: a near object on the way from ee_start to a far one, others scattered


class FirstGoal(StrEnum):
    """The operator's first goal in a drawn layout."""

    RANDOM = "random"  #: an object drawn uniformly
    NEAR = "near"  #: the object whose goal point is nearest ee_start (inline: the near one)
    FAR = "far"  #: the farthest (inline: the far one)


class GoalChoice(StrEnum):
    """The robot's default goal (its prior's mode) in a drawn layout."""

    RANDOM = "random"  #: an object drawn uniformly
    NEAR = "near"  #: the object whose goal point is nearest ee_start (inline: the near one)
    FAR = "far"  #: the farthest (inline: the far one)
    INITIAL = "initial"  #: default_goal only: the operator's initial goal
    OTHER = "other"  #: default_goal only: a random object other than the operator's initial goal


_E = TypeVar("_E", bound=StrEnum)
IntRange = tuple[int, int]
Point = tuple[float, float, float]


@dataclass(frozen=True)
class FamilySpec(Section):
    """A parsed, checked ``[family]`` table (see the module docstring). Lengths in m."""

    KEY: ClassVar[str] = "family"

    arrangement: Arrangement = setting(
        Arrangement.SCATTER, doc="How the objects are placed in the region."
    )
    n_objects: IntRange = setting(
        (3, 3), doc="Objects per layout: a number, or [low, high] drawn uniformly (inclusive)."
    )
    min_spacing: float = setting(
        0.05, doc="Every two objects are at least this far apart.", unit="m", bounds="[0, inf)"
    )
    max_spacing: float = setting(
        0.0,
        doc="Every object has a neighbour at most this far (0: no limit).",
        unit="m",
        bounds="[0, inf)",
    )
    region_low: Point = setting(
        (0.40, -0.35, 0.81), doc="Lower corner of the box the objects are placed in.", unit="m"
    )
    region_high: Point = setting(
        (0.85, 0.35, 0.85), doc="Upper corner of the box the objects are placed in.", unit="m"
    )
    initial_goal: FirstGoal = setting(
        FirstGoal.RANDOM, doc="The operator's first goal: random, near or far."
    )
    default_goal: GoalChoice = setting(
        GoalChoice.INITIAL,
        doc="The robot's default goal (its prior); other: a random object but the initial goal.",
    )
    switch_probability: float = setting(
        0.0, doc="Chance the operator switches to another (random) object.", bounds="[0, 1]"
    )
    switch_step: IntRange = setting(
        (6, 6), doc="The step of the switch: a number or [low, high] (inclusive)."
    )
    inline_fraction: tuple[float, float] = setting(
        (0.4, 0.6), doc="Inline: where the near goal point lies on the way, [low, high] in (0, 1)."
    )
    inline_offset: float = setting(
        0.03,
        doc="Inline: the near goal point's largest distance from the way.",
        unit="m",
        bounds="[0, inf)",
    )

    def check(self) -> None:
        if 0 < self.max_spacing < self.min_spacing:
            raise UserError(
                f"family.max_spacing = {self.max_spacing} m is below "
                f"family.min_spacing = {self.min_spacing} m"
            )
        if any(lo > hi for lo, hi in zip(self.region_low, self.region_high, strict=True)):
            raise UserError(
                f"family.region_low = {list(self.region_low)} must not exceed "
                f"family.region_high = {list(self.region_high)}"
            )
        if self.arrangement is Arrangement.INLINE and self.n_objects[0] < 2:
            raise UserError(
                "family.arrangement = 'inline' needs n_objects >= 2 (a near and a far one)"
            )
        needs_two = self.switch_probability > 0 or self.default_goal is GoalChoice.OTHER
        if needs_two and self.n_objects[0] < 2:
            raise UserError("family: a goal switch or default_goal = 'other' needs n_objects >= 2")


@dataclass(frozen=True)
class Layout:
    """One drawn table: object positions (m, workspace frame) and the goals."""

    names: tuple[str, ...]
    positions: np.ndarray  #: (n, 3), m
    initial_goal: str
    goal: str
    default_goal: str
    switch_step: int

    def tables(self) -> dict[str, Any]:
        """The ``scene`` and ``operator`` keys this layout sets."""
        return {
            "scene": {
                "objects": [
                    {"name": n, "position": [float(x) for x in p]}
                    for n, p in zip(self.names, self.positions, strict=True)
                ],
                "default_goal": self.default_goal,
            },
            "operator": {
                "initial_goal": self.initial_goal,
                "goal": self.goal,
                "switch_step": self.switch_step,
            },
        }


_KEYS = tuple(f.name for f in dataclasses.fields(FamilySpec))


def _number(table: Mapping[str, Any], key: str) -> float:
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise UserError(f"family.{key} = {v!r} must be a finite number")
    return float(v)


def _int_range(table: Mapping[str, Any], key: str, minimum: int) -> IntRange:
    v = table[key]
    if isinstance(v, int) and not isinstance(v, bool):
        lo = hi = v
    elif (
        isinstance(v, list)
        and len(v) == 2
        and all(isinstance(x, int) and not isinstance(x, bool) for x in v)
    ):
        lo, hi = v
    else:
        raise UserError(f"family.{key} = {v!r} must be an integer or [low, high] integers")
    if lo < minimum or hi < lo:
        raise UserError(f"family.{key} = {v!r} needs {minimum} <= low <= high")
    return (lo, hi)


def _point(table: Mapping[str, Any], key: str) -> Point:
    v = table[key]
    ok = isinstance(v, list) and len(v) == 3
    if not ok or any(isinstance(x, bool) or not isinstance(x, int | float) for x in v):
        raise UserError(f"family.{key} = {v!r} must be a list of 3 numbers (m)")
    return (float(v[0]), float(v[1]), float(v[2]))


def _enum(table: Mapping[str, Any], key: str, kind: type[_E]) -> _E:
    v = table[key]
    names = ", ".join(repr(a.value) for a in kind)
    if not isinstance(v, str) or v not in {a.value for a in kind}:
        raise UserError(f"family.{key} = {v!r} is not one of {names}")
    return kind(v)


def family_spec(table: Mapping[str, Any]) -> FamilySpec:
    """Check a ``[family]`` table; raises :class:`UserError` with one line on any problem."""
    if not isinstance(table, Mapping):
        raise UserError("family must be a table ([family])")
    unknown = sorted(set(table) - set(_KEYS))
    if unknown:
        raise UserError(f"unknown key family.{unknown[0]}; valid keys: {', '.join(_KEYS)}")
    kw: dict[str, Any] = {}
    for key in table:
        if key == "arrangement":
            kw[key] = _enum(table, key, Arrangement)
        elif key == "initial_goal":
            kw[key] = _enum(table, key, FirstGoal)
        elif key == "default_goal":
            kw[key] = _enum(table, key, GoalChoice)
        elif key == "n_objects":
            kw[key] = _int_range(table, key, 1)
        elif key == "switch_step":
            kw[key] = _int_range(table, key, 0)
        elif key in ("region_low", "region_high"):
            kw[key] = _point(table, key)
        elif key == "inline_fraction":
            v = table[key]
            if not (
                isinstance(v, list)
                and len(v) == 2
                and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)
                and 0 < v[0] <= v[1] < 1
            ):
                raise UserError(f"family.inline_fraction = {v!r} must be [low, high] in (0, 1)")
            kw[key] = (float(v[0]), float(v[1]))
        else:
            kw[key] = _number(table, key)
    return FamilySpec(**kw)


def check_region(spec: FamilySpec, scene: SceneConfig, arm: ArmKind) -> None:
    """The placement region must lie in the workspace and, on the Sawyer, on its table."""
    low, high = np.asarray(spec.region_low), np.asarray(spec.region_high)
    if (low < np.asarray(scene.workspace_low)).any() or (
        high > np.asarray(scene.workspace_high)
    ).any():
        raise UserError(
            f"family region {list(spec.region_low)}..{list(spec.region_high)} m is not inside "
            f"the workspace {list(scene.workspace_low)}..{list(scene.workspace_high)} m"
        )
    if arm is ArmKind.ROBOSUITE:
        t_low, t_high = (np.asarray(p) for p in TABLE_TOP_WS)
        if (low[:2] < t_low[:2]).any() or (high[:2] > t_high[:2]).any() or low[2] < t_low[2]:
            raise UserError(
                f"family region {list(spec.region_low)}..{list(spec.region_high)} m is not on "
                f"the Sawyer's table: x in [{t_low[0]:.2f}, {t_high[0]:.2f}], y in "
                f"[{t_low[1]:.2f}, {t_high[1]:.2f}], z >= {t_low[2]:.2f} m"
            )


def layout_rng(seed: int) -> np.random.Generator:
    """The layout's own Generator for ``episode.seed`` (independent of the episode's streams)."""
    return np.random.default_rng(np.random.SeedSequence([seed, LAYOUT_STREAM]))


class _Geometry:
    """Distances in the motion space and goal points (see the module docstring)."""

    def __init__(self, scene: SceneConfig) -> None:
        self.start = np.asarray(scene.ee_start, dtype=np.float64)
        self.hover = float(scene.hover_height)
        self.planar = scene.space is Space.TWO_D

    def project(self, p: np.ndarray) -> np.ndarray:
        return p[..., :2] if self.planar else p

    def goal_point(self, p: np.ndarray) -> np.ndarray:
        g = np.array(p, dtype=np.float64)
        g[..., 2] = self.start[2] if self.planar else g[..., 2] + self.hover
        return g

    def start_distance(self, p: np.ndarray) -> np.ndarray:
        return np.linalg.norm(self.project(self.goal_point(p) - self.start), axis=-1)


def _fits(
    candidates: np.ndarray, placed: list[np.ndarray], spec: FamilySpec, geo: _Geometry
) -> np.ndarray:
    """Which candidates keep the spacing rules with the objects already placed."""
    if not placed:
        return np.ones(len(candidates), dtype=bool)
    d = np.linalg.norm(
        geo.project(candidates)[:, None, :] - geo.project(np.asarray(placed))[None, :, :], axis=2
    )
    ok = d.min(axis=1) >= spec.min_spacing
    if spec.max_spacing > 0:
        ok &= d.min(axis=1) <= spec.max_spacing
    return ok


def _scatter_one(
    rng: np.random.Generator, placed: list[np.ndarray], spec: FamilySpec, geo: _Geometry
) -> np.ndarray | None:
    low, high = np.asarray(spec.region_low), np.asarray(spec.region_high)
    for _ in range(BATCHES_PER_OBJECT):
        candidates = np.round(rng.uniform(low, high, size=(BATCH, 3)), 4)
        ok = np.flatnonzero(_fits(candidates, placed, spec, geo))
        if len(ok):
            return candidates[ok[0]]
    return None


def _inline_pair(
    rng: np.random.Generator, spec: FamilySpec, geo: _Geometry
) -> tuple[np.ndarray, np.ndarray] | None:
    """A far object in the region and a near one whose goal point is on the way to it."""
    low, high = np.asarray(spec.region_low), np.asarray(spec.region_high)
    for _ in range(BATCHES_PER_OBJECT * 8):
        far = np.round(rng.uniform(low, high), 4)
        far_goal = geo.goal_point(far)
        f = rng.uniform(*spec.inline_fraction)
        on_line = geo.start + f * (far_goal - geo.start)
        way = geo.project(far_goal - geo.start)
        way = way / max(float(np.linalg.norm(way)), 1e-12)
        offset = rng.normal(size=way.shape)
        offset -= (offset @ way) * way  # perpendicular to the way
        norm = float(np.linalg.norm(offset))
        if norm > 0:
            offset *= spec.inline_offset * math.sqrt(rng.uniform()) / norm
        near_goal = geo.project(on_line).copy() + offset
        near = np.empty(3)
        near[: len(near_goal)] = near_goal
        if geo.planar:
            near[2] = far[2]
        else:
            near[2] -= geo.hover
        near = np.round(near, 4)
        in_xy = (near[:2] >= low[:2]).all() and (near[:2] <= high[:2]).all()
        if in_xy and _fits(near[None], [far], spec, geo)[0]:
            return far, near
    return None


def draw_layout(spec: FamilySpec, scene: SceneConfig, seed: int) -> Layout:
    """The layout of ``spec`` for ``episode.seed = seed`` (deterministic in ``seed``)."""
    geo = _Geometry(scene)
    rng = layout_rng(seed)
    n = int(rng.integers(spec.n_objects[0], spec.n_objects[1] + 1))
    for _ in range(MAX_RESTARTS):
        placed: list[np.ndarray] = []
        near_index = far_index = None
        if spec.arrangement is Arrangement.INLINE:
            pair = _inline_pair(rng, spec, geo)
            if pair is None:
                continue
            placed = [pair[0], pair[1]]
            far_index, near_index = 0, 1
        while len(placed) < n:
            p = _scatter_one(rng, placed, spec, geo)
            if p is None:
                break
            placed.append(p)
        if len(placed) == n:
            return _with_goals(spec, rng, np.asarray(placed), geo, near_index, far_index)
    raise UserError(
        f"family: cannot place {n} objects {spec.min_spacing} m apart"
        + (f" (each within {spec.max_spacing} m of another)" if spec.max_spacing > 0 else "")
        + f" in {list(spec.region_low)}..{list(spec.region_high)} m (seed {seed}); "
        "enlarge the region or change the spacing"
    )


def _with_goals(
    spec: FamilySpec,
    rng: np.random.Generator,
    positions: np.ndarray,
    geo: _Geometry,
    near_index: int | None,
    far_index: int | None,
) -> Layout:
    n = len(positions)
    names = tuple(f"o{i + 1}" for i in range(n))
    d = geo.start_distance(positions)
    near = near_index if near_index is not None else int(np.argmin(d))
    far = far_index if far_index is not None else int(np.argmax(d))

    def pick(choice: GoalChoice, initial: int | None) -> int:
        if choice is GoalChoice.NEAR:
            return near
        if choice is GoalChoice.FAR:
            return far
        if choice is GoalChoice.INITIAL and initial is not None:
            return initial
        if choice is GoalChoice.OTHER and initial is not None:
            others = [i for i in range(n) if i != initial]
            return others[int(rng.integers(len(others)))]
        return int(rng.integers(n))

    initial = pick(GoalChoice(spec.initial_goal.value), None)
    default = pick(spec.default_goal, initial)
    goal, switch_step = initial, 0
    if spec.switch_probability > 0 and rng.uniform() < spec.switch_probability:
        others = [i for i in range(n) if i != initial]
        goal = others[int(rng.integers(len(others)))]
        switch_step = int(rng.integers(spec.switch_step[0], spec.switch_step[1] + 1))
    return Layout(names, positions, names[initial], names[goal], names[default], switch_step)


#: The keys a family draws (a family scenario's own values for them are replaced).
DRAWN_KEYS = {
    "scene": ("objects", "default_goal"),
    "operator": ("initial_goal", "goal", "switch_step"),
}


def expand_family(tables: Mapping[str, Any], family: Mapping[str, Any]) -> dict[str, Any]:
    """``tables`` (plain SAConfig tables) with the layout of ``family`` for their
    ``episode.seed`` drawn into ``scene`` and ``operator`` (:data:`DRAWN_KEYS`)."""
    spec = family_spec(family)
    stripped: dict[str, Any] = dict(tables)
    for section, keys in DRAWN_KEYS.items():
        stripped[section] = {
            k: v for k, v in dict(tables.get(section, {})).items() if k not in keys
        }
    base = config_from_mapping(stripped)  # the rest of the config, validated (one-line errors)
    check_region(spec, base.scene, base.episode.backend)
    drawn = draw_layout(spec, base.scene, base.episode.seed).tables()
    for section in DRAWN_KEYS:
        stripped[section] = {**stripped[section], **drawn[section]}
    return stripped
