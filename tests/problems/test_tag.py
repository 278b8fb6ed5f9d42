from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sapomdp.core.sparse import SparseUpdater
from sapomdp.problems.cassandra import read_pomdp
from sapomdp.problems.rocksample import rocksample
from sapomdp.problems.tag import (
    N_CELLS,
    SEEN,
    TAG,
    cell_xy,
    move,
    opponent_moves,
    tag,
    xy_cell,
)

EXAMPLES = Path(__file__).parents[2] / "examples" / "problems"


def test_sizes_and_grid() -> None:
    m = tag()
    assert (m.n_states, m.n_actions, m.n_observations) == (870, 5, 30)
    assert all(xy_cell(*cell_xy(c)) == c for c in range(N_CELLS))
    assert move(0, 1) == 0 and move(0, 0) == 10 and move(15, 0) == 20 and move(28, 0) == 28
    assert m.discount == 0.95 and abs(m.initial.sum() - 1) < 1e-12
    assert np.count_nonzero(m.initial) == N_CELLS**2 and m.terminal.sum() == N_CELLS


def test_opponent_runs_away_with_probability_point_eight() -> None:
    for robot in range(N_CELLS):
        for opp in range(N_CELLS):
            moves = opponent_moves(robot, opp)
            assert abs(sum(moves.values()) - 1) < 1e-12 and moves[opp] >= 0.2 - 1e-12
    assert opponent_moves(3, 11) == pytest.approx({11: 0.6, 10: 0.4})  # west; north is a wall
    assert opponent_moves(3, 15) == pytest.approx({15: 0.2, 16: 0.4, 20: 0.4})


def test_rewards_and_tagging() -> None:
    m = tag()
    same, other = 7 * 30 + 7, 7 * 30 + 8
    assert m.R[TAG, same] == 10 and m.R[TAG, other] == -10 and (m.R[:4, other] == -1).all()
    rng = np.random.default_rng(0)
    step = m.step(same, TAG, rng)
    assert step.next_state == 7 * 30 + N_CELLS and step.terminal and step.observation == 7
    belief = SparseUpdater(m).update(m.initial_belief(), 0, SEEN)
    support = np.flatnonzero(belief.probs)
    assert support.size > 0 and (support // 30 == support % 30).all()


def test_example_files_are_the_generators_models() -> None:
    assert read_pomdp(EXAMPLES / "tag.pomdp").allclose(tag(), atol=1e-12)


def test_the_file_loses_the_terminal_flags_and_absorbing_states_recover_them() -> None:
    from_file, generated = read_pomdp(EXAMPLES / "tag.pomdp"), tag()
    assert not from_file.terminal.any() and generated.terminal.sum() == N_CELLS
    assert np.array_equal(from_file.absorbing_states(), generated.terminal)
    dense = rocksample(3, 1).to_tabular()
    assert np.array_equal(dense.absorbing_states(), dense.terminal) and dense.terminal.sum() == 1


@pytest.mark.slow
def test_rocksample_7_8_example_file() -> None:
    model = read_pomdp(EXAMPLES / "rocksample_7_8.pomdp")
    assert model.allclose(rocksample(7, 8).to_sparse(), atol=1e-12)
    assert model.nbytes < 2**30
