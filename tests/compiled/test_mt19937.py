"""The kernels' explicit random stream (:mod:`sapomdp.compiled.mt19937`) is NumPy's legacy
MT19937 draw for draw, across key regenerations and across calls that continue one state."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit
from numpy.typing import NDArray

from sapomdp.compiled.mt19937 import KEY_WORDS, STATE_WORDS, stream_state, uniform


@njit(cache=True)
def _draws(state: NDArray[np.uint32], n: int) -> NDArray[np.float64]:
    out = np.empty(n)
    for i in range(n):
        out[i] = uniform(state)
    return out


@pytest.mark.parametrize("seed", [0, 1, 12345, 2**32 - 1])
def test_the_stream_is_numpys_random_sample(seed: int) -> None:
    state = stream_state(seed)
    assert state.shape == (STATE_WORDS,) and state.dtype == np.uint32
    assert state[KEY_WORDS] == KEY_WORDS  # seeded: the first draw regenerates the key
    reference = np.random.RandomState(seed).random_sample(3 * KEY_WORDS + 7)
    first = _draws(state, KEY_WORDS + 5)  # two words a double: past one regeneration
    rest = _draws(state, len(reference) - len(first))  # the same state, continued
    np.testing.assert_array_equal(np.concatenate([first, rest]), reference)
