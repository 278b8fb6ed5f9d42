"""The compiled-model contract (:mod:`sapomdp.compiled`) and the one POMCP entry point the
solvers make from it (:func:`sapomdp.solvers.pomcp_numba.search_entry`).

No search is compiled here (numba compiles lazily); the kernel's results on every model are
checked against the Python reference in ``tests/solvers/test_pomcp_fast.py``.
"""

from __future__ import annotations

import hashlib
import importlib.util
from pathlib import Path
from types import ModuleType
from typing import NamedTuple

import numpy as np
import pytest

from sapomdp.compiled import dynamics, mt19937
from sapomdp.compiled.dynamics import dynamics_fingerprint
from sapomdp.compiled.model import CompiledModel
from sapomdp.problems.rocksample_compiled import RockSampleData
from sapomdp.problems.tiger_compiled import TigerData
from sapomdp.solvers.pomcp_numba import ArrayTree, search, search_entry

_DYNAMICS = """
from typing import NamedTuple

import numpy as np
from numba import njit

from sapomdp.compiled.dynamics import register_dynamics
from sapomdp.compiled.mt19937 import uniform


class CoinData(NamedTuple):
    params: np.ndarray


@njit
def step(data, x, hidden, action, x_out, scratch, rng):
    return hidden, int(uniform(rng) < {p}), 0.0, False


@njit
def rollout_action(data, x, hidden, rng):
    return 0


@njit
def is_terminal(data, x):
    return False


register_dynamics(CoinData, step, rollout_action, is_terminal)
"""


def _load(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_fingerprint_follows_the_files_of_the_registered_dynamics(tmp_path: Path) -> None:
    path = tmp_path / "coin_dynamics.py"
    path.write_text(_DYNAMICS.format(p=0.5))
    first = dynamics_fingerprint(_load(path, "coin_a").CoinData)
    assert dynamics_fingerprint(_load(path, "coin_b").CoinData) == first  # same source
    path.write_text(_DYNAMICS.format(p=0.25))  # the dynamics edited
    assert dynamics_fingerprint(_load(path, "coin_c").CoinData) != first

    contract, stream = Path(dynamics.__file__), Path(mt19937.__file__)
    expected = hashlib.sha256()
    for file in sorted([path, contract, stream]):
        expected.update(file.name.encode())
        expected.update(file.read_bytes())
    assert dynamics_fingerprint(_load(path, "coin_d").CoinData) == expected.hexdigest()


def test_dynamics_without_a_source_file_are_fingerprinted_by_their_code() -> None:
    def load(p: float, name: str) -> type:
        namespace: dict[str, object] = {"__name__": name}
        exec(compile(_DYNAMICS.format(p=p), "<notebook>", "exec"), namespace)
        data_class = namespace["CoinData"]
        assert isinstance(data_class, type)
        return data_class

    first = dynamics_fingerprint(load(0.5, "coin_e"))
    assert dynamics_fingerprint(load(0.5, "coin_f")) == first
    assert dynamics_fingerprint(load(0.25, "coin_g")) != first


class _Unregistered(NamedTuple):
    params: np.ndarray


def test_a_model_without_registered_dynamics_is_named() -> None:
    with pytest.raises(TypeError, match="no compiled dynamics registered for _Unregistered"):
        search_entry(_Unregistered)
    model = CompiledModel("opaque", 0.9, 2, 2, _Unregistered(np.zeros(1)), state_size=0)
    with pytest.raises(TypeError, match="_Unregistered"):
        search(
            model, ArrayTree(2, 2, 8), 0, np.ones(1), np.zeros(0), max_simulations=1,
            max_time_s=None, max_depth=1, exploration_constant=1.0, greedy_rollout=False,
        )  # fmt: skip


def test_each_model_has_one_entry_keyed_by_its_dynamics() -> None:
    tiger, rocks = search_entry(TigerData), search_entry(RockSampleData)
    assert search_entry(TigerData) is tiger  # made once per data class
    # numba names a cache index after the function's qualname: one index per model
    assert tiger.py_func.__qualname__ == "search_tree.sapomdp.problems.tiger_compiled.TigerData"
    assert rocks.py_func.__qualname__ != tiger.py_func.__qualname__
    # numba hashes a cached closure's variables into the key: the dynamics' fingerprint
    cells = [cell.cell_contents for cell in tiger.py_func.__closure__]
    assert cells == [dynamics_fingerprint(TigerData)]
    assert tiger.stats.cache_path is not None  # cached on disk (None: not cached)
