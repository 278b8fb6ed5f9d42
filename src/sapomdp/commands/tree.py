"""``sapomdp tree``: export the search tree behind one decision (JSON or Graphviz DOT), depth-
and visit-limited: POMCP's, replaying a recorded run (a demo's config and seed, a teleop
session's inputs.jsonl), or DESPOT's, simulating an episode of a tabular ``.pomdp`` model to
the decision with a trial-bounded search. See docs/explorer.md."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.errors import UserError
from sapomdp.solvers.despot import DefaultPolicy
from sapomdp.solvers.tree_export import ExportLimits, TreeFormat, TreePlanner, render_tree

NAME = "tree"
HELP = "Export the POMCP or DESPOT search tree behind one decision (JSON or DOT)."

#: DESPOT's options and their defaults (``None`` in the parsed arguments = not given).
DESPOT_DEFAULTS = {"scenarios": 500, "trials": 100, "search_depth": 90, "seed": 0}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "source",
        type=Path,
        metavar="RUN_DIR|FILE.pomdp",
        help="pomcp: a demo run or a teleop session directory; despot: a .pomdp model",
    )
    parser.add_argument(
        "--planner",
        choices=[p.value for p in TreePlanner],
        default=TreePlanner.POMCP.value,
        help="pomcp (default): replay the recorded run; despot: simulate an episode of the model",
    )
    parser.add_argument(
        "--step",
        type=int,
        required=True,
        metavar="T",
        help="pomcp: the decision at the end of step T (0: the first plan; it chose "
        "next_action of T); despot: the decision before step T (0: at the initial belief)",
    )
    parser.add_argument(
        "--episode",
        type=int,
        default=1,
        metavar="E",
        help="pomcp: a teleop session's episode (1); its inputs.jsonl is replayed",
    )
    parser.add_argument(
        "--format",
        choices=[f.value for f in TreeFormat],
        default=TreeFormat.JSON.value,
        help="json (default) or dot (Graphviz)",
    )
    parser.add_argument(
        "--depth", type=int, default=2, help="belief levels below the root to export (2)"
    )
    parser.add_argument(
        "--min-visits",
        type=int,
        default=1,
        help="leave out nodes with fewer visits (pomcp) or scenarios (despot) (1)",
    )
    parser.add_argument(
        "--out", type=Path, default=None, metavar="FILE", help="write here (default: stdout)"
    )
    despot = parser.add_argument_group("despot")
    despot.add_argument(
        "--scenarios", type=int, default=None, metavar="K",
        help=f"scenarios per decision ({DESPOT_DEFAULTS['scenarios']})",
    )  # fmt: skip
    despot.add_argument(
        "--trials", type=int, default=None, metavar="N",
        help=f"trials per decision, the search's only bound ({DESPOT_DEFAULTS['trials']})",
    )  # fmt: skip
    despot.add_argument(
        "--search-depth", type=int, default=None, metavar="D",
        help=f"search depth, steps ({DESPOT_DEFAULTS['search_depth']})",
    )  # fmt: skip
    despot.add_argument(
        "--default-policy", default=None, choices=[p.value for p in DefaultPolicy],
        help="a new node's lower bound, as in sapomdp evaluate (blind)",
    )  # fmt: skip
    despot.add_argument(
        "--seed", type=int, default=None,
        help="the episode's and the planner's seed, as sapomdp evaluate --seed (0)",
    )  # fmt: skip


def run(args: argparse.Namespace) -> int:
    if args.depth < 0:
        raise UserError(f"--depth {args.depth} must be >= 0")
    if args.min_visits < 0:
        raise UserError(f"--min-visits {args.min_visits} must be >= 0")
    if args.out is not None:
        require_writable("--out", args.out, OutputKind.FILE)
    limits = ExportLimits(max_depth=args.depth, min_visits=args.min_visits)
    if TreePlanner(args.planner) is TreePlanner.DESPOT:
        tree, done = _despot(args, limits)
    else:
        tree, done = _pomcp(args, limits)
    text = render_tree(tree, TreeFormat(args.format))
    if args.out is None:
        sys.stdout.write(text)
        return 0
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise UserError(f"--out {args.out}: cannot write ({exc.strerror})") from None
    print(f"wrote {args.out} (decision {args.step}, {done})")
    return 0


def _given_despot_options(args: argparse.Namespace) -> list[str]:
    names = [*DESPOT_DEFAULTS, "default_policy"]
    return ["--" + n.replace("_", "-") for n in names if getattr(args, n) is not None]


def _pomcp(args: argparse.Namespace, limits: ExportLimits) -> tuple[dict[str, Any], str]:
    given = _given_despot_options(args)
    if given:
        verb = "goes" if len(given) == 1 else "go"
        raise UserError(f"{', '.join(given)} {verb} with --planner despot")
    if args.source.suffix == ".pomdp":
        raise UserError(
            f"{args.source}: --planner pomcp replays a run directory; a .pomdp model's tree "
            "needs --planner despot"
        )
    if not (args.source / "episode.jsonl").is_file():
        raise UserError(f"{args.source} is not a run directory: episode.jsonl is missing")
    from sapomdp.explorer.tree_replay import export_decision_tree

    tree = export_decision_tree(args.source, args.step, limits, args.episode)
    return tree, f"{tree['simulations']} simulations"


def _despot(args: argparse.Namespace, limits: ExportLimits) -> tuple[dict[str, Any], str]:
    from sapomdp.explorer.despot_replay import despot_decision_tree
    from sapomdp.solvers.despot import DESPOTSolver

    if args.source.is_dir():
        raise UserError(
            f"{args.source} is a directory: --planner despot needs a .pomdp model (a run "
            "directory's tree: --planner pomcp)"
        )
    if args.episode != 1:
        raise UserError("--episode goes with --planner pomcp (a teleop session)")
    if args.step < 0:
        raise UserError(f"--step {args.step} must be >= 0")
    options = {n: DESPOT_DEFAULTS[n] if getattr(args, n) is None else getattr(args, n)
               for n in DESPOT_DEFAULTS}  # fmt: skip
    policy = DefaultPolicy(args.default_policy or DefaultPolicy.BLIND.value)
    for name, low, high in (("scenarios", 1, 100_000), ("trials", 1, 10**7),
                            ("search_depth", 1, 10_000)):  # fmt: skip
        if not low <= options[name] <= high:
            flag = "--" + name.replace("_", "-")
            raise UserError(f"{flag} must be in {low}..{high}, got {options[name]}")
    solver = DESPOTSolver(
        scenarios=options["scenarios"],
        max_depth=options["search_depth"],
        max_time_s=None,
        max_trials=options["trials"],
        default_policy=policy,
        seed=options["seed"],
    )
    tree = despot_decision_tree(args.source, args.step, solver, limits)
    return tree, f"{tree['scenarios']} scenarios, {tree['trials']} trials"
