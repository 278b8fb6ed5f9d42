"""The compiled kernels' random stream: an MT19937 whose state is an array the kernel holds.

The stream is NumPy's legacy generator exactly: :func:`stream_state` takes the state of
``np.random.RandomState(seed)``, and :func:`uniform` returns the doubles
``RandomState(seed).random_sample()`` returns, in order (53 bits from two 32-bit words), so the
Python reference's :class:`~sapomdp.solvers.random_stream.UniformStream` reproduces it draw for
draw.

Why not numba's own ``np.random.random()``, which is the same MT19937: numba keeps its state in
thread-local storage and fetches it through a call into its helper library on every draw, so the
state's index and words go through memory each time and nothing is kept in registers. Measured
on this machine (#26, a loop of 10⁷ draws): ≈ 10–18 ns per double with ``np.random.random()``,
≈ 4 ns with this array passed to an inlined :func:`uniform`; a Tiger rollout step (≈ 2.7
doubles) 47–56 ns against 23–33 ns.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

#: 32-bit words of MT19937's key
KEY_WORDS = 624
#: words of a stream state: the key, then the position of the next word in it
STATE_WORDS = KEY_WORDS + 1
_SHIFT = 397
_UPPER, _LOWER, _MATRIX = np.uint32(0x80000000), np.uint32(0x7FFFFFFF), np.uint32(0x9908B0DF)


def stream_state(seed: int) -> NDArray[np.uint32]:
    """The state (:data:`STATE_WORDS` uint32) of ``np.random.RandomState(seed)``: its key,
    then its position (``KEY_WORDS`` after seeding: the first draw regenerates the key)."""
    _, key, position, _, _ = np.random.RandomState(seed).get_state(legacy=True)
    state = np.empty(STATE_WORDS, np.uint32)
    state[:KEY_WORDS] = key
    state[KEY_WORDS] = position
    return state


@njit(cache=True, error_model="numpy", inline="always")
def _mix(upper: np.uint32, lower: np.uint32, far: np.uint32) -> np.uint32:
    y = (upper & _UPPER) | (lower & _LOWER)
    return far ^ (y >> np.uint32(1)) ^ ((np.uint32(0) - (y & np.uint32(1))) & _MATRIX)


@njit(cache=True, error_model="numpy")
def _regenerate(state: NDArray[np.uint32]) -> None:
    """The next 624 words of the key (MT19937's twist), in place; the position back to 0."""
    n, m = KEY_WORDS, _SHIFT
    for i in range(n - m):
        state[i] = _mix(state[i], state[i + 1], state[i + m])
    for i in range(n - m, n - 1):
        state[i] = _mix(state[i], state[i + 1], state[i + m - n])
    state[n - 1] = _mix(state[n - 1], state[0], state[m - 1])
    state[n] = 0


@njit(cache=True, error_model="numpy", inline="always")
def _word(state: NDArray[np.uint32]) -> np.uint32:
    """The next tempered 32-bit output."""
    if state[KEY_WORDS] >= KEY_WORDS:
        _regenerate(state)
    i = state[KEY_WORDS]
    state[KEY_WORDS] = i + np.uint32(1)
    y = state[i]
    y ^= y >> np.uint32(11)
    y ^= (y << np.uint32(7)) & np.uint32(0x9D2C5680)
    y ^= (y << np.uint32(15)) & np.uint32(0xEFC60000)
    return y ^ (y >> np.uint32(18))


@njit(cache=True, error_model="numpy", inline="always")
def uniform(state: NDArray[np.uint32]) -> float:
    """The next double in [0, 1) of the stream ``state`` (advanced in place), as NumPy's
    ``random_sample``: ``(a·2²⁶ + b) / 2⁵³`` from two words' top 27 and 26 bits."""
    a = int(_word(state) >> np.uint32(5))
    b = int(_word(state) >> np.uint32(6))
    return (a * 67108864.0 + b) / 9007199254740992.0
