"""``sapomdp evaluate FILE.pomdp --policy POLICY --runs N``: Monte Carlo evaluation of a policy
(an APPL/SARSOP XML alpha-vector file, or a built-in: ``qmdp``, ``random``) with exact belief
updates; prints the mean discounted return and its 95 % Student-t confidence interval, and the
same mean corrected for the start states drawn (their MDP values as control variate; on
RockSample the luck of the draw — how many rocks are good — moves a 20-run mean by ±2).

Alpha-vector policies run as ``--execution best-vector`` (the action of the vector best at the
belief) or ``--execution lookahead`` (one-step lookahead on the vectors, as APPL does). Sparse
models (large ``.pomdp`` files) use the sparse exact updater.

``--policy pomcp`` replans online from the exact belief with the compiled POMCP
(:mod:`sapomdp.solvers.tabular_compiled`; ``--pomcp-backend python`` runs the reference search),
rolling out the MDP-greedy action, for a simulation budget or ``--planning-time`` seconds per
decision. ``--policy despot`` plans with the compiled DESPOT (:mod:`sapomdp.solvers.despot`)."""

from __future__ import annotations

import argparse
import dataclasses
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.evaluate import ControlVariateEstimate, control_variate_estimate, evaluate
from sapomdp.core.policy import Policy
from sapomdp.core.simulate import Updater
from sapomdp.core.sparse import SparseTabularPOMDP, SparseUpdater, TabularModel
from sapomdp.core.tabular import DiscreteUpdater
from sapomdp.errors import UserError
from sapomdp.problems.cassandra import read_pomdp
from sapomdp.solvers.alpha import AlphaVectorPolicy, read_policy
from sapomdp.solvers.baseline import RandomPolicy
from sapomdp.solvers.bounds import mdp_q_values
from sapomdp.solvers.despot import DefaultPolicy, DESPOTSolver
from sapomdp.solvers.lookahead import LookaheadPolicy
from sapomdp.solvers.mdp_rollout import MDPRolloutModel
from sapomdp.solvers.planning_clock import PlanningClock
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy, SearchBackend
from sapomdp.solvers.qmdp import QMDPSolver

NAME = "evaluate"
HELP = "Evaluate a policy on a .pomdp model by simulation (mean return, 95 percent CI)."

#: POMCP's simulations per decision when only ``--planning-time`` bounds the search.
TIME_BOUNDED_SIMULATIONS = 10**9
#: Default search depths, steps: POMCP's here, DESPOT's library default.
POMCP_DEPTH, DESPOT_DEPTH = 20, 90
#: DESPOT's seconds per decision without ``--planning-time``.
DESPOT_DEFAULT_TIME_S = 1.0
#: Longest ``--planning-time``, s (an hour per decision is a typo, not a plan).
MAX_PLANNING_TIME_S = 3600.0


def _pomcp_simulations(args: argparse.Namespace) -> int:
    """POMCP's simulations per decision: ``--simulations``, else 1000, else (with a planning
    time) as many as fit."""
    if args.simulations is not None:
        return int(args.simulations)
    return 1000 if args.planning_time is None else TIME_BOUNDED_SIMULATIONS


def _despot_time_s(args: argparse.Namespace) -> float:
    return DESPOT_DEFAULT_TIME_S if args.planning_time is None else float(args.planning_time)


def _pomcp(model: TabularModel, args: argparse.Namespace) -> Policy[Any]:
    """POMCP replanning online from the evaluator's exact belief, rolling out the MDP-greedy
    action, on the compiled kernel unless ``--pomcp-backend python``."""
    solver = POMCPSolver(
        max_simulations=_pomcp_simulations(args),
        max_time_s=args.planning_time,
        max_depth=POMCP_DEPTH if args.depth is None else args.depth,
        exploration_constant=args.exploration,
        rollout=RolloutPolicy.MODEL,
        seed=args.seed,
        backend=SearchBackend(args.pomcp_backend),
    )
    return solver.solve(MDPRolloutModel.from_model(model))


def _despot(model: TabularModel, args: argparse.Namespace) -> Policy[Any]:
    """Compiled DESPOT replanning online from the evaluator's exact belief."""
    solver = DESPOTSolver(
        scenarios=args.scenarios,
        max_depth=DESPOT_DEPTH if args.depth is None else args.depth,
        max_time_s=_despot_time_s(args),
        default_policy=DefaultPolicy(args.default_policy),
        clock=PlanningClock(args.planning_clock),
        seed=args.seed,
    )
    return solver.solve(model)


