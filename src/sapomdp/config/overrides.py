"""``section.key=value`` overrides: the one parser behind ``--set``, sweep grids and scenario
overrides. Values are read as TOML (``0.02``, ``"2d"``, ``[1, 2]``); a bare word that is not
TOML (``planner.kind=hindsight``) stays a string."""

from __future__ import annotations

import tomllib
from collections.abc import Iterable, Mapping
from typing import Any

from sapomdp.errors import UserError


def parse_value(text: str) -> Any:
    """``text`` as a TOML value, or the bare word itself."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_assignments(assignments: Iterable[str]) -> dict[str, Any]:
    """``["section.key=value", ...]`` → ``{"section.key": value}`` (later ones win).

    Raises:
        UserError: an assignment without ``=`` or without a key.
    """
    parsed: dict[str, Any] = {}
    for assignment in assignments:
        key, sep, text = assignment.partition("=")
        if not sep or not key.strip():
            raise UserError(f"override {assignment!r} must look like section.key=value")
        parsed[key.strip()] = parse_value(text.strip())
    return parsed


def check_key(key: str, keys: Mapping[str, Iterable[str]], where: str) -> tuple[str, str]:
    """Split ``"section.key"`` and check that ``keys[section]`` has it.

    Raises:
        UserError: not of the form section.key, or an unknown section or key (names the valid
            ones).
    """
    parts = key.split(".")
    if len(parts) != 2 or not all(parts):
        raise UserError(f"{where}: key {key!r} must look like section.key, e.g. belief.temperature")
    section, name = parts
    if section not in keys:
        raise UserError(
            f"{where}: unknown section {section!r} in {key!r}; valid: {', '.join(keys)}"
        )
    names = tuple(keys[section])
    if name not in names:
        raise UserError(f"{where}: unknown key {key}; {section} keys: {', '.join(names)}")
    return section, name


def apply_overrides(
    raw: Mapping[str, Any],
    overrides: Mapping[str, Any],
    keys: Mapping[str, Iterable[str]],
    where: str = "override",
) -> dict[str, Any]:
    """A copy of the nested tables ``raw`` with each ``{"section.key": value}`` set, after
    :func:`check_key` against ``keys``."""
    out = {k: dict(v) if isinstance(v, Mapping) else v for k, v in raw.items()}
    for key, value in overrides.items():
        section, name = check_key(key, keys, where)
        table = out.get(section)
        out[section] = {**(dict(table) if isinstance(table, Mapping) else {}), name: value}
    return out
