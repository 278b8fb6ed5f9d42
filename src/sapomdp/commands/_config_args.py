"""The ``--config`` / ``--set`` options that every run-a-scenario command shares."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from sapomdp.config import SAConfig, load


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
    return load(args.config, [*defaults, *args.overrides, *extra])