#: Built-in policies by name: each builds a policy for the model from the parsed arguments.
BUILTIN_POLICIES: dict[str, Callable[[TabularModel, argparse.Namespace], Policy[Any]]] = {
    "qmdp": lambda model, args: QMDPSolver().solve(model),
    "pomcp": _pomcp,
    "despot": _despot,
    "random": lambda model, args: RandomPolicy(
        model.n_actions, np.random.default_rng([args.seed, 2**31])
    ),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", type=Path, metavar="FILE.pomdp", help="model in Cassandra format")
    parser.add_argument(
        "--policy",
        required=True,
        metavar="POLICY",
        help=f"an APPL XML policy file, or one of: {', '.join(BUILTIN_POLICIES)}",
    )
    parser.add_argument("--runs", type=int, default=1000, metavar="N", help="episodes")
    parser.add_argument("--seed", type=int, default=0, help="run i uses default_rng([seed, i])")
    parser.add_argument("--max-steps", type=int, default=200, metavar="T", help="episode length")
    parser.add_argument(
        "--execution",
        choices=("best-vector", "lookahead"),
        default="best-vector",
        help="how an alpha-vector policy (file or qmdp) acts: the best vector's action, or "
        "one-step lookahead on the vectors (APPL's way; never below the solver's lower bound)",
    )
    parser.add_argument(
        "--planning-time",
        type=float,
        default=None,
        metavar="SECONDS",
        help="pomcp/despot: wall-clock seconds per decision (pomcp default: a simulation "
        f"budget only; despot default: {DESPOT_DEFAULT_TIME_S:g})",
    )
    parser.add_argument(
        "--simulations",
        type=int,
        default=None,
        metavar="N",
        help="pomcp: simulations per decision (default 1000; unbounded with a planning time)",
    )
    parser.add_argument(
        "--depth",
        type=int,
        default=None,
        metavar="D",
        help=f"pomcp/despot: search depth, steps (default {POMCP_DEPTH} / {DESPOT_DEPTH})",
    )
    parser.add_argument(
        "--scenarios",
        type=int,
        default=500,
        metavar="K",
        help="despot: scenarios sampled from the belief per decision",
    )
    parser.add_argument(
        "--default-policy",
        choices=[p.value for p in DefaultPolicy],
        default=DefaultPolicy.BLIND.value,
        help="despot: a new node's lower bound: the best blind policy, or also the MDP-greedy "
        "action of its scenarios' most frequent state, step by step (the DESPOT library's "
        "MODE-MDP, its Tag default)",
    )
    parser.add_argument(
        "--planning-clock",
        choices=[c.value for c in PlanningClock],
        default=PlanningClock.WALL.value,
        help="despot: what --planning-time counts: wall-clock or this process's CPU seconds "
        "(the DESPOT library's -t; the same work on a shared machine)",
    )
    parser.add_argument(
        "--exploration",
        type=float,
        default=20.0,
        metavar="C",
        help="pomcp: UCB1 exploration constant (reward units)",
    )
    parser.add_argument(
        "--pomcp-backend",
        choices=[b.value for b in SearchBackend],
        default=SearchBackend.NUMBA.value,
        help="pomcp: compiled search or the pure-Python reference (same tree for a seed)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _check_pomcp_arguments(args: argparse.Namespace) -> None:
    """One-line errors for the pomcp options."""
    time_s = args.planning_time
    if time_s is not None and not (0 < time_s <= MAX_PLANNING_TIME_S):
        raise UserError(
            f"--planning-time must be in (0, {MAX_PLANNING_TIME_S:g}] seconds, got {time_s}"
        )
    if args.simulations is not None and not 1 <= args.simulations <= TIME_BOUNDED_SIMULATIONS:
        raise UserError(
            f"--simulations must be in 1..{TIME_BOUNDED_SIMULATIONS}, got {args.simulations}"
        )
    if args.depth is not None and not 1 <= args.depth <= 10_000:
        raise UserError(f"--depth must be in 1..10000 steps, got {args.depth}")
    if args.policy == "despot" and args.simulations is not None:
        raise UserError(
            "--simulations is a pomcp option; despot's search is bounded by --planning-time"
        )
    if args.policy == "despot" and not 1 <= args.scenarios <= 100_000:
        raise UserError(f"--scenarios must be in 1..100000, got {args.scenarios}")
    if not 0 <= args.exploration < float("inf"):
        raise UserError(f"--exploration must be a finite number >= 0, got {args.exploration}")


def _policy(model: TabularModel, args: argparse.Namespace) -> Policy[Any]:
    policy = _vectors_or_builtin(model, args)
    if args.execution == "lookahead":
        if not isinstance(policy, AlphaVectorPolicy):
            raise UserError(
                f"--execution lookahead needs an alpha-vector policy, not {args.policy}"
            )
        return LookaheadPolicy(model, policy)
    return policy


def _vectors_or_builtin(model: TabularModel, args: argparse.Namespace) -> Policy[Any]:
    if args.policy in BUILTIN_POLICIES:
        return BUILTIN_POLICIES[args.policy](model, args)
    if not Path(args.policy).is_file():
        raise UserError(
            f"--policy {args.policy}: no such policy file, and not one of: "
            + ", ".join(BUILTIN_POLICIES)
        )
    return read_policy(args.policy, n_states=model.n_states, n_actions=model.n_actions)


def run(args: argparse.Namespace) -> int:
    if args.runs < 1 or args.max_steps < 1:
        raise UserError("--runs and --max-steps must be at least 1")
    _check_pomcp_arguments(args)
    # the format cannot mark terminal states: absorbing zero-reward ones end an episode (the
    # return is the same), so planners do not search on in them until --max-steps
    model = read_pomdp(args.model)
    model = dataclasses.replace(model, terminal=model.terminal | model.absorbing_states())
    policy = _policy(model, args)
    belief: CategoricalBelief = model.initial_belief()
    updater: Updater[CategoricalBelief] = (
        SparseUpdater(model) if isinstance(model, SparseTabularPOMDP) else DiscreteUpdater(model)
    )
    result = evaluate(model, policy, updater, belief, args.runs, args.seed, args.max_steps)
    adjusted = _mdp_adjusted(model, result.returns, result.initial_states)
    if args.json:
        report = {
            "model": str(args.model),
            "policy": args.policy,
            "execution": args.execution,
            "mean": result.mean,
            "ci95": result.ci95,
            "interval": list(result.interval),
            "std": result.std,
            "runs": result.runs,
            "seed": result.seed,
            "max_steps": result.max_steps,
        }
        if args.policy == "pomcp":
            report["pomcp"] = {
                "backend": args.pomcp_backend,
                "planning_time_s": args.planning_time,
                "simulations": _pomcp_simulations(args),
                "depth": POMCP_DEPTH if args.depth is None else args.depth,
                "exploration": args.exploration,
            }
        if args.policy == "despot":
            report["despot"] = {
                "planning_time_s": _despot_time_s(args),
                "scenarios": args.scenarios,
                "depth": DESPOT_DEPTH if args.depth is None else args.depth,
            }
        if adjusted is not None:
            report["mdp_control_variate"] = {
                "mean": adjusted.mean,
                "ci95": adjusted.ci95,
                "interval": list(adjusted.interval),
                "beta": adjusted.beta,
                "start_value_mean": adjusted.control_mean,
                "start_value_expectation": adjusted.control_expectation,
            }
        print(json.dumps(report))
    else:
        print(
            f"{args.policy} on {args.model}: mean discounted return {result.mean:.4f} "
            f"± {result.ci95:.4f} (95% CI, {result.runs} runs, seed {result.seed}, "
            f"≤ {result.max_steps} steps)"
        )
        if adjusted is not None:
            print(
                f"  corrected for the start states drawn: {adjusted.mean:.4f} ± "
                f"{adjusted.ci95:.4f} (their mean MDP value {adjusted.control_mean:.4f}, "
                f"expected {adjusted.control_expectation:.4f})"
            )
    return 0


def _mdp_adjusted(
    model: TabularModel, returns: tuple[float, ...], starts: tuple[object, ...]
) -> ControlVariateEstimate | None:
    """The mean return with the start state's MDP value as control variate, or ``None`` where
    that does not apply (undiscounted models, fewer than 3 runs, one start value). Any
    function of the start state is a valid control; its expectation under the start belief is
    computed exactly for the values used, so value iteration need not have converged."""
    if not model.discount < 1:
        return None
    values = mdp_q_values(model, 1e-6, 10_000).max(axis=0)
    controls = values[np.asarray(starts, np.int64)]
    return control_variate_estimate(
        np.asarray(returns), controls, float(values @ model.initial_belief().probs)
    )
