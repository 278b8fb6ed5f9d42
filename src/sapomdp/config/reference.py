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
from typing import Any, get_args, get_origin, get_type_hints

from sapomdp.config.families import FamilySpec
from sapomdp.config.sa_config import SAConfig
from sapomdp.config.scenarios import GenerateSpec
from sapomdp.config.sections import SceneObject


@dataclass(frozen=True)
class ReferenceRow:
    """One key of the configuration.

    Attributes:
        key: its dotted path, ``belief.silence`` (``scene.objects[].name`` for a key of each
            ``[[scene.objects]]`` table).
        type: its TOML type, ``float``, ``int``, ``bool``, ``str``, ``[float, float, float]``,
            ``list of str``, ``list of tables``.
        default: its default as TOML writes it (``"ignore"``, ``0.01``, ``[0.5, 0.0, 1.0]``,
            ``""`` for a required key).
        unit: ``m``, ``s``, ``m/s`` or ``""``.
        bounds: the interval its values must lie in, ``(0, 1]``, or ``""``.
        choices: the values an enum key takes, else ``()``.
        doc: what it means, one or two sentences.
    """

    key: str
    type: str
    default: str
    unit: str
    bounds: str
    choices: tuple[str, ...]
    doc: str


def _type_name(annotation: Any) -> str:
    origin = get_origin(annotation)
    if isinstance(annotation, type) and issubclass(annotation, Enum):
        return "str"
    if origin is tuple:
        args = get_args(annotation)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"list of {_type_name(args[0])}"
        return "[" + ", ".join(_type_name(a) for a in args) + "]"
    if dataclasses.is_dataclass(annotation):
        return "table"
    if isinstance(annotation, type):
        return annotation.__name__
    if isinstance(annotation, types.UnionType):
        return " or ".join(_type_name(a) for a in get_args(annotation))
    return str(annotation)


def _toml(value: Any) -> str:
    """``value`` as TOML writes it (tables of a list shown by their count)."""
    if isinstance(value, Enum):
        return _toml(value.value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (
            "{"
            + ", ".join(
                f"{f.name} = {_toml(getattr(value, f.name))}" for f in dataclasses.fields(value)
            )
            + "}"
        )
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def _rows(cls: type, prefix: str) -> list[ReferenceRow]:
    hints = get_type_hints(cls)
    rows: list[ReferenceRow] = []
    for f in dataclasses.fields(cls):
        annotation = hints[f.name]
        key = f"{prefix}.{f.name}"
        if dataclasses.is_dataclass(annotation) and isinstance(annotation, type):
            rows.extend(_rows(annotation, key))  # a nested section: its keys, not itself
            continue
        if f.default is not dataclasses.MISSING:
            default = _toml(f.default)
        elif f.default_factory is not dataclasses.MISSING:
            default = _toml(f.default_factory())
        else:
            default = ""
        choices: tuple[str, ...] = ()
        if isinstance(annotation, type) and issubclass(annotation, Enum):
            choices = tuple(str(m.value) for m in annotation)
        type_name = _type_name(annotation)
        if get_origin(annotation) is tuple and get_args(annotation)[0] is SceneObject:
            type_name = "list of tables"
        rows.append(
            ReferenceRow(
                key=key,
                type=type_name,
                default=default,
                unit=f.metadata.get("unit", ""),
                bounds=f.metadata.get("bounds", ""),
                choices=choices,
                doc=f.metadata.get("doc", ""),
            )
        )
        if type_name == "list of tables":
            rows.extend(_rows(SceneObject, f"{key}[]"))
    return rows


def config_reference() -> list[ReferenceRow]:
    """Every key, section by section in the order of :class:`SAConfig` (then ``generate.*``
    and ``family.*`` of a scenario file), with its type, default, unit, bounds, choices, doc."""
    rows: list[ReferenceRow] = []
    for section in dataclasses.fields(SAConfig):
        rows.extend(_rows(section.default_factory, section.name))  # type: ignore[arg-type]
    rows.extend(_rows(GenerateSpec, "generate"))
    rows.extend(_rows(FamilySpec, "family"))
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
