"""PBVI on the arm: the SAPOMDP discretised on a workspace grid, solved as a MOMDP.

The end-effector position is fully observed and only the goal is hidden, so the grid model is
a mixed-observability MDP (:mod:`sapomdp.solvers.momdp_pbvi`): the observed part is the grid
cell, the hidden part the goal, and the belief the planner plans over is the marginal goal
belief the loop already keeps.

Discretisation (:class:`WorkspaceGrid`, :func:`discretise`):

- cells are the points of a regular lattice of spacing ``resolution`` (m) anchored at
  ``ee_start`` (so the start is a cell centre), covering the bounding box of the start and the
  goal points plus ``margin`` (m), clipped to the workspace; x/y only in 2D (z fixed at the
  start's height, where the 2D goal points lie);
- the move of action ``a`` under operator input ``o`` is the model's arbitrated command
  (:func:`~sapomdp.autonomy.arbitration.fixed_blend`); from a cell centre it lands between
  lattice points and is spread over the ``2^D`` surrounding cells by multilinear interpolation
  (Munos & Moore 2002), so a step of ``step_size`` smaller than ``resolution`` still advances on
  average by the right amount; positions are clipped to the grid box;
- ``P(o | cell, goal)`` is the model's operator model (presses with ``input_probability``, keys
  by noisy-rational progress, :func:`~sapomdp.autonomy.likelihood.key_log_probs`). Under
  reactive silence (:mod:`sapomdp.autonomy.silence`) the grid keeps its part that needs no
  memory: within reach of ``g`` the operator asks for the grasp with ``press_when_stalled``, so
  silence over an object is evidence against it. The part that depends on the motion the
  operator saw is not modelled: a cell does not say how the arm got there, and the last
  ``d + 1`` moves (``d`` the reaction delay in steps) would multiply the cells by
  ``7^(d + 1)`` (343 in 3D at the default 2 steps); away from the objects the grid presses with
  ``input_probability``. Under adaptive silence the grid has no operator kind either: its
  grasp-request rate within reach is the consistent operator's kinds mixed at their prior,
  ``ρ·press_when_stalled + (1 − ρ)·input_probability`` (``ρ = belief.reactive_prior``), and PBVI
  acts on the adaptive filter's goal marginal. The loop's belief, which PBVI acts on, uses the
  whole model (with adaptive silence it learns the kind; the grid's value function does not);
- the immediate reward is the model's progress reward and step cost for the continuous move from
  the cell centre; a cell is *at object j* if its centre lies within ``goal_threshold`` of
  ``j``'s goal point, the continuous test at the centre (with ``resolution`` at most
  ``2·goal_threshold/√D`` every goal has such a cell). Hovering there ends nothing;
- the grasp: in a cell at object ``j``, the grasp request (``o = grasp``, which the operator
  model sends there with ``input_probability`` when ``j`` is their goal) or the ``grasp``
  action with no input moves to an absorbing *grasped-j* cell (one extra terminal cell per
  object) whose arrival pays ``+goal_reward`` if ``j`` is the operator's goal and
  ``−wrong_goal_penalty`` otherwise. Each cell has one extra successor slot for this (the
  grasped cell of its object; the cell itself where no object is within reach, where a grasp
  is a ``stay``);
- the goal switches with the model's ``goal_switch_probability``.

Acting (:class:`GridPBVIPolicy`): one exact step from the *continuous* end-effector position
(continuous reach test for the grasp, progress and reward as in the SAPOMDP), then the grid
value function at the interpolated successors, at the loop's marginal goal belief. So PBVI's
grasp rule is its value function's: grasp when ``Σ_g b(g)·(±R)`` beats moving on or waiting
for the operator's request.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sapomdp.autonomy.arbitration import fixed_blend
from sapomdp.autonomy.geometry import REACH_TOLERANCE, FloatArray
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.config import RobotGrasp, Space
from sapomdp.core.belief import CategoricalBelief
from sapomdp.solvers.assistance import GoalBeliefLike
from sapomdp.solvers.momdp_pbvi import (
    GridMOMDP,
    IntArray,
    MOMDPPBVISolver,
    MOMDPValueFunction,
)


@dataclass(frozen=True)
class WorkspaceGrid:
    """A regular lattice of cell centres in the workspace frame (m).

    Attributes:
        low: (3,) the centre of cell 0, m.
        resolution: lattice spacing, m.
        shape: cells per moving axis (``dims`` of them: 2 in 2D, 3 in 3D).
        dims: the number of moving axes (x, y[, z]); in 2D every centre has ``low[2]`` as z.
    """

    low: FloatArray
    resolution: float
    shape: tuple[int, ...]

    @property
    def dims(self) -> int:
        return len(self.shape)

    @property
    def n_cells(self) -> int:
        return int(np.prod(self.shape))

    @property
    def high(self) -> FloatArray:
        """(3,) the centre of the last cell, m."""
        h = self.low.copy()
        h[: self.dims] += self.resolution * (np.array(self.shape) - 1)
        return h

    @classmethod
    def around(
        cls,
        anchor: Sequence[float],
        points: FloatArray,
        *,
        space: Space,
        resolution: float,
        margin: float,
        workspace_low: Sequence[float] | FloatArray,
        workspace_high: Sequence[float] | FloatArray,
    ) -> WorkspaceGrid:
        """The lattice through ``anchor`` (m) covering ``anchor``, ``points`` (P, 3) and
        ``margin`` m around their bounding box, within the workspace box."""
        if resolution <= 0 or margin < 0:
            raise ValueError(f"resolution {resolution} must be > 0 m and margin {margin} >= 0 m")
        dims = 2 if space is Space.TWO_D else 3
        a = np.asarray(anchor, dtype=np.float64)
        pts = np.vstack([a[None], np.asarray(points, dtype=np.float64).reshape(-1, 3)])
        box_low = np.maximum(pts.min(axis=0) - margin, np.asarray(workspace_low, float))
        box_high = np.minimum(pts.max(axis=0) + margin, np.asarray(workspace_high, float))
        below = np.floor((a - box_low) / resolution + 1e-9)
        above = np.floor((box_high - a) / resolution + 1e-9)
        low = a.copy()
        low[:dims] = a[:dims] - below[:dims] * resolution
        shape = tuple(int(n) for n in (below + above + 1)[:dims])
        return cls(low, float(resolution), shape)

    def centres(self) -> FloatArray:
        """(C, 3) cell centres in flat (C-order) index order, m."""
        axes = [self.low[d] + self.resolution * np.arange(n) for d, n in enumerate(self.shape)]
        mesh = np.meshgrid(*axes, indexing="ij")
        out = np.tile(self.low, (self.n_cells, 1))
        for d in range(self.dims):
            out[:, d] = mesh[d].ravel()
        return out

    def _coords(self, points: FloatArray) -> FloatArray:
        """Lattice coordinates (P, dims) of points (P, 3), clipped to the grid box."""
        u = (np.asarray(points, float)[:, : self.dims] - self.low[: self.dims]) / self.resolution
        return np.clip(u, 0.0, np.array(self.shape, dtype=np.float64) - 1.0)

    def snap(self, points: FloatArray) -> IntArray:
        """Flat index of the nearest cell to each point (P, 3), clipped to the grid; (P,)."""
        idx = np.rint(self._coords(points)).astype(np.int64)
        return np.ravel_multi_index(tuple(idx.T), self.shape).astype(np.int64)

    def interpolate(self, points: FloatArray) -> tuple[IntArray, FloatArray]:
        """Multilinear interpolation of points (P, 3), clipped to the grid box: the ``2^dims``
        surrounding cells (P, 2^dims) and their weights (P, 2^dims), summing to 1."""
        u = self._coords(points)
        base = np.minimum(np.floor(u), np.array(self.shape) - 1).astype(np.int64)
        frac = u - base
        idx, wts = [], []
        for corner in itertools.product((0, 1), repeat=self.dims):
            c = np.array(corner)
            cell = np.minimum(base + c, np.array(self.shape) - 1)
            idx.append(np.ravel_multi_index(tuple(cell.T), self.shape))
            wts.append(np.prod(np.where(c == 1, frac, 1.0 - frac), axis=1))
        return np.stack(idx, axis=1).astype(np.int64), np.stack(wts, axis=1)


def operator_input_probs(model: SharedAutonomyPOMDP, points: FloatArray) -> FloatArray:
    """``P(o | ee, g)`` of the model's operator model at each point (P, 3): shape (P, N, O).

    ``o = 0`` (no key) has ``1 − input_probability``; within reach of ``g`` the grasp request
    has ``input_probability`` (under reactive or adaptive silence
    :attr:`~sapomdp.autonomy.silence.ReactiveSilence.at_goal_press_probability`, and no key
    ``1 −`` that); elsewhere key ``o`` has ``input_probability`` times the
    noisy-rational progress probability (vectorised
    :func:`~sapomdp.autonomy.likelihood.key_log_probs`)."""
    goals, dirs, step = model.environment.goals, model.directions, model.step_size
    pts = np.asarray(points, float)
    before = np.sqrt(np.sum((goals[None] - pts[:, None]) ** 2, axis=2))  # (P, N)
    after = pts[:, None, :] + step * dirs[None, 1:, :]  # (P, K, 3)
    to_go = np.sqrt(np.sum((goals[None, :, None, :] - after[:, None]) ** 2, axis=3))  # (P,N,K)
    utility = -(step + to_go - before[:, :, None]) / model.input_temperature
    utility -= utility.max(axis=2, keepdims=True)
    keys = np.exp(utility)
    keys /= keys.sum(axis=2, keepdims=True)
    at_goal = (before <= model.goal_threshold + REACH_TOLERANCE)[:, :, None]  # (P, N, 1)
    p = np.full(at_goal.shape, model.input_probability)
    if model.silence is not None:  # reactive or adaptive silence: the grasp request's rate
        p[at_goal] = model.silence.at_goal_press_probability
    none = 1.0 - p
    return np.concatenate([none, np.where(at_goal, 0.0, p * keys), p * at_goal], axis=2)


def commands(model: SharedAutonomyPOMDP) -> FloatArray:
    """The arbitrated displacement (m) of every (action, input) when nothing is grasped (a
    grasp action or request counts as ``stay`` / ``none``), shape (A, O, 3)."""
    dirs = np.vstack([model.directions, np.zeros((1, 3))])  # the grasp index moves nothing
    return np.array(
        [
            [
                fixed_blend(
                    dirs[o],
                    dirs[a],
                    o not in (0, model.grasp),
                    model.arbitration_weight,
                    model.step_size,
                )
                for o in range(model.n_observations)
            ]
            for a in range(model.n_actions)
        ]
    )


def grasp_happens(model: SharedAutonomyPOMDP) -> NDArray[np.bool_]:
    """``(A, O)``: where (action, input) grasp an object within reach in the planners' model
    (:meth:`SharedAutonomyPOMDP.planned_grasp_outcome`)."""
    a, o = np.meshgrid(np.arange(model.n_actions), np.arange(model.n_observations), indexing="ij")
    final = model.robot_grasp is RobotGrasp.FINAL
    return (o == model.grasp) | ((a == model.grasp) & ((o == 0) | final))


def within_reach(model: SharedAutonomyPOMDP, points: FloatArray) -> IntArray:
    """For each point (P, 3): the nearest object whose goal point lies within
    ``goal_threshold``, or −1 (the continuous reach test at every point)."""
    goals = model.environment.goals
    d = np.sqrt(np.sum((goals[None] - np.asarray(points, float)[:, None]) ** 2, axis=2))
    nearest = np.argmin(d, axis=1)
    close = d[np.arange(len(d)), nearest] <= model.goal_threshold + REACH_TOLERANCE
    return np.where(close, nearest, -1).astype(np.int64)


def progress_rewards(model: SharedAutonomyPOMDP, ee: FloatArray, after: FloatArray) -> FloatArray:
    """``progress_reward·(d − d′) − step_cost`` per goal for moves ``ee`` (P, 3) → ``after``
    (P, M, 3): shape (P, M, N)."""
    goals = model.environment.goals
    d0 = np.sqrt(np.sum((goals[None] - ee[:, None]) ** 2, axis=2))  # (P, N)
    d1 = np.sqrt(np.sum((goals[None, None] - after[:, :, None]) ** 2, axis=3))  # (P, M, N)
    return model.rewards.progress_reward * (d0[:, None, :] - d1) - model.rewards.step_cost


def goal_transition(n: int, switch_probability: float) -> FloatArray:
    """``P(g' | g)``: stay with ``1 − ε``, else one of the others uniformly."""
    if n == 1:
        return np.ones((1, 1))
    eps = switch_probability
    return (1.0 - eps) * np.eye(n) + eps / (n - 1) * (1.0 - np.eye(n))


def discretise(model: SharedAutonomyPOMDP, grid: WorkspaceGrid) -> GridMOMDP:
    """The SAPOMDP on ``grid`` as a :class:`GridMOMDP` (see the module docstring): the lattice's
    cells, then one absorbing grasped cell per object."""
    centres = grid.centres()
    n_cells, n_goals = grid.n_cells, model.n_goals
    n_a, n_o = model.n_actions, model.n_observations
    cmd = commands(model)  # (A, O, 3)
    grasps = grasp_happens(model)  # (A, O)
    # Slots: the integer lattice offsets the interpolation of any command can reach.
    frac = cmd[:, :, : grid.dims] / grid.resolution
    base = np.floor(frac + 1e-12).astype(np.int64)
    rem = np.clip(frac - base, 0.0, 1.0)
    offsets: dict[tuple[int, ...], int] = {}
    weights: dict[tuple[int, int, int], float] = {}
    for a in range(n_a):
        for o in range(n_o):
            for corner in itertools.product((0, 1), repeat=grid.dims):
                c = np.array(corner)
                w = float(np.prod(np.where(c == 1, rem[a, o], 1.0 - rem[a, o])))
                if w <= 1e-12:
                    continue
                key = tuple(int(v) for v in base[a, o] + c)
                j = offsets.setdefault(key, len(offsets))
                weights[(a, o, j)] = weights.get((a, o, j), 0.0) + w
    grasp_slot = len(offsets)  # the grasped cell of the cell's object (the cell itself if none)
    slot_weights = np.zeros((n_a, n_o, grasp_slot + 1))
    for (a, o, j), w in weights.items():
        slot_weights[a, o, j] = w
    slot_weights /= slot_weights.sum(axis=2, keepdims=True)
    slot_weights[grasps] = 0.0
    slot_weights[grasps, grasp_slot] = 1.0
    multi = np.stack(np.unravel_index(np.arange(n_cells), grid.shape), axis=1)
    top = np.array(grid.shape) - 1
    hit = within_reach(model, centres)
    lattice = np.stack(
        [
            np.ravel_multi_index(tuple(np.clip(multi + np.array(off), 0, top).T), grid.shape)
            for off in offsets
        ]
        + [np.where(hit >= 0, n_cells + hit, np.arange(n_cells))],
        axis=1,
    ).astype(np.int64)
    grasped = np.repeat(n_cells + np.arange(n_goals)[:, None], grasp_slot + 1, axis=1)
    obs = operator_input_probs(model, centres)  # (C, N, O)
    low, high = grid.low, grid.high
    after = np.clip(centres[:, None, :] + cmd.reshape(1, -1, 3), low, high)  # (C, A·O, 3)
    step_reward = progress_rewards(model, centres, after).reshape(n_cells, n_a, n_o, n_goals)
    step_reward[(hit >= 0)[:, None, None] & grasps[None]] = 0.0  # a grasp pays only its arrival
    rewards = np.einsum("caon,cno->cna", step_reward, obs)
    no_input = np.zeros((n_goals, n_goals, n_o))
    no_input[:, :, 0] = 1.0  # grasped cells are terminal: their observations are never used
    momdp = GridMOMDP(
        successors=np.vstack([lattice, grasped]),
        slot_weights=slot_weights,
        obs_probs=np.concatenate([obs, no_input]),
        rewards=np.concatenate([rewards, np.zeros((n_goals, n_goals, n_a))]),
        terminal=np.concatenate([np.zeros(n_cells, bool), np.ones(n_goals, bool)]),
        arrival=np.concatenate([np.zeros((n_cells, n_goals)), grasp_arrival(model)]),
        hidden_transition=goal_transition(n_goals, model.goal_switch_probability),
        discount=model.discount,
    )
    momdp.validate()
    return momdp


def grasp_arrival(model: SharedAutonomyPOMDP) -> FloatArray:
    """``(N, N)``: the reward of grasping object ``j`` (row) when the operator's goal is ``g``
    (column): ``+goal_reward`` on the diagonal, ``−wrong_goal_penalty`` elsewhere."""
    rw, n = model.rewards, model.n_goals
    return np.where(np.eye(n, dtype=bool), rw.goal_reward, -rw.wrong_goal_penalty)


@dataclass(frozen=True)
class GridPBVISolver:
    """PBVI on the arm: discretise, solve the MOMDP once, act by one-step lookahead.

    Attributes:
        anchor: the end effector's start, m (a cell centre).
        resolution: grid spacing, m.
        margin: padding of the grid box around the start and the goal points, m.
        solver: the point-based MOMDP solver (time budget, belief-set size, tolerance).
    """

    anchor: tuple[float, float, float]
    resolution: float = 0.02
    margin: float = 0.04
    solver: MOMDPPBVISolver = field(default_factory=MOMDPPBVISolver)

    def solve(self, model: SharedAutonomyPOMDP) -> GridPBVIPolicy:
        start = time.perf_counter()
        env = model.environment
        grid = WorkspaceGrid.around(
            self.anchor,
            env.goals,
            space=model.space,
            resolution=self.resolution,
            margin=self.margin,
            workspace_low=env.workspace_low,
            workspace_high=env.workspace_high,
        )
        momdp = discretise(model, grid)
        values = self.solver.solve(momdp)
        return GridPBVIPolicy(model, grid, values, time.perf_counter() - start)


@dataclass(frozen=True)
class GridPBVIPolicy:
    """Acts on the loop's :class:`~sapomdp.autonomy.belief.GoalBelief` (its marginal over goals).

    ``Q(ee, b, a) = Σ_o [Σ_g b(g) P(o|ee,g) r(ee, a, o, g)] + Σ_o U(ee + cmd(a, o), b ∘ P(o|ee,·))``
    where ``r`` is the SAPOMDP's reward of the continuous step and ``U`` the grid's arrival
    value interpolated at the successor; where ``(a, o)`` grasps the object within reach of
    ``ee``, the term is that grasp's reward (``±R``) and nothing follows.
    """

    model: SharedAutonomyPOMDP
    grid: WorkspaceGrid
    values: MOMDPValueFunction
    solve_s: float  #: discretisation + solve, s

    def q_values(self, ee: FloatArray, goal_probs: FloatArray) -> FloatArray:
        """``Q`` of every action at end-effector position ``ee`` (3,) m, shape (A,)."""
        m = self.model
        ee = np.asarray(ee, dtype=np.float64)
        cmd = commands(m)  # (A, O, 3)
        after = np.clip(ee + cmd, m.environment.workspace_low, m.environment.workspace_high)
        obs = operator_input_probs(m, ee[None])[0]  # (N, O)
        weights = goal_probs[:, None] * obs  # (N, O): b(g) P(o | ee, g)
        step = progress_rewards(m, ee[None], after.reshape(1, -1, 3))[0]  # (A·O, N)
        idx, wts = self.grid.interpolate(after.reshape(-1, 3))
        target = m.reached(ee)
        grasps = grasp_happens(m) if target is not None else np.zeros((m.n_actions, 1), bool)
        n_a, n_o = m.n_actions, m.n_observations
        q = np.zeros(n_a)
        for o in range(n_o):
            u = self.values.arrival_values(weights[:, o])  # (C,)
            for a in range(n_a):
                i = a * n_o + o
                if target is not None and grasps[a, o]:
                    q[a] += weights[:, o] @ grasp_arrival(m)[target]
                else:
                    q[a] += weights[:, o] @ step[i] + wts[i] @ u[idx[i]]
        return q

    def action(self, belief: GoalBeliefLike) -> int:
        return self.action_info(belief)[0]

    def action_info(self, belief: GoalBeliefLike) -> tuple[int, dict[str, Any]]:
        start = time.perf_counter()
        goals: CategoricalBelief = belief.goals
        q = self.q_values(belief.ee, goals.probs)
        action = int(np.argmax(q))
        cell = int(self.grid.snap(np.asarray(belief.ee, float)[None])[0])
        info: dict[str, Any] = {
            "q_values": q.tolist(),
            "value": float(q[action]),
            "cell_value": self.values.value(cell, goals.probs),
            "solve_s": self.solve_s,
            "grid_cells": self.grid.n_cells,
            "grid_shape": list(self.grid.shape),
            "belief_points": len(self.values.beliefs),
            "iterations": self.values.iterations,
            "residual": self.values.residual,
            "planning_s": time.perf_counter() - start,
        }
        return action, info
