"""``sapomdp tree``: replay a recorded run (a demo's config and seed, a teleop session's
inputs.jsonl) to one decision and export its POMCP search tree (JSON or Graphviz DOT), depth-
and visit-limited. See docs/explorer.md."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.errors import UserError
from sapomdp.explorer.tree_replay import export_decision_tree
from sapomdp.solvers.tree_export import ExportLimits, TreeFormat, render_tree

NAME = "tree"
HELP = "Export the POMCP search tree behind one decision of a recorded run (JSON or DOT)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "run_dir", type=Path, metavar="RUN_DIR", help="a demo run or a teleop session directory"
    )
    parser.add_argument(
        "--step",
        type=int,
        required=True,
        metavar="T",
        help="the decision at the end of step T (0: the first plan); it chose next_action of T",
    )
    parser.add_argument(
        "--episode",
        type=int,
        default=1,
        metavar="E",
        help="a teleop session's episode (1); its inputs.jsonl is replayed",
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
        "--min-visits", type=int, default=1, help="leave out nodes with fewer visits (1)"
    )
    parser.add_argument(
        "--out", type=Path, default=None, metavar="FILE", help="write here (default: stdout)"
    )


def run(args: argparse.Namespace) -> int:
    if args.depth < 0:
        raise UserError(f"--depth {args.depth} must be >= 0")
    if args.min_visits < 0:
        raise UserError(f"--min-visits {args.min_visits} must be >= 0")
    if args.out is not None:
        require_writable("--out", args.out, OutputKind.FILE)
    if not (args.run_dir / "episode.jsonl").is_file():
        raise UserError(f"{args.run_dir} is not a run directory: episode.jsonl is missing")
    limits = ExportLimits(max_depth=args.depth, min_visits=args.min_visits)
    tree = export_decision_tree(args.run_dir, args.step, limits, args.episode)
    text = render_tree(tree, TreeFormat(args.format))
    if args.out is None:
        sys.stdout.write(text)
        return 0
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise UserError(f"--out {args.out}: cannot write ({exc.strerror})") from None
    print(f"wrote {args.out} (decision {args.step}, {tree['simulations']} simulations)")
    return 0
