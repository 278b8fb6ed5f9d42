"""The ``--config`` / ``--set`` options that every run-a-scenario command shares."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from sapomdp.autonomy.config import SAConfig
from sapomdp.experiments.scenarios import load_scenario
from sapomdp.resources import paper_config


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--config",
        default=None,
        help="config or scenario: a TOML path or a shipped scenario name (default: the paper's)",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override a config value, e.g. --set belief.temperature=0.02 (repeatable)",
    )


def config_path(args: argparse.Namespace) -> Path | str:
    """``--config``, else the shipped ``configs/paper.toml``."""
    return paper_config() if args.config is None else args.config


def config_from_args(args: argparse.Namespace, extra: Sequence[str] = ()) -> SAConfig:
    """The validated config: the file or scenario (its ``base`` and ``[generate]`` applied),
    then ``--set`` overrides, then ``extra`` ones."""
    return load_scenario(config_path(args), [*args.overrides, *extra])
