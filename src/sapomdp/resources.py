"""The configuration files shipped inside the package (``sapomdp/configs``), found with
:mod:`importlib.resources` so they resolve the same from a source checkout (where the top-level
``configs`` is a link to them) and from an installed wheel.

A config argument may be a path, a path inside the shipped tree written as ``configs/...``
(so the README's commands work from any directory), or a bare name looked up in
``./configs/<kind>/`` and then in the shipped ``configs/<kind>/``.
"""

from __future__ import annotations

from enum import StrEnum
from importlib import resources
from pathlib import Path

from sapomdp.errors import UserError


class ConfigKind(StrEnum):
    """The folders of ``configs/``."""

    SCENARIOS = "scenarios"
    SWEEPS = "sweeps"
    STUDIES = "studies"
    BENCHMARKS = "benchmarks"

    @property
    def singular(self) -> str:
        """``scenario``, ``sweep``, ``study``, ``benchmark suite``: for messages."""
        return {
            "scenarios": "scenario",
            "sweeps": "sweep",
            "studies": "study",
            "benchmarks": "benchmark suite",
        }[self.value]


def shipped_configs() -> Path:
    """The shipped ``configs`` folder (a real directory: sapomdp is never run from a zip)."""
    return Path(str(resources.files("sapomdp") / "configs"))


def paper_config() -> Path:
    """The paper's configuration, ``configs/paper.toml``."""
    return shipped_configs() / "paper.toml"


def config_dirs(kind: ConfigKind) -> tuple[Path, ...]:
    """Where names of ``kind`` are looked up, in order: ``./configs/<kind>``, then the shipped
    folder."""
    local = Path.cwd() / "configs" / kind.value
    shipped = shipped_configs() / kind.value
    if local.resolve() == shipped.resolve():
        return (shipped,)
    return (local, shipped)


def available(kind: ConfigKind) -> tuple[str, ...]:
    """The names of ``kind`` in :func:`config_dirs`, sorted."""
    names = {p.stem for d in config_dirs(kind) if d.is_dir() for p in d.glob("*.toml")}
    return tuple(sorted(names))


def resolve_config(
    path_or_name: str | Path, kind: ConfigKind, relative_to: Path | None = None
) -> Path:
    """The file a config argument refers to (see the module docstring).

    A value ending in ``.toml`` or containing a ``/`` is a path, relative to ``relative_to`` if
    given, else to the working directory, else (``configs/...``) to the shipped tree.

    Raises:
        UserError: no such file; names the available ones.
    """
    text = str(path_or_name)
    if text.endswith(".toml") or "/" in text or isinstance(path_or_name, Path):
        p = Path(text)
        if not p.is_absolute() and relative_to is not None:
            p = relative_to / p
        if p.is_file():
            return p
        parts = Path(text).parts
        if not Path(text).is_absolute() and parts and parts[0] == "configs":
            shipped = shipped_configs().joinpath(*parts[1:])
            if shipped.is_file():
                return shipped
        raise UserError(f"{kind.singular} file {p} does not exist")
    for d in config_dirs(kind):
        candidate = d / f"{text}.toml"
        if candidate.is_file():
            return candidate
    known = ", ".join(available(kind)) or "none found"
    raise UserError(f"unknown {kind.singular} {text!r}; available: {known}")
