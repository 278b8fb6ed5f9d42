"""Tag (Pineau, Gordon & Thrun 2003), as a :class:`~sapomdp.core.sparse.SparseTabularPOMDP`.

A robot chases an opponent on 29 cells: two full rows of 10 (``y = 0, 1``) and a 3 × 3 block on
top at ``x = 5, 6, 7`` (``y = 2, 3, 4``). Cell ``c`` is ``y·10 + x`` for ``y ≤ 1`` and
``20 + 3·(y − 2) + (x − 5)`` above. Conventions followed (those of APPL's ``TagAvoid.pomdp``,
checked entry by entry against it, except where noted):

- States ``robot·30 + opponent``: opponent ``0 … 28`` is its cell, ``29`` means tagged;
  870 states. The robot's position is always known; the start is uniform over the 29 × 29
  (robot, opponent) pairs.
- Actions ``north`` (y+1), ``south``, ``east`` (x+1), ``west``, ``tag``. A move into a wall leaves
  the robot in place. Each move costs −1; ``tag`` gives +10 in the opponent's cell (and the
  state becomes tagged), else −10 and nothing moves.
- On a move the opponent runs away from the robot's position *before* the move: with
  probability 0.4 along each axis, to the side away from the robot (split 0.2 / 0.2 when they
  share that coordinate), staying put with the remaining 0.2; a blocked move means it stays.
- Observations: ``o0 … o28`` (the robot's cell) or ``seen`` when the opponent is in the robot's
  cell after a move; 30 in all, deterministic (``tag`` always observes the robot's cell).
- The transitions equal APPL's file except for 4 of the 841 (robot, opponent) pairs — (19, 19),
  (25, 23), (27, 24), (27, 27) — where that file departs from its own rule (e.g. moving the
  opponent toward the robot); the rule above is applied there.
- Tagged states are absorbing with zero reward and terminal (APPL charges −1 per move there;
  the optimal value is the same, since ``tag`` there is free).
- γ = 0.95.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from sapomdp.core.sparse import SparseTabularPOMDP

N_CELLS = 29
TAGGED = N_CELLS  # the opponent index meaning "tagged"
N_STATES = N_CELLS * (N_CELLS + 1)
ACTIONS = ("north", "south", "east", "west", "tag")
NORTH, SOUTH, EAST, WEST, TAG = range(5)
SEEN = N_CELLS  # the observation "opponent in the robot's cell"
MOVE_COST, TAG_REWARD, TAG_PENALTY = -1.0, 10.0, -10.0
#: (dx, dy) of north, south, east, west.
STEPS = ((0, 1), (0, -1), (1, 0), (-1, 0))


def cell_xy(cell: int) -> tuple[int, int]:
    """Grid coordinates ``(x, y)`` of a cell index."""
    if cell < 20:
        return cell % 10, cell // 10
    return 5 + (cell - 20) % 3, 2 + (cell - 20) // 3


def xy_cell(x: int, y: int) -> int | None:
    """The cell at ``(x, y)``, or ``None`` off the map."""
    if 0 <= x < 10 and 0 <= y <= 1:
        return y * 10 + x
    if 5 <= x <= 7 and 2 <= y <= 4:
        return 20 + 3 * (y - 2) + (x - 5)
    return None


def move(cell: int, direction: int) -> int:
    """The cell reached from ``cell`` in ``direction`` (0–3), or ``cell`` if it is blocked."""
    x, y = cell_xy(cell)
    dx, dy = STEPS[direction]
    target = xy_cell(x + dx, y + dy)
    return cell if target is None else target


def opponent_moves(robot: int, opponent: int) -> dict[int, float]:
    """Where the opponent goes, with probabilities, when the robot stands at ``robot``."""
    (rx, ry), (ox, oy) = cell_xy(robot), cell_xy(opponent)
    out = {opponent: 0.2}
    for d_pos, d_neg, sign in ((EAST, WEST, ox - rx), (NORTH, SOUTH, oy - ry)):
        dirs = [d_pos] if sign > 0 else [d_neg] if sign < 0 else [d_pos, d_neg]
        for d in dirs:
            to = move(opponent, d)
            out[to] = out.get(to, 0.0) + 0.4 / len(dirs)
    return out


def tag(discount: float = 0.95) -> SparseTabularPOMDP:
    """The Tag problem (870 states, 5 actions, 30 observations)."""
    rows: list[list[int]] = [[] for _ in ACTIONS]
    cols: list[list[int]] = [[] for _ in ACTIONS]
    vals: list[list[float]] = [[] for _ in ACTIONS]
    reward = np.zeros((len(ACTIONS), N_STATES))
    terminal = np.zeros(N_STATES, dtype=bool)

    def add(a: int, s: int, s2: int, p: float) -> None:
        rows[a].append(s)
        cols[a].append(s2)
        vals[a].append(p)

    for robot in range(N_CELLS):
        for opp in range(N_CELLS + 1):
            s = robot * 30 + opp
            if opp == TAGGED:
                terminal[s] = True
                for a in range(len(ACTIONS)):
                    add(a, s, s, 1.0)
                continue
            for a in range(4):
                reward[a, s] = MOVE_COST
                r2 = move(robot, a)
                for o2, p in opponent_moves(robot, opp).items():
                    add(a, s, r2 * 30 + o2, p)
            caught = opp == robot
            add(TAG, s, robot * 30 + TAGGED if caught else s, 1.0)
            reward[TAG, s] = TAG_REWARD if caught else TAG_PENALTY
    states = np.arange(N_STATES)
    robot_of, opp_of = states // 30, states % 30

    def observations(seen: bool) -> sp.csr_matrix:
        obs = np.where(seen & (opp_of == robot_of), SEEN, robot_of)
        return sp.csr_matrix((np.ones(N_STATES), (states, obs)), shape=(N_STATES, N_CELLS + 1))

    start = np.where(opp_of != TAGGED, 1.0 / N_CELLS**2, 0.0)
    return SparseTabularPOMDP.from_matrices(
        [
            sp.csr_matrix((v, (r, c)), shape=(N_STATES, N_STATES))
            for r, c, v in zip(rows, cols, vals, strict=True)
        ],
        [observations(True)] * 4 + [observations(False)],
        reward,
        discount,
        start,
        terminal=terminal,
        action_labels=ACTIONS,
        observation_labels=[*(f"o{c}" for c in range(N_CELLS)), "seen"],
    )
