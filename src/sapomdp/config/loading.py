"""The one way in: :func:`load` a TOML file or a shipped scenario, :func:`read_run_config` a run
directory's ``config.json``. Every front end (the commands, the ROS node, the bench, the
Gymnasium environments, sweeps, user studies, dataset export, the explorer) goes through them."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sapomdp.config.sa_config import SAConfig
from sapomdp.config.scenarios import scenario_mapping
from sapomdp.config.tables import config_from_mapping
from sapomdp.errors import UserError
from sapomdp.resources import paper_config

#: The configuration file of a run directory (written by ``autonomy.run_directory.RunWriter``).
CONFIG_FILE = "config.json"


def load(
    path_or_name: str | Path | None = None,
    overrides: Mapping[str, Any] | Sequence[str] = (),
    *,
    relative_to: Path | None = None,
) -> SAConfig:
    """The validated configuration of a TOML path or a scenario name, with ``overrides``.

    ``path_or_name``: a path (ends in ``.toml`` or holds a ``/``; relative to ``relative_to``
    if given), a scenario name looked up in ``./configs/scenarios`` and then the shipped ones
    (:mod:`sapomdp.resources`), or ``None`` for the paper's ``configs/paper.toml``. The file's
    ``base`` chain, ``[generate]`` and ``[family]`` (drawn for ``episode.seed``) are applied
    (:mod:`sapomdp.config.scenarios`). ``overrides`` is ``{"section.key": value}`` or
    ``["section.key=value", ...]`` (values read as TOML), applied before ``[generate]`` and
    ``[family]`` so their keys can be overridden too.

    Raises:
        UserError: one line naming the problem (the file, the key, the value and what is
            allowed).
    """
    source = paper_config() if path_or_name is None else path_or_name
    return config_from_mapping(scenario_mapping(source, overrides, relative_to))


def read_run_config(run_dir: Path, needed_for: str = "") -> SAConfig:
    """The configuration a run directory recorded in its ``config.json``.

    ``needed_for`` ends the message of a missing file (``"a replay needs the recorded
    session's config"``); by default it says the directory is not a run directory.

    Raises:
        UserError: missing, unreadable, not a JSON object, or not a valid configuration.
    """
    path = run_dir / CONFIG_FILE
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        if needed_for:
            raise UserError(f"{path} is missing: {needed_for}") from None
        raise UserError(f"{run_dir} is not a run directory: {CONFIG_FILE} is missing") from None
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise UserError(f"{path}: cannot read JSON ({exc})") from None
    if not isinstance(raw, dict):
        raise UserError(f"{path}: expected a JSON object")
    return config_from_mapping(raw)
