"""Nested tables (as TOML or ``config.json`` give them) to :class:`SAConfig` and back, with
one-line errors naming the key, the value and what is allowed."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from enum import Enum
from typing import Any, TypeVar, get_args, get_origin, get_type_hints

from sapomdp.config.sa_config import SAConfig
from sapomdp.errors import UserError

T = TypeVar("T")


def _coerce(key: str, value: Any, annotation: Any) -> Any:
    origin = get_origin(annotation)
    if isinstance(annotation, type) and issubclass(annotation, Enum):
        allowed = [m.value for m in annotation]
        if value not in allowed:
            raise UserError(f"{key} = {value!r} is not one of {', '.join(map(repr, allowed))}")
        return annotation(value)
    if annotation is bool:
        if not isinstance(value, bool):
            raise UserError(f"{key} = {value!r} must be true or false")
        return value
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise UserError(f"{key} = {value!r} must be an integer")
        return value
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise UserError(f"{key} = {value!r} must be a number")
        if not math.isfinite(value):
            raise UserError(f"{key} = {value!r} must be finite (NaN and inf are not allowed)")
        return float(value)
    if annotation is str:
        if not isinstance(value, str):
            raise UserError(f"{key} = {value!r} must be a string")
        return value
    if origin is tuple:
        args = get_args(annotation)
        if not isinstance(value, list | tuple):
            raise UserError(f"{key} = {value!r} must be a list")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(f"{key}[{i}]", v, args[0]) for i, v in enumerate(value))
        if len(value) != len(args):
            raise UserError(f"{key} = {value!r} must have {len(args)} entries")
        return tuple(
            _coerce(f"{key}[{i}]", v, a) for i, (v, a) in enumerate(zip(value, args, strict=True))
        )
    if dataclasses.is_dataclass(annotation) and isinstance(annotation, type):
        if not isinstance(value, Mapping):
            raise UserError(f"{key} must be a table")
        return _build(annotation, value, key)
    raise TypeError(f"unsupported config annotation {annotation!r} for {key}")


#: ``get_type_hints`` of each config dataclass, computed once (a sweep builds thousands of
#: configs, and resolving the annotations dominated building one).
_HINTS: dict[type, dict[str, Any]] = {}


def _type_hints(cls: type) -> dict[str, Any]:
    """``get_type_hints(cls)``, once per class."""
    hints = _HINTS.get(cls)
    if hints is None:
        hints = _HINTS[cls] = get_type_hints(cls)
    return hints


def _build(cls: type[T], table: Mapping[str, Any], prefix: str) -> T:
    hints = _type_hints(cls)
    fields = dataclasses.fields(cls)  # type: ignore[arg-type]
    names = [f.name for f in fields]
    unknown = sorted(set(table) - set(names))
    if unknown:
        where = f"[{prefix}]" if prefix else "the top level"
        raise UserError(
            f"unknown key {prefix + '.' if prefix else ''}{unknown[0]} in {where}; "
            f"valid keys: {', '.join(names)}"
        )
    missing = [f.name for f in fields if _required(f) and f.name not in table]
    if missing:
        raise UserError(f"{prefix}: {missing[0]} is missing")
    kwargs = {
        name: _coerce(f"{prefix}.{name}" if prefix else name, table[name], hints[name])
        for name in names
        if name in table
    }
    return cls(**kwargs)


def _required(f: dataclasses.Field[Any]) -> bool:
    return f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING


def config_keys() -> dict[str, tuple[str, ...]]:
    """The config's keys by section, ``{"planner": ("kind", "max_depth", ...), ...}``."""
    out: dict[str, tuple[str, ...]] = {}
    for section in dataclasses.fields(SAConfig):
        cls = section.default_factory
        out[section.name] = tuple(f.name for f in dataclasses.fields(cls))  # type: ignore[arg-type]
    return out


def config_from_mapping(raw: Mapping[str, Any]) -> SAConfig:
    """Build and validate an :class:`SAConfig` from nested tables (as read from TOML or
    ``config.json``). Raises :class:`~sapomdp.errors.UserError` with one line on any problem."""
    return _build(SAConfig, raw, "")


def _jsonable(value: Any) -> Any:
    if isinstance(value, Enum):
        return value.value
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    return value


def config_to_json(config: SAConfig) -> dict[str, Any]:
    """The configuration as ``config.json`` holds it (enums as their values): the tables
    :func:`config_from_mapping` reads back to the same :class:`SAConfig`."""
    return dict(_jsonable(config))
