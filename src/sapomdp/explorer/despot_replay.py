"""DESPOT's search tree behind one decision of an episode on a tabular ``.pomdp`` model.

The episode is the one ``sapomdp evaluate FILE --policy despot --seed S`` runs first: the true
start state and every transition and observation drawn from ``default_rng([S, 0])``, exact
belief updates, and a planner whose own generator is seeded by ``S``. DESPOT is bounded by a
number of trials here (not by the clock), so the same seed always reaches the same decision
with the same belief and builds the same tree. Decision ``T`` is the search before step ``T``
(0: the first, at the model's initial belief); it chose step ``T``'s action.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.simulate import HistoryRecorder, Updater
from sapomdp.core.sparse import SparseTabularPOMDP, SparseUpdater, TabularModel
from sapomdp.core.tabular import DiscreteUpdater
from sapomdp.errors import UserError
from sapomdp.problems.cassandra import read_pomdp
from sapomdp.solvers.despot import DESPOTPlanner, DESPOTSolver, DESPOTTreeView
from sapomdp.solvers.tree_export import ExportLimits, despot_tree_json


class _Captured(Exception):
    """Ends the episode at the decision (raised out of the policy's call)."""

    def __init__(self, view: DESPOTTreeView, info: dict[str, Any], action: int) -> None:
        super().__init__("decision captured")
        self.view, self.info, self.action = view, info, action


class _CapturingPolicy:
    """The DESPOT planner, unchanged, stopping the episode after decision ``target``."""

    def __init__(self, inner: DESPOTPlanner, target: int) -> None:
        self.inner = inner
        self.target = target
        self.decisions = 0

    def action(self, belief: CategoricalBelief) -> int:
        return self.action_info(belief)[0]

    def action_info(self, belief: CategoricalBelief) -> tuple[int, dict[str, Any]]:
        action, info = self.inner.action_info(belief)
        if self.decisions == self.target:
            raise _Captured(self.inner.last_tree(), info, action)
        self.decisions += 1
        return action, info


def read_model(path: Path) -> TabularModel:
    """The ``.pomdp`` model as ``sapomdp evaluate`` runs it: absorbing zero-reward states end
    an episode (the format cannot mark terminal states).

    Raises:
        UserError: the file cannot be read or parsed.
    """
    model = read_pomdp(path)
    return dataclasses.replace(model, terminal=model.terminal | model.absorbing_states())


def despot_decision_tree(
    model_path: Path,
    step: int,
    solver: DESPOTSolver,
    limits: ExportLimits,
    max_steps: int = 200,
) -> dict[str, Any]:
    """The tree of DESPOT's decision ``step`` (module docstring) as JSON
    (:func:`~sapomdp.solvers.tree_export.despot_tree_json`), with ``model``, ``seed``,
    ``step``, ``trials`` (of that search) and the ``chosen`` action added.

    Raises:
        UserError: the model cannot be read, ``solver`` has a time budget, or the episode
            ends before decision ``step``.
    """
    if solver.max_time_s is not None:
        raise UserError("a DESPOT tree replays only a search bounded by trials, not by time")
    model = read_model(model_path)
    planner = solver.solve(model)
    updater: Updater[CategoricalBelief] = (
        SparseUpdater(model) if isinstance(model, SparseTabularPOMDP) else DiscreteUpdater(model)
    )
    policy = _CapturingPolicy(planner, step)
    rng = np.random.default_rng([solver.seed, 0])
    try:
        history = HistoryRecorder(max_steps).simulate(
            model, policy, updater, model.initial_belief(), rng
        )
    except _Captured as done:
        tree = despot_tree_json(done.view, model, limits=limits)
        chosen = str(model.action_labels[done.action])
        extra = {"trials": int(done.info["trials"]), "chosen": chosen}
        return {"model": str(model_path), "seed": solver.seed, "step": step, **extra, **tree}
    raise UserError(
        f"--step {step}: the episode (seed {solver.seed}) ended after {len(history)} "
        f"decision(s); choose 0..{len(history) - 1}"
    )
