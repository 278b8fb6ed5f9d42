"""Replay a recorded run to one decision and export that decision's POMCP tree.

The episodes are deterministic (same config and seed → the same steps), so re-running the
recorded ``config.json`` — a simulated operator's run — or feeding a teleop session's
``inputs.jsonl`` back into a session reaches the recorded decision with the same belief and the
planner's generator in the same state; the search then builds the same tree. The replay checks
every step it re-runs against ``episode.jsonl`` and stops at the decision.

Decision ``T`` is the search at the end of step ``T`` (``T = 0``: the first plan, before any
step), which chose step ``T``'s ``next_action``; in a teleop session, of its episode ``E``.
The belief at each belief node comes from the reference search re-run on a copy of the
generator
(:func:`~sapomdp.solvers.tree_export.pomcp_particle_beliefs`); its tree must equal the
planner's own, which is checked.
"""

from __future__ import annotations

import copy
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.assembly import build, make_arm
from sapomdp.autonomy.arbitration import ArbitrationMode
from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.episode import run_episode
from sapomdp.autonomy.model import SAState, SharedAutonomyPOMDP
from sapomdp.autonomy.planners import PolicyFactory, make_policy
from sapomdp.autonomy.run_directory import StepRecord, read_step_lines
from sapomdp.config import PlannerKind, SAConfig, read_run_config
from sapomdp.core.policy import Policy
from sapomdp.errors import UserError
from sapomdp.solvers.pomcp import FastPOMCPPlanner, POMCPPlanner, POMCPSolver, TreeView
from sapomdp.solvers.tree_export import ExportLimits, pomcp_particle_beliefs, pomcp_tree_json


@dataclass(frozen=True)
class CapturedDecision:
    """What the planner had and made at the decision: the root belief, its generator before
    the search (a copy), the tree it built and its info."""

    belief: GoalBelief
    rng_before: np.random.Generator
    tree: TreeView
    info: dict[str, Any]
    solver: POMCPSolver


class _Captured(Exception):
    """Ends the replay at the decision (raised out of the loop's planning call)."""

    def __init__(self, decision: CapturedDecision) -> None:
        super().__init__("decision captured")
        self.decision = decision


class _CapturingPolicy:
    """The run's POMCP policy, unchanged, that stops the run after decision ``target``."""

    def __init__(self, inner: FastPOMCPPlanner | POMCPPlanner[Any], target: int) -> None:
        self.inner = inner
        self.target = target
        self.decisions = 0

    def action(self, belief: GoalBelief) -> int:
        return self.action_info(belief)[0]

    def action_info(self, belief: GoalBelief) -> tuple[int, dict[str, Any]]:
        rng_before = copy.deepcopy(self.inner.rng)
        action, info = self.inner.action_info(belief)
        if self.decisions == self.target:
            tree = self.inner.last_tree()
            raise _Captured(CapturedDecision(belief, rng_before, tree, info, self.inner.solver))
        self.decisions += 1
        return action, info


def _check_replayable(config: SAConfig) -> None:
    if config.planner.kind is not PlannerKind.POMCP:
        raise UserError(
            f"planner.kind = {config.planner.kind.value!r} builds no search tree; "
            "tree export needs 'pomcp'"
        )
    if config.planner.budget_seconds > 0:
        raise UserError(
            f"planner.budget_seconds = {config.planner.budget_seconds}: a time budget makes the "
            "search depend on the clock, so the recorded tree cannot be rebuilt; only runs with "
            "budget_seconds = 0 replay"
        )


def _recorded_steps(run_dir: Path) -> list[dict[str, Any]]:
    return [line for _, line in read_step_lines(run_dir)]


def _decisions(lines: list[dict[str, Any]]) -> list[tuple[int, int]]:
    """``(episode, step)`` of every decision, in the order the planner made them: the first
    plan of each episode (step 0), then one after every step but the one that decides a grasp
    and the grasp motion's."""
    out = [(1, 0)]
    episode = 1
    for line in lines:
        number = int(line.get("episode", 1))
        while episode < number:  # a reset: the next episode's first plan
            episode += 1
            out.append((episode, 0))
        if line.get("grasp") is None:
            out.append((episode, int(line["t"])))
    return out


