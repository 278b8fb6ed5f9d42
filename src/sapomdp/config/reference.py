"""The configuration reference, generated from the sections' fields (one source per key).

:func:`config_reference` lists every key of :class:`~sapomdp.config.SAConfig` (and of a
scenario's ``[generate]`` and ``[family]`` tables) with its type, default, unit, bounds, choices
and meaning, as :func:`~sapomdp.config.settings.setting` declared them; the documentation site
renders it.
"""

from __future__ import annotations

import dataclasses
import types
from dataclasses import dataclass
from enum import Enum
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

from sapomdp.config.families import FamilySpec
from sapomdp.config.sa_config import SAConfig
from sapomdp.config.scenarios import GenerateSpec


@dataclass(frozen=True)
class ReferenceRow:
    """One key of the configuration, every value written as in a TOML file.

    Attributes:
        key: its dotted path, ``belief.silence`` (``scene.objects[].name`` for a key of each
            ``[[scene.objects]]`` table).
        type: its TOML type, ``number``, ``integer``, ``boolean``, ``string``,
            ``[number, number, number]``, ``array of string``, ``array of tables``.
        default: its default as TOML writes it (``"ignore"``, ``0.01``, ``[0.5, 0.0, 1.0]``,
            ``""`` for a required key).
        unit: ``m``, ``s``, ``m/s`` or ``""``.
        bounds: the interval its values must lie in, ``(0, 1]``, or ``""``.
        choices: the values an enum (or ``Literal``) key takes, as TOML writes them
            (``'"ignore"'``), else ``()``.
        doc: what it means, one or two sentences.
    """

    key: str
    type: str
    default: str
    unit: str
    bounds: str
    choices: tuple[str, ...]
    doc: str


_TOML_TYPES = {bool: "boolean", int: "integer", float: "number", str: "string"}


def _is_dataclass_type(annotation: Any) -> bool:
    return isinstance(annotation, type) and dataclasses.is_dataclass(annotation)


def _array_of_tables(annotation: Any) -> type | None:
    """``X`` for ``tuple[X, ...]`` with ``X`` a dataclass, else ``None``."""
    args = get_args(annotation)
    if get_origin(annotation) is tuple and len(args) == 2 and args[1] is Ellipsis:
        return args[0] if _is_dataclass_type(args[0]) else None
    return None


def _choices(annotation: Any) -> tuple[Any, ...]:
    if isinstance(annotation, type) and issubclass(annotation, Enum):
        return tuple(member.value for member in annotation)
    if get_origin(annotation) is Literal:
        return get_args(annotation)
    return ()


def _type_name(annotation: Any) -> str:
    origin, args = get_origin(annotation), get_args(annotation)
    if isinstance(annotation, type) and issubclass(annotation, Enum):
        return "string"
    if origin is Literal:
        return _type_name(type(args[0]))
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return "array of " + ("tables" if _is_dataclass_type(args[0]) else _type_name(args[0]))
        return "[" + ", ".join(_type_name(a) for a in args) + "]"
    if origin in (Union, types.UnionType):
        return " or ".join(_type_name(a) for a in args)
    if annotation in _TOML_TYPES:
        return _TOML_TYPES[annotation]
    return getattr(annotation, "__name__", str(annotation))


def _toml(value: Any) -> str:
    """``value`` as it is written in a TOML file."""
    if isinstance(value, Enum):
        return _toml(value.value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        items = (f"{f.name} = {_toml(getattr(value, f.name))}" for f in dataclasses.fields(value))
        return "{" + ", ".join(items) + "}"
    if value is None:
        return "(none)"
    raise TypeError(f"no TOML form for the default {value!r}")


def _default(f: dataclasses.Field[Any]) -> str:
    if f.default is not dataclasses.MISSING:
        return _toml(f.default)
    if f.default_factory is not dataclasses.MISSING:
        return _toml(f.default_factory())
    return ""


def table_reference(cls: type, prefix: str = "") -> list[ReferenceRow]:
    """Every key of the dataclass ``cls`` under ``prefix`` (``"belief."``), in declaration
    order, recursing into nested tables and arrays of tables."""
    hints = get_type_hints(cls)
    rows: list[ReferenceRow] = []
    for f in dataclasses.fields(cls):
        annotation = hints[f.name]
        key = f"{prefix}{f.name}"
        if _is_dataclass_type(annotation):  # a nested table: its keys, not itself
            rows.extend(table_reference(annotation, f"{key}."))
            continue
        rows.append(
            ReferenceRow(
                key=key,
                type=_type_name(annotation),
                default=_default(f),
                unit=str(f.metadata.get("unit", "")),
                bounds=str(f.metadata.get("bounds", "")),
                choices=tuple(_toml(choice) for choice in _choices(annotation)),
                doc=str(f.metadata.get("doc", "")),
            )
        )
        element = _array_of_tables(annotation)
        if element is not None:
            rows.extend(table_reference(element, f"{key}[]."))
    return rows


def config_reference() -> list[ReferenceRow]:
    """Every key, section by section in the order of :class:`SAConfig` (then ``generate.*``
    and ``family.*`` of a scenario file), with its type, default, unit, bounds, choices, doc."""
    rows: list[ReferenceRow] = []
    for section in dataclasses.fields(SAConfig):
        rows.extend(table_reference(section.default_factory, f"{section.name}."))  # type: ignore[arg-type]
    rows.extend(table_reference(GenerateSpec, "generate."))
    rows.extend(table_reference(FamilySpec, "family."))
    return rows


def section_docs() -> dict[str, str]:
    """The first line of each table's docstring by its dotted path (``teleop.gamepad``)."""
    out: dict[str, str] = {}

    def visit(cls: type, key: str) -> None:
        out[key] = (cls.__doc__ or "").strip().split("\n\n")[0].replace("\n", " ")
        hints = get_type_hints(cls)
        for f in dataclasses.fields(cls):
            annotation = hints[f.name]
            if dataclasses.is_dataclass(annotation) and isinstance(annotation, type):
                visit(annotation, f"{key}.{f.name}")

    for section in dataclasses.fields(SAConfig):
        visit(section.default_factory, section.name)  # type: ignore[arg-type]
    visit(GenerateSpec, "generate")
    visit(FamilySpec, "family")
    return out
