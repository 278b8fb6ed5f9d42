"""``sapomdp solve FILE.pomdp --solver pbvi|hsvi|qmdp``: plan offline and report the value bounds
at the initial belief (and optionally write the alpha vectors as an APPL/SARSOP XML policy)."""

from __future__ import annotations

import argparse
import json
from enum import StrEnum
from pathlib import Path

from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.core.sparse import TabularModel
from sapomdp.errors import UserError
from sapomdp.problems.cassandra import read_pomdp
from sapomdp.solvers.alpha import AlphaVectorPolicy, write_policy
from sapomdp.solvers.hsvi import HSVISolver
from sapomdp.solvers.pbvi import PBVISolver
from sapomdp.solvers.qmdp import QMDPSolver

NAME = "solve"
HELP = "Solve a Cassandra .pomdp file offline (HSVI, PBVI or QMDP) and report value bounds."


class SolverName(StrEnum):
    PBVI = "pbvi"
    HSVI = "hsvi"
    QMDP = "qmdp"
    POMCP = "pomcp"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", type=Path, metavar="FILE.pomdp", help="model in Cassandra format")
    parser.add_argument(
        "--solver",
        choices=[s.value for s in SolverName],
        default=SolverName.HSVI.value,
        help="point-based solver (default hsvi: PBVI's breadth-first belief expansion does not "
        "reach RockSample(7,8)'s rocks in 20 s, HSVI's bound-guided trials do; BENCHMARKS.md)",
    )
    parser.add_argument("--time", type=float, default=10.0, metavar="S", help="budget, seconds")
    parser.add_argument(
        "--target-gap", type=float, default=1e-3, metavar="G", help="stop at upper − lower ≤ G"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed for PBVI's belief expansion")
    parser.add_argument("--out", type=Path, metavar="POLICY", help="write the policy (APPL XML)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _solve(model: TabularModel, args: argparse.Namespace) -> AlphaVectorPolicy:
    name = SolverName(args.solver)
    if args.time <= 0:
        raise UserError(f"--time must be positive, got {args.time}")
    if name is SolverName.POMCP:
        raise UserError(
            "pomcp is an online planner with no offline policy to solve for; "
            "evaluate it with `sapomdp evaluate FILE --policy pomcp`"
        )
    if name is SolverName.QMDP:
        return QMDPSolver().solve(model, model.initial)
    if name is SolverName.HSVI:
        return HSVISolver(max_time_s=args.time, target_gap=args.target_gap).solve(model)
    return PBVISolver(max_time_s=args.time, target_gap=args.target_gap, seed=args.seed).solve(model)


def run(args: argparse.Namespace) -> int:
    if args.out is not None:
        require_writable("--out", args.out, OutputKind.FILE)
    model = read_pomdp(args.model)
    policy = _solve(model, args)
    stats = policy.stats
    assert stats is not None  # every offline solver here reports its bounds
    if args.out is not None:
        try:
            args.out.parent.mkdir(parents=True, exist_ok=True)
            write_policy(policy, args.out, model_name=args.model.name)
        except OSError as exc:
            raise UserError(f"cannot write {args.out}: {exc}") from exc
    report = {
        "solver": stats.solver,
        "model": str(args.model),
        "value": policy.value(model.initial),
        "lower": stats.lower,
        "upper": stats.upper,
        "gap": stats.gap,
        "time_s": stats.time_s,
        "iterations": stats.iterations,
        "beliefs": stats.n_beliefs,
        "alphas": len(policy.actions),
        "out": None if args.out is None else str(args.out),
    }
    if args.json:
        print(json.dumps(report))
    else:
        bounds = ", ".join(
            f"{k} {report[k]:.4f}" for k in ("lower", "upper", "gap") if report[k] is not None
        )
        print(
            f"{stats.solver} on {args.model}: value {report['value']:.4f} ({bounds}) "
            f"in {stats.time_s:.2f} s, {report['alphas']} alpha vectors"
            + (f", written to {args.out}" if args.out else "")
        )
    return 0
