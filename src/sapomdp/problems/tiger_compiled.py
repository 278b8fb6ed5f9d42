"""Tiger's generative step compiled for the numba POMCP kernel (:class:`~.tiger.Tiger`'s
``step``, draw for draw: one uniform to listen, two to reset after opening a door).

``data`` is a :class:`TigerData`; the known state part ``x`` is unused.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sapomdp.compiled.dynamics import register_dynamics
from sapomdp.compiled.model import CompiledModel
from sapomdp.compiled.mt19937 import uniform

_ACCURACY, _LISTEN_REWARD, _TIGER_REWARD, _TREASURE_REWARD = 0, 1, 2, 3


class TigerData(NamedTuple):
    """``params = [listen_accuracy, listen_reward, tiger_reward, treasure_reward]``."""

    params: NDArray[np.float64]


@njit(cache=True, error_model="numpy", inline="always")
def _step(
    data: Any,
    x: NDArray[np.float64],
    hidden: int,
    action: int,
    x_out: NDArray[np.float64],
    scratch: NDArray[np.float64],
    rng: NDArray[np.uint32],
) -> tuple[int, int, float, bool]:
    params = data.params
    if action == 0:
        correct = uniform(rng) < params[_ACCURACY]
        return hidden, hidden if correct else 1 - hidden, params[_LISTEN_REWARD], False
    opened_tiger = (action == 1) == (hidden == 0)
    reward = params[_TIGER_REWARD] if opened_tiger else params[_TREASURE_REWARD]
    nxt = int(uniform(rng) * 2)
    obs = int(uniform(rng) * 2)
    return nxt, obs, reward, False


@njit(cache=True, error_model="numpy")
def _rollout_action(data: Any, x: NDArray[np.float64], hidden: int, rng: NDArray[np.uint32]) -> int:
    return 0  # never used: Tiger has no rollout policy


@njit(cache=True, error_model="numpy")
def _is_terminal(data: Any, x: NDArray[np.float64]) -> bool:
    return False


register_dynamics(TigerData, _step, _rollout_action, _is_terminal)


def tiger_compiled_model(
    listen_accuracy: float = 0.85,
    listen_reward: float = -1.0,
    tiger_reward: float = -100.0,
    treasure_reward: float = 10.0,
    discount: float = 0.95,
) -> CompiledModel:
    """Tiger with these parameters (actions listen, open-left, open-right; observations
    tiger-left, tiger-right)."""
    params = np.array([listen_accuracy, listen_reward, tiger_reward, treasure_reward])
    return CompiledModel("tiger", float(discount), 3, 2, TigerData(params), state_size=0)
