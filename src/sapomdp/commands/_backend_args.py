"""The execution-backend options every command that runs many episodes takes (``sweep``,
``benchmark``): ``--backend``, ``--workers``, ``--address``."""

from __future__ import annotations

import argparse

from sapomdp.experiments.backends import BackendKind


def add_backend_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--backend`` (pool | ray), ``--workers`` and ``--address`` to ``parser``."""
    parser.add_argument(
        "--backend",
        choices=[b.value for b in BackendKind],
        default=BackendKind.POOL.value,
        help="pool: local process pool (default); ray: Ray tasks",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help="worker processes / local Ray CPUs (default: all cores; 1 = in this process)",
    )
    parser.add_argument(
        "--address", default=None, help="with --backend ray: address of a running Ray cluster"
    )
