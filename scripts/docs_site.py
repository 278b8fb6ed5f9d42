"""The documentation site's generated pages (a MkDocs hook, named in mkdocs.yml).

- ``reference/configuration.md``: the configuration reference, generated from the config
  dataclasses. Each key's type and default come from the field, its choices from an enum (or
  ``Literal``) annotation, its meaning, unit and bounds from the field's metadata
  (``field(metadata={"doc": ..., "unit": ..., "bounds": ...})``); a field without them shows
  empty cells. The dataclasses are the one source: the page is never edited by hand.
- ``api/<module>.md``: one API page per ``api/<module>.md`` entry of mkdocs.yml's nav, holding
  the mkdocstrings directive ``::: <module>``. The nav is the one list of API pages.

``config_reference`` is importable on its own (``tests/docs/test_site.py`` checks it against the
dataclasses) and ``python scripts/docs_site.py`` prints the generated configuration page.
"""

from __future__ import annotations

import dataclasses
import enum
import sys
import types
import typing
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

# The config root: the one line to change when the config moves (sapomdp.config after the merge).
from sapomdp.autonomy.config import SAConfig as CONFIG_ROOT

#: The generated configuration page, relative to docs/.
CONFIG_PAGE = "reference/configuration.md"
#: Where the nav's API pages live, relative to docs/.
API_DIR = "api/"


@dataclass(frozen=True)
class ConfigRow:
    """One key of the configuration: ``key`` is its TOML path (``planner.kind``; an array of
    tables' members as ``scene.objects[].name``); ``default`` and ``choices`` are written as TOML
    values; ``unit``, ``bounds`` and ``doc`` are the field's metadata, ``""`` where it has none."""

    key: str
    type: str
    default: str
    unit: str
    bounds: str
    choices: tuple[str, ...]
    doc: str


def config_reference(root: type = CONFIG_ROOT) -> list[ConfigRow]:
    """Every key of ``root`` (a dataclass of dataclass sections), in declaration order,
    recursing into nested sections and arrays of tables."""
    return list(_rows(root, ""))


def _rows(cls: type, prefix: str) -> Iterator[ConfigRow]:
    hints = typing.get_type_hints(cls)
    for field in dataclasses.fields(cls):
        key = f"{prefix}{field.name}"
        annotation = hints[field.name]
        default = _default(field)
        if _is_dataclass_type(annotation):  # a section or sub-table: its keys
            yield from _rows(annotation, f"{key}.")
            continue
        yield ConfigRow(
            key=key,
            type=_type_name(annotation),
            default="" if default is dataclasses.MISSING else _toml(default),
            unit=str(field.metadata.get("unit", "")),
            bounds=str(field.metadata.get("bounds", "")),
            choices=tuple(_toml(choice) for choice in _choices(annotation)),
            doc=str(field.metadata.get("doc", "")),
        )
        element = _array_of_tables(annotation)
        if element is not None:
            yield from _rows(element, f"{key}[].")


def _default(field: dataclasses.Field[Any]) -> Any:
    if field.default is not dataclasses.MISSING:
        return field.default
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    return dataclasses.MISSING


def _is_dataclass_type(annotation: Any) -> bool:
    return isinstance(annotation, type) and dataclasses.is_dataclass(annotation)


def _array_of_tables(annotation: Any) -> type | None:
    """``X`` for ``tuple[X, ...]`` with ``X`` a dataclass, else ``None``."""
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) is tuple and len(args) == 2 and args[1] is Ellipsis:
        return args[0] if _is_dataclass_type(args[0]) else None
    return None


def _choices(annotation: Any) -> tuple[Any, ...]:
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return tuple(member.value for member in annotation)
    if typing.get_origin(annotation) is typing.Literal:
        return typing.get_args(annotation)
    return ()


def _type_name(annotation: Any) -> str:
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return "string"
    if origin is typing.Literal:
        return _type_name(type(args[0]))
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return "array of " + ("tables" if _is_dataclass_type(args[0]) else _type_name(args[0]))
        return "[" + ", ".join(_type_name(a) for a in args) + "]"
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in args)
    names = {bool: "boolean", int: "integer", float: "number", str: "string"}
    if annotation in names:
        return names[annotation]
    return getattr(annotation, "__name__", str(annotation))


def _toml(value: Any) -> str:
    """``value`` as it is written in a TOML file."""
    if isinstance(value, enum.Enum):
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


def _cell(text: str) -> str:
    """Markdown table cell: pipes escaped, empty stays empty."""
    return text.replace("|", "\\|").replace("\n", " ")