def replay_decision(
    run_dir: Path, step: int, episode: int = 1
) -> tuple[CapturedDecision, SAConfig]:
    """Re-run ``run_dir`` up to decision ``step`` (of teleop episode ``episode``) and capture it.

    Raises:
        UserError: not a POMCP run, not a decision of the run, or the replay differs from
            ``episode.jsonl`` (named step).
    """
    config = read_run_config(run_dir)
    _check_replayable(config)
    lines = _recorded_steps(run_dir)
    teleop = any("episode" in line for line in lines)
    decisions = _decisions(lines)
    if (episode, step) not in decisions:
        mine = [t for e, t in decisions if e == episode]
        if not mine:
            episodes = sorted({e for e, _ in decisions})
            raise UserError(f"--episode {episode} is not one of {episodes} in {run_dir}")
        raise UserError(
            f"--step {step} is not a decision of this run: choose 0..{max(mine)} (a plan "
            "follows every step before the grasp)"
        )
    target = decisions.index((episode, step))
    recorded = {(int(line.get("episode", 1)), int(line["t"])): line for line in lines}
    captured: list[_CapturingPolicy] = []

    def factory(
        cfg: SAConfig, model: SharedAutonomyPOMDP, seed: int
    ) -> tuple[Policy[Any], ArbitrationMode]:
        policy, mode = make_policy(cfg, model, seed)
        if not isinstance(policy, FastPOMCPPlanner | POMCPPlanner):
            raise TypeError(f"planner.kind = pomcp built a {type(policy).__name__}")
        wrapper = _CapturingPolicy(policy, target)
        captured.append(wrapper)
        return wrapper, mode

    def check(record: StepRecord, number: int) -> None:
        line = recorded.get((number, record.t))
        if line is None or not _replays(record, line):
            raise UserError(
                f"the replay differs from {run_dir}/episode.jsonl at step {record.t}: the run "
                "was not made by this version from its config.json"
                + (" and inputs.jsonl" if teleop else "")
            )

    try:
        if teleop:
            _replay_session(run_dir, config, factory, check)
        else:
            with build(config, policy_factory=factory) as run:
                run_episode(run, None, on_progress=lambda record: check(record, 1))
    except _Captured as done:
        return done.decision, config
    raise UserError(f"the replay ended before decision {step}")


def _replay_session(
    run_dir: Path,
    config: SAConfig,
    factory: PolicyFactory,
    check: Callable[[StepRecord, int], None],
) -> None:
    """Feed the session's ``inputs.jsonl`` to a new session (written to a scratch directory)."""
    from sapomdp.teleop.input_trace import INPUTS_FILE, read_trace
    from sapomdp.teleop.session import TeleopSession

    trace = read_trace(run_dir / INPUTS_FILE)
    arm = make_arm(config)
    with tempfile.TemporaryDirectory(prefix="sapomdp-tree-") as scratch:
        try:
            session = TeleopSession(config, arm, Path(scratch), policy_factory=factory)
            try:
                for line in trace:
                    session.apply(line.frame)
                    if line.step:
                        record = session.step()
                        if record is not None:
                            check(record, session.records[-1][0])
            finally:
                session.close()
        finally:
            arm.close()


#: Fields of a recorded line that the loop's record does not produce (the session adds them).
_LINE_ONLY = ("episode", "assistance")
#: Fields the record gained after runs were recorded: compared where the line has them.
_ADDED_LATER = ("operator_model",)


def _replays(record: StepRecord, line: dict[str, Any]) -> bool:
    """The replayed step's record is the recorded line, up to the fields above."""
    produced = {k: v for k, v in record.to_json().items() if k in line or k not in _ADDED_LATER}
    return produced == {k: v for k, v in line.items() if k not in _LINE_ONLY}


def export_decision_tree(
    run_dir: Path, step: int, limits: ExportLimits, episode: int = 1
) -> dict[str, Any]:
    """The tree of decision ``step`` (of teleop episode ``episode``) of the run in ``run_dir``
    as JSON (module docstring), with ``run``, ``episode``, ``step`` and the ``chosen`` action
    added.

    Raises:
        UserError: as :func:`replay_decision`.
        RuntimeError: the reference search built another tree than the planner's (a bug).
    """
    decision, config = replay_decision(run_dir, step, episode)
    model = SharedAutonomyPOMDP.from_config(config)
    names = tuple(config.object_names)
    view, beliefs = pomcp_particle_beliefs(
        decision.solver, model, decision.rng_before, decision.belief, _goal_of, names
    )
    own = decision.tree
    same = (
        np.array_equal(view.node_visits, own.node_visits)
        and np.array_equal(view.action_visits, own.action_visits)
        and np.array_equal(view.edges, own.edges)
        and np.allclose(view.action_values, own.action_values, rtol=1e-9, atol=1e-9)
    )
    if not same:
        raise RuntimeError("the reference search rebuilt another tree than the planner's")
    tree = pomcp_tree_json(
        own,
        model.action_names(),
        model.observation_names(),
        limits=limits,
        root_belief=decision.belief.as_dict(),
        node_beliefs=beliefs,
        simulations=int(decision.info["simulations"]),
    )
    values = np.where(own.action_visits[0] > 0, own.action_values[0], -np.inf)
    chosen = model.action_names()[int(np.argmax(values))]
    return {"run": str(run_dir), "episode": episode, "step": step, "chosen": chosen, **tree}


def _goal_of(state: SAState) -> int:
    return int(state.goal)
