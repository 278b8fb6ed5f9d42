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


#: The defaults of the commands a person drives (``teleop``, ``ros``), applied before ``--set``
#: so that ``--set arbitration.assist_from='"start"'`` still wins: the robot waits for the
#: person's first input. Simulated runs (demo, sweeps, studies with simulated operators, the
#: Gymnasium environments, the bench) keep the config's ``start``.
PERSON_FACING_DEFAULTS: tuple[str, ...] = ('arbitration.assist_from="first_input"',)


def config_from_args(
    args: argparse.Namespace, extra: Sequence[str] = (), defaults: Sequence[str] = ()
) -> SAConfig:
    """The validated config: the file or scenario (its ``base`` and ``[generate]`` applied),
    then the command's ``defaults``, then ``--set`` overrides, then ``extra`` ones."""
    return load_scenario(config_path(args), [*defaults, *args.overrides, *extra])


def load_config_or_scenario(path_or_name: str | None, overrides: Sequence[str]) -> SAConfig:
    """A TOML path or a shipped scenario name (``None``: the paper's config), with
    ``overrides``: the loader every command uses, handed to the ROS node for ``~config``."""
    return load_scenario(paper_config() if path_or_name is None else path_or_name, overrides)