def _code(text: str) -> str:
    return f"`{text}`" if text else ""


def config_page(rows: list[ConfigRow]) -> str:
    """The configuration reference in Markdown: one table per section."""
    lines = [
        "# Configuration reference",
        "",
        "Every key of a run's configuration: a TOML file (`--config FILE`, or a shipped scenario",
        "name such as `clutter`) read over the defaults below, then `--set section.key=value`",
        "overrides (repeatable; the value is TOML, so strings are quoted:",
        "`--set scene.space='\"2d\"'`). `configs/paper.toml` holds the paper's values (Table I",
        "and §III-A) and every other knob; the defaults below are the same values (a test keeps",
        "them equal). Positions are in the **SAPOMDP workspace frame**, metres. A value out of",
        "its bounds or choices is one line naming the key, the value and what is allowed, and",
        "exit status 2.",
        "",
        "This page is generated from the config dataclasses by `scripts/docs_site.py` when the",
        "site is built: edit a field's `metadata` (`doc`, `unit`, `bounds`) to change it.",
        "",
    ]
    section = None
    for row in rows:
        head = row.key.split(".")[0]
        if head != section:
            if section is not None:
                lines.append("")
            section = head
            lines += [f"## `[{section}]`", "", "| key | default | meaning |", "| --- | --- | --- |"]
        facts = [f"unit: {row.unit}"] if row.unit else []
        facts += [f"bounds: {row.bounds}"] if row.bounds else []
        if row.choices:
            facts.append("one of " + ", ".join(_code(c) for c in row.choices))
        meaning = " — ".join(part for part in (row.doc, "; ".join(facts)) if part)
        key = f"{_code(row.key)}<br>{row.type}"
        default = "<br>".join(_code(part) for part in _split_tables(row.default))
        lines.append("| " + " | ".join(_cell(c) for c in (key, default, meaning)) + " |")
    return "\n".join(lines) + "\n"


def _split_tables(default: str) -> list[str]:
    """An array of inline tables one table per line; any other value as it is."""
    if default.startswith("[{") and default.endswith("}]"):
        return [f"{{{part}}}" for part in default[2:-2].split("}, {")]
    return [default] if default else []


def _submodules(module: str, source_root: Path) -> list[str]:
    """The modules and packages directly inside the package ``module`` (read from the source
    tree, nothing imported), private ones left out."""
    package = source_root.joinpath(*module.split("."))
    names = [p.stem for p in package.glob("*.py") if p.stem != "__init__"]
    names += [p.name for p in package.iterdir() if (p / "__init__.py").is_file()]
    return [f"{module}.{name}" for name in sorted(names) if not name.startswith("_")]


def api_page(module: str, own_pages: set[str], source_root: Path) -> str:
    """``module``'s API page: the mkdocstrings directive for it under the page's own title; if
    packages inside it have pages of their own (``own_pages``), its other submodules one by one
    instead of all of them, so that no object is documented twice."""
    lines = [f"# `{module}`", "", f"::: {module}", "    options:", "      show_root_heading: false"]
    if not any(page.startswith(f"{module}.") for page in own_pages):
        return "\n".join([*lines, ""])
    lines += ["      show_submodules: false", ""]
    for sub in _submodules(module, source_root):
        if sub not in own_pages:
            lines += [f"::: {sub}", ""]
    return "\n".join(lines)


def _nav_paths(nav: Any) -> Iterator[str]:
    if isinstance(nav, str):
        yield nav
    elif isinstance(nav, Mapping):
        for value in nav.values():
            yield from _nav_paths(value)
    elif isinstance(nav, list):
        for item in nav:
            yield from _nav_paths(item)


def on_files(files: Any, config: Any) -> Any:
    """MkDocs hook: add the generated pages to the build."""
    from mkdocs.structure.files import File

    files.append(File.generated(config, CONFIG_PAGE, content=config_page(config_reference())))
    modules = {
        path.removeprefix(API_DIR).removesuffix(".md")
        for path in _nav_paths(config["nav"])
        if path.startswith(API_DIR) and path.endswith(".md") and path != f"{API_DIR}index.md"
    }
    source_root = Path(config["config_file_path"]).parent / "src"
    for module in sorted(modules):
        page = api_page(module, modules, source_root)
        files.append(File.generated(config, f"{API_DIR}{module}.md", content=page))
    return files


if __name__ == "__main__":
    sys.stdout.write(config_page(config_reference()))
