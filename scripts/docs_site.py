"""The documentation site's generated pages (a MkDocs hook, named in mkdocs.yml).

- ``reference/configuration.md``: the configuration reference, rendered from
  :func:`sapomdp.config.reference.config_reference` (each key's type, default, choices, unit,
  bounds and meaning, as the config dataclasses declare them; the scenario files' ``[generate]``
  and ``[family]`` tables included). The dataclasses are the one source: the page is never
  edited by hand.
- ``api/<module>.md``: one API page per ``api/<module>.md`` entry of mkdocs.yml's nav, holding
  the mkdocstrings directive ``::: <module>``. The nav is the one list of API pages.

``python scripts/docs_site.py`` prints the generated configuration page.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from sapomdp.config.reference import ReferenceRow, config_reference

#: The generated configuration page, relative to docs/.
CONFIG_PAGE = "reference/configuration.md"
#: Where the nav's API pages live, relative to docs/.
API_DIR = "api/"


def _cell(text: str) -> str:
    """Markdown table cell: pipes escaped, empty stays empty."""
    return text.replace("|", "\\|").replace("\n", " ")


def _code(text: str) -> str:
    return f"`{text}`" if text else ""


def config_page(rows: list[ReferenceRow]) -> str:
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
        "exit status 2. The last two tables, `[generate]` and `[family]`, are a scenario file's:",
        "a generated layout and a family of random layouts (`episode.seed` draws the table).",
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
