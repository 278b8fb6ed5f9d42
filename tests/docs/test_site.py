"""The documentation site: it builds in strict mode (no broken link, anchor or reference), its
generated configuration reference says what the config dataclasses say, its API pages carry the
docstrings, and its pages look right in a browser — the home page, a tutorial and the
configuration reference screenshotted in headless Debian chromium and read back with tesseract.

The build (~20 s of CPU) and the browser checks are one test, so the suite builds the site once;
the screenshots are kept in its temporary directory (``site-screenshots/``)."""

from __future__ import annotations

import dataclasses
import enum
import importlib.util
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path
from types import ModuleType
from typing import Literal

import yaml

from sapomdp.config.reference import config_reference, table_reference
from tests.processes import die_with_parent, sapomdp_env

REPO = Path(__file__).resolve().parents[2]

#: The pages looked at, and the words their screenshot must show.
LOOKED_AT = {
    "index.html": ("sapomdp", "Where to go"),
    "tutorials/teleop/index.html": ("Driving it yourself", "The keys"),
    "reference/configuration/index.html": ("Configuration reference", "scene"),
}


def _script(name: str) -> ModuleType:
    """``scripts/<name>.py`` (the site's MkDocs hook, its Griffe extension) as a module."""
    spec = importlib.util.spec_from_file_location(name, REPO / "scripts" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses resolve their module's annotations by name
    spec.loader.exec_module(module)
    return module


def _hook() -> ModuleType:
    return _script("docs_site")


docs_site = _hook()
docs_roles = _script("docs_roles")


def _build(out: Path) -> None:
    """The site, built as ``make docs`` builds it, into ``out``."""
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=REPO, env=sapomdp_env(NO_MKDOCS_2_WARNING="1"), capture_output=True, text=True,
        timeout=900, preexec_fn=die_with_parent, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "WARNING" not in done.stderr, done.stderr


def _every_page_of_the_nav_is_built(site: Path) -> None:
    nav = yaml.safe_load((REPO / "mkdocs.yml").read_text(encoding="utf-8"))["nav"]
    pages = list(docs_site._nav_paths(nav))
    assert {"index.md", "reference/configuration.md", "api/sapomdp.core.md"} <= set(pages)
    for page in pages:
        stem = re.sub(r"(^|/)(index|README)\.md$", r"\1", page).removesuffix(".md")
        assert (site / stem / "index.html").is_file(), page


def _the_api_pages_carry_the_docstrings(site: Path) -> None:
    core = (site / "api/sapomdp.core/index.html").read_text(encoding="utf-8")
    assert "TabularPOMDP" in core and "A validated dense POMDP" in core
    autonomy = (site / "api/sapomdp.autonomy/index.html").read_text(encoding="utf-8")
    assert "SharedControlLoop" in autonomy
    # a package with sub-packages on their own pages documents each object once
    experiments = (site / "api/sapomdp.experiments/index.html").read_text(encoding="utf-8")
    assert "sapomdp.experiments.sweep" in experiments
    benchmarks = (site / "api/sapomdp.benchmarks/index.html").read_text(encoding="utf-8")
    assert 'id="sapomdp.benchmarks.speed.run' not in benchmarks
    speed = (site / "api/sapomdp.benchmarks.speed/index.html").read_text(encoding="utf-8")
    assert 'id="sapomdp.benchmarks.speed.run' in speed
    # the docstrings' Sphinx roles are code, not raw ``:class:`` text
    config = (site / "api/sapomdp.config/index.html").read_text(encoding="utf-8")
    assert "<code>SAConfig</code>" in config
    for page in (site / "api").glob("*/index.html"):
        text = re.sub(r"<[^>]+>", "", page.read_text(encoding="utf-8"))
        assert not docs_roles.ROLE.search(text), page
        assert not re.search(r":(class|func|meth|mod|data|attr):`?\w", text), page


def _chromium(*args: str, profile: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["chromium", "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--no-first-run", f"--user-data-dir={profile}", *args],
        capture_output=True, text=True, timeout=300, preexec_fn=die_with_parent,
        start_new_session=True, check=False,
    )  # fmt: skip


def _the_page_looks_right_in_chromium(site: Path, page: str, shots: Path) -> None:
    png = shots / (page.replace("/", "_").removesuffix(".html") + ".png")
    done = _chromium(
        "--window-size=1280,900", f"--screenshot={png}", (site / page).as_uri(),
        profile=shots / f"profile-{png.stem}",
    )  # fmt: skip
    assert png.is_file() and png.stat().st_size > 20_000, done.stderr
    ocr = subprocess.run(  # one thread: OpenMP's threads only contend on a loaded machine
        ["tesseract", str(png), "-", "--psm", "3"], env={**os.environ, "OMP_THREAD_LIMIT": "1"},
        capture_output=True, text=True, timeout=300, check=True,
    ).stdout  # fmt: skip
    for words in LOOKED_AT[page]:
        assert words in ocr, (page, words, ocr[:2000])


def _the_home_page_shows_the_picture_and_the_commands(site: Path, profile: Path) -> None:
    dom = _chromium("--dump-dom", (site / "index.html").as_uri(), profile=profile).stdout
    (picture,) = re.findall(r'<img [^>]*src="([^"]+)"', dom)
    assert (site / picture).is_file()
    text = re.sub(r"<[^>]+>", "", dom)  # the highlighted code's spans removed
    assert "make demo" in text and "make test" in text


def test_the_site_builds_strict_and_its_pages_read_right(tmp_path: Path) -> None:
    """One test, so that the suite builds the site once whatever its workers."""
    site, shots = tmp_path / "site", tmp_path / "site-screenshots"
    shots.mkdir()
    _build(site)
    _every_page_of_the_nav_is_built(site)
    _the_api_pages_carry_the_docstrings(site)
    for page in sorted(LOOKED_AT):
        _the_page_looks_right_in_chromium(site, page, shots)
    _the_home_page_shows_the_picture_and_the_commands(site, tmp_path / "profile-dom")


def _leaf_defaults(table: dict[str, object], prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out |= _leaf_defaults(value, f"{prefix}{key}.")
        else:
            out[f"{prefix}{key}"] = value
    return out


def test_the_configuration_reference_has_every_key_and_its_default() -> None:
    """configs/paper.toml holds every key (a test in tests/autonomy keeps it equal to the
    defaults): the reference has exactly its keys, each default read back as TOML its value."""
    rows = {row.key: row for row in config_reference()}
    paper = _leaf_defaults(tomllib.loads((REPO / "configs/paper.toml").read_text("utf-8")))
    scenario_tables = ("generate.", "family.")
    assert {key for key in rows if "[]" not in key and not key.startswith(scenario_tables)} == set(
        paper
    )
    for key, value in paper.items():
        default = tomllib.loads(f"v = {rows[key].default}")["v"]
        if key == "scene.objects":  # paper.toml names each object's keys without a default
            default = [
                {k: obj[k] for k in given} for obj, given in zip(default, value, strict=True)
            ]
        assert default == value, key
    kinds = ('"pomcp"', '"hindsight"', '"blend"', '"teleop"', '"pbvi"')
    assert rows["planner.kind"].choices == kinds
    assert (rows["scene.objects[].name"].type, rows["scene.objects[].name"].default) == (
        "string",
        "",
    )


class Colour(enum.StrEnum):
    RED = "red"
    BLUE = "blue"


@dataclasses.dataclass(frozen=True)
class Inner:
    speed: float = dataclasses.field(
        default=0.1, metadata={"doc": "how fast", "unit": "m/s", "bounds": "> 0"}
    )
    mode: Literal["a", "b"] = "a"


@dataclasses.dataclass(frozen=True)
class Outer:
    colour: Colour = Colour.BLUE
    inner: Inner = dataclasses.field(default_factory=Inner)
    tags: tuple[str, ...] = ("x",)


def test_the_generator_reads_metadata_choices_and_defaults() -> None:
    rows = table_reference(Outer)
    assert [r.key for r in rows] == ["colour", "inner.speed", "inner.mode", "tags"]
    colour, speed, mode, tags = rows
    assert (colour.type, colour.default) == ("string", '"blue"')
    assert colour.choices == ('"red"', '"blue"')
    assert (speed.doc, speed.unit, speed.bounds, speed.default) == ("how fast", "m/s", "> 0", "0.1")
    assert (mode.choices, mode.doc, mode.unit) == (('"a"', '"b"'), "", "")
    assert (tags.type, tags.default) == ("array of string", '["x"]')
    page = docs_site.config_page(rows)
    assert "| `inner.speed`<br>number | `0.1` | how fast — unit: m/s; bounds: > 0 |" in page
    assert '| `colour`<br>string | `"blue"` | one of `"red"`, `"blue"` |' in page


def test_a_sphinx_role_becomes_the_name_it_shows_as_code() -> None:
    text = ":class:`~sapomdp.config.SAConfig` and :func:`sapomdp.config.load`; :py:meth:`X.y`"
    assert docs_roles.without_roles(text) == "`SAConfig` and `sapomdp.config.load`; `X.y`"
    assert docs_roles.without_roles("no roles: `code` stays") == "no roles: `code` stays"
