"""The registration of a model's compiled dynamics, and the calls the kernels make to them.

A kernel (:func:`sapomdp.solvers.pomcp_numba.search_tree`) calls :func:`model_step`,
:func:`model_rollout_action`, :func:`model_is_terminal` and :func:`model_hidden_terminal`; numba
resolves each call by the type of ``data``, to the ``@njit`` functions that
:func:`register_dynamics` registered for that ``NamedTuple`` class, so the kernel is specialised
per model like a multiple-dispatch method.

:func:`dynamics_fingerprint` is the digest of the files that hold a model's registered
functions (and of this file): the solvers put it into their cached entry point's key, so that
editing a model's dynamics recompiles its entry (numba itself checks only the entry's own file).
"""

from __future__ import annotations

import hashlib
import inspect
import marshal
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit, types
from numba.extending import overload
from numpy.typing import NDArray

from sapomdp.compiled import mt19937

#: data class -> :func:`dynamics_fingerprint` of its registered functions
_FINGERPRINTS: dict[type, str] = {}


def model_step(
    data: Any,
    x: NDArray[np.float64],
    hidden: int,
    action: int,
    x_out: NDArray[np.float64],
    scratch: NDArray[np.float64],
    rng: NDArray[np.uint32],
) -> tuple[int, int, float, bool]:
    """The model's generative step, resolved in compiled code by the type of ``data``
    (:func:`register_dynamics`): writes the next known state into ``x_out`` and returns
    ``(next hidden, observation, reward, terminal)``. Its random draws are
    :func:`~sapomdp.compiled.mt19937.uniform` of ``rng``, the search's stream."""
    raise TypeError(f"no compiled dynamics registered for {type(data).__name__}")


def model_rollout_action(
    data: Any, x: NDArray[np.float64], hidden: int, rng: NDArray[np.uint32]
) -> int:
    """The model's rollout action in state ``(x, hidden)``, drawing (if it draws) from
    ``rng`` (:func:`register_dynamics`)."""
    raise TypeError(f"no compiled dynamics registered for {type(data).__name__}")


def model_is_terminal(data: Any, x: NDArray[np.float64]) -> bool:
    """Whether a root with known part ``x`` is terminal (:func:`register_dynamics`)."""
    raise TypeError(f"no compiled dynamics registered for {type(data).__name__}")


def model_hidden_terminal(data: Any, hidden: int) -> bool:
    """Whether a root state drawn with hidden index ``hidden`` is terminal (its simulation is
    skipped, as the Python reference skips terminal samples); :func:`register_dynamics`."""
    raise TypeError(f"no compiled dynamics registered for {type(data).__name__}")


@njit(cache=True, error_model="numpy")
def _never_terminal(data: Any, hidden: int) -> bool:
    return False


def register_dynamics(
    data_class: type,
    step: Any,
    rollout_action: Any,
    is_terminal: Any,
    hidden_terminal: Any = _never_terminal,
) -> None:
    """Make :func:`model_step`, :func:`model_rollout_action`, :func:`model_is_terminal` and
    :func:`model_hidden_terminal` call these ``@njit`` functions when ``data`` is a
    ``data_class`` (a ``NamedTuple`` of arrays, one class per model: numba types a named tuple
    by its class). ``hidden_terminal`` defaults to "no hidden index is terminal" (models whose
    terminal states show in the known part ``x``).

    The step's stub is inlined into the kernel (numba IR inlining); a step declared
    ``inline="always"`` is inlined with it, so its arrays are not passed to a call field by
    field (a call to a cached step costs 2–3× Tiger's and RockSample's steps, #26). numba's
    inliner reports pedantic ``NumbaIRAssumptionWarning`` for such bodies; the kernel's call
    silences that category (:func:`sapomdp.solvers.pomcp_numba.search`)."""
    _FINGERPRINTS[data_class] = _digest((step, rollout_action, is_terminal, hidden_terminal))

    def matches(data: Any) -> bool:
        return (
            isinstance(data, types.BaseNamedTuple)
            and getattr(data, "instance_class", None) is data_class
        )

    # the implementations repeat the typing functions' parameters exactly (numba compares
    # them, annotations included)
    @overload(model_step, jit_options={"error_model": "numpy"}, inline="always")
    def _step(
        data: Any, x: Any, hidden: Any, action: Any, x_out: Any, scratch: Any, rng: Any
    ) -> Any:
        def impl(
            data: Any, x: Any, hidden: Any, action: Any, x_out: Any, scratch: Any, rng: Any
        ) -> Any:
            return step(data, x, hidden, action, x_out, scratch, rng)

        return impl if matches(data) else None

    @overload(model_rollout_action, jit_options={"error_model": "numpy"}, inline="always")
    def _rollout_action(data: Any, x: Any, hidden: Any, rng: Any) -> Any:
        def impl(data: Any, x: Any, hidden: Any, rng: Any) -> Any:
            return rollout_action(data, x, hidden, rng)

        return impl if matches(data) else None

    @overload(model_is_terminal, jit_options={"error_model": "numpy"})
    def _is_terminal(data: Any, x: Any) -> Any:
        def impl(data: Any, x: Any) -> Any:
            return is_terminal(data, x)

        return impl if matches(data) else None

    @overload(model_hidden_terminal, jit_options={"error_model": "numpy"})
    def _hidden_terminal(data: Any, hidden: Any) -> Any:
        def impl(data: Any, hidden: Any) -> Any:
            return hidden_terminal(data, hidden)

        return impl if matches(data) else None


def dynamics_fingerprint(data_class: type) -> str:
    """The SHA-256 (hex) of the source files holding ``data_class``'s registered functions, of
    this module and of the random stream's (:mod:`~sapomdp.compiled.mt19937`), as they were
    when they were registered (the code itself of a function with no source file).

    Raises:
        TypeError: no dynamics are registered for ``data_class``.
    """
    try:
        return _FINGERPRINTS[data_class]
    except KeyError:
        raise TypeError(
            f"no compiled dynamics registered for {data_class.__name__} "
            "(call sapomdp.compiled.dynamics.register_dynamics)"
        ) from None


def _digest(functions: tuple[Any, ...]) -> str:
    """SHA-256 over this file, :mod:`~sapomdp.compiled.mt19937` and each function's source
    file, in path order; a function with no source file (defined in a notebook or
    ``python -c``) adds its marshalled code object (whose bytes may differ between processes:
    then a recompile, never a stale entry)."""
    digest = hashlib.sha256()
    files = {Path(__file__), Path(mt19937.__file__)}  # the contract and its random stream
    for function in functions:
        path = Path(inspect.getfile(function.py_func))
        if path.is_file():
            files.add(path)
        else:
            digest.update(marshal.dumps(function.py_func.__code__))
    for path in sorted(files):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()
