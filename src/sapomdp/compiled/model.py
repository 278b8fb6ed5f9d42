"""A model's dynamics in compiled form, as the compiled kernels see it (NumPy only).

A compiled state is a known real vector ``x`` (for the SAPOMDP the end-effector position, m;
unused by Tiger) and a hidden index (goal, tiger side) drawn from the exact root belief.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
#: A model parameter array: float64, or int64 for indices and row pointers (int32 for compact
#: index records, e.g. the tabular models' state-major rows).
ParamArray = NDArray[np.float64] | NDArray[np.int64] | NDArray[np.int32]


def frozen_array(a: Any, shape: tuple[int, ...] | None = None) -> ParamArray:
    """A read-only contiguous copy of ``a`` (optionally reshaped): int64 for integer arrays
    (indices, row pointers), else float64."""
    out: ParamArray
    if np.issubdtype(np.asarray(a).dtype, np.integer):
        out = np.ascontiguousarray(a, dtype=np.int64).copy()
    else:
        out = np.ascontiguousarray(a, dtype=np.float64).copy()
    if shape is not None:
        out = out.reshape(shape)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class CompiledModel:
    """A model as the compiled kernels see it.

    Attributes:
        name: shown in messages.
        discount: γ in (0, 1].
        n_actions, n_observations: sizes of the integer action and observation sets.
        data: the model's ``NamedTuple`` of arrays (parameters, geometry; made read-only
            here), the type its compiled dynamics are registered for
            (:func:`~sapomdp.compiled.dynamics.register_dynamics`).
        state_size: length of the known real part ``x`` of a state (3 for a position).
        scratch_size: floats of scratch memory the step uses.
        has_rollout_policy: the model's compiled rollout action is meaningful (the greedy
            rollout may be used).
    """

    name: str
    discount: float
    n_actions: int
    n_observations: int
    data: tuple[ParamArray, ...]
    state_size: int = 3
    scratch_size: int = 1
    has_rollout_policy: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "data", type(self.data)(*(frozen_array(a) for a in self.data)))
        if not 0 < self.discount <= 1:
            raise ValueError(f"discount must be in (0, 1], got {self.discount}")
        if self.n_actions < 1 or self.n_observations < 1:
            raise ValueError(
                f"need at least one action and one observation, got {self.n_actions} and "
                f"{self.n_observations}"
            )


@runtime_checkable
class HasCompiledModel(Protocol):
    """A model that can describe itself as a :class:`CompiledModel`."""

    def compiled_model(self) -> CompiledModel: ...
