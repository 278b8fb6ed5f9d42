"""Scenarios: named, validated shared-autonomy setups in ``configs/scenarios/*.toml``.

A scenario file is an :class:`~sapomdp.config.SAConfig` TOML file with four optional
extras on top:

- ``base = "../paper.toml"`` (top level): start from another scenario or config file (path
  relative to this file) and deep-merge this file's tables over it. Tables merge key by key;
  any other value (numbers, strings, lists such as ``[[scene.objects]]``) replaces the base's.
  Bases may chain; a cycle is an error.
- ``description = "..."`` (top level): one line saying what the scenario is for.
- ``[family]``: a family of random layouts instead of one: ``episode.seed`` draws the objects,
  the default goal and the operator's goals (:mod:`sapomdp.config.families`), so every
  seed is a new table.
- ``[generate]``: replace ``scene.objects`` by ``n_objects`` objects at seeded random positions
  (see :class:`GenerateSpec`). Generated objects are named ``o1 .. oN`` unless ``names`` is
  given, so the scenario can name ``scene.default_goal`` and the operator's goals. The same
  ``seed`` always gives the same positions (an explicit ``numpy.random.Generator``).

Overrides (``"section.key" = value``, as in sweeps) are applied after the merge and before
generation, so ``generate.n_objects`` and ``generate.seed`` (or ``family.*``) can be swept like
any config key. :func:`sapomdp.config.load` reads a scenario this way; sweeps and user
studies, which apply many override sets to one scenario, use the steps below
(:func:`read_scenario_mapping`, :func:`apply_overrides`, :func:`expand_scenario_mapping`).
"""

from __future__ import annotations

import dataclasses
import itertools
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from sapomdp.config import overrides as overrides_module
from sapomdp.config.families import FamilySpec, expand_family
from sapomdp.config.sa_config import SAConfig
from sapomdp.config.settings import Section, setting
from sapomdp.config.tables import config_keys
from sapomdp.errors import UserError
from sapomdp.resources import ConfigKind, available, resolve_config

#: Top-level keys a scenario file may have besides the SAConfig sections.
SCENARIO_EXTRA_KEYS = ("base", "description", "generate", "family")


def available_scenarios() -> tuple[str, ...]:
    """Names of the scenarios in ``./configs/scenarios`` and the shipped ones, sorted."""
    return available(ConfigKind.SCENARIOS)


def resolve_scenario_path(path_or_name: str | Path, relative_to: Path | None = None) -> Path:
    """The file a scenario name or path refers to (:func:`sapomdp.resources.resolve_config`)."""
    return resolve_config(path_or_name, ConfigKind.SCENARIOS, relative_to)


@dataclass(frozen=True)
class GenerateSpec(Section):
    """Seeded random object placement (the ``[generate]`` table). Positions in m.

    Objects are drawn uniformly in the box ``region_low .. region_high`` one at a time; a draw
    closer than ``min_separation`` to an earlier object (or, if ``max_separation`` > 0, farther
    than that from any earlier object) is redrawn, up to ``max_attempts`` draws in all.
    Coordinates are rounded to 0.1 mm so configs and CSVs stay readable.
    """

    KEY: ClassVar[str] = "generate"

    n_objects: int = setting(doc="How many objects to place (required).", bounds="[1, inf)")
    seed: int = setting(
        0, doc="The seed of the placement (the same seed, the same positions).", bounds="[0, inf)"
    )
    region_low: tuple[float, float, float] = setting(
        (0.40, -0.35, 0.81), doc="Lower corner of the box the objects are placed in.", unit="m"
    )
    region_high: tuple[float, float, float] = setting(
        (0.85, 0.35, 0.85), doc="Upper corner of the box the objects are placed in.", unit="m"
    )
    min_separation: float = setting(
        0.05, doc="Every two objects are at least this far apart.", unit="m", bounds="[0, inf)"
    )
    max_separation: float = setting(
        0.0,
        doc="Every object is at most this far from each earlier one (0: no limit).",
        unit="m",
        bounds="[0, inf)",
    )
    names: tuple[str, ...] = setting(
        (), doc="The objects' names, one per object (default: o1 .. oN)."
    )
    max_attempts: int = setting(
        100_000, doc="Draws in all before the placement gives up.", bounds="[1, inf)"
    )

    def check(self) -> None:
        if any(lo > hi for lo, hi in zip(self.region_low, self.region_high, strict=True)):
            raise UserError(
                f"generate.region_low = {list(self.region_low)} must not exceed "
                f"generate.region_high = {list(self.region_high)}"
            )
        if 0 < self.max_separation < self.min_separation:
            raise UserError(
                f"generate.max_separation = {self.max_separation} is below "
                f"generate.min_separation = {self.min_separation}"
            )
        if self.names and len(self.names) != self.n_objects:
            raise UserError(
                f"generate.names has {len(self.names)} names for n_objects = {self.n_objects}"
            )


def _generate_spec(table: Mapping[str, Any]) -> GenerateSpec:
    fields = {f.name: f for f in dataclasses.fields(GenerateSpec)}
    unknown = sorted(set(table) - set(fields))
    if unknown:
        raise UserError(f"unknown key generate.{unknown[0]}; valid keys: {', '.join(fields)}")
    if "n_objects" not in table:
        raise UserError("[generate] needs n_objects")

    def integer(key: str) -> int:
        v = table[key]
        if isinstance(v, bool) or not isinstance(v, int):
            raise UserError(f"generate.{key} = {v!r} must be an integer")
        return v

    def number(key: str) -> float:
        v = table[key]
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise UserError(f"generate.{key} = {v!r} must be a number")
        return float(v)

    def point(key: str) -> tuple[float, float, float]:
        v = table[key]
        ok = isinstance(v, list | tuple) and len(v) == 3
        if not ok or any(isinstance(x, bool) or not isinstance(x, int | float) for x in v):
            raise UserError(f"generate.{key} = {v!r} must be a list of 3 numbers (m)")
        return (float(v[0]), float(v[1]), float(v[2]))

    kwargs: dict[str, Any] = {}
    for key in table:
        if key in ("n_objects", "seed", "max_attempts"):
            kwargs[key] = integer(key)
        elif key in ("min_separation", "max_separation"):
            kwargs[key] = number(key)
        elif key in ("region_low", "region_high"):
            kwargs[key] = point(key)
        else:  # names
            v = table[key]
            if not isinstance(v, list | tuple) or not all(isinstance(n, str) for n in v):
                raise UserError(f"generate.names = {v!r} must be a list of strings")
            kwargs[key] = tuple(v)
    return GenerateSpec(**kwargs)


def generate_objects(spec: GenerateSpec) -> list[dict[str, Any]]:
    """``[[scene.objects]]`` tables for ``spec``: deterministic in ``spec.seed``."""
    rng = np.random.default_rng(spec.seed)
    low = np.asarray(spec.region_low, dtype=np.float64)
    high = np.asarray(spec.region_high, dtype=np.float64)
    placed: list[np.ndarray] = []
    attempts = 0
    while len(placed) < spec.n_objects:
        if attempts >= spec.max_attempts:
            raise UserError(
                f"[generate] could place only {len(placed)} of {spec.n_objects} objects "
                f"{spec.min_separation} m apart in "
                f"{list(spec.region_low)}..{list(spec.region_high)} after {spec.max_attempts} "
                "draws; enlarge the region or lower min_separation"
            )
        attempts += 1
        candidate = np.round(rng.uniform(low, high), 4)
        if placed:
            d = np.linalg.norm(np.asarray(placed) - candidate, axis=1)
            if d.min() < spec.min_separation:
                continue
            if spec.max_separation > 0 and d.max() > spec.max_separation:
                continue
        placed.append(candidate)
    names = spec.names or tuple(f"o{i + 1}" for i in range(spec.n_objects))
    return [
        {"name": name, "position": [float(x) for x in pos]}
        for name, pos in zip(names, placed, strict=True)
    ]


def _deep_merge(base: Mapping[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = dict(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UserError(f"scenario file {path} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"scenario file {path} is not valid TOML: {exc}") from None


def read_scenario_mapping(path: Path, _chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """The scenario's tables with its ``base`` chain merged in (``base`` removed; ``generate``
    and ``description`` kept, not yet expanded)."""
    resolved = path.resolve()
    if resolved in _chain:
        cycle = " -> ".join(p.name for p in (*_chain, resolved))
        raise UserError(f"scenario base cycle: {cycle}")
    raw = _read_toml(path)
    base = raw.pop("base", None)
    if base is None:
        return raw
    if not isinstance(base, str):
        raise UserError(f"{path}: base = {base!r} must be a path string")
    base_path = path.parent / base
    if not base_path.is_file():
        raise UserError(f"{path}: base file {base_path} does not exist")
    parent = read_scenario_mapping(base_path, (*_chain, resolved))
    parent.pop("description", None)
    return _deep_merge(parent, raw)


#: Config keys by section, ``{"planner": ("kind", "max_depth", ...), ...}`` plus ``generate``.
CONFIG_KEYS: dict[str, tuple[str, ...]] = {
    **config_keys(),
    "generate": tuple(f.name for f in dataclasses.fields(GenerateSpec)),
    "family": tuple(f.name for f in dataclasses.fields(FamilySpec)),
}


def check_key(key: str, where: str) -> tuple[str, str]:
    """Split ``"section.key"`` and check it names a config (or ``generate``/``family``) key."""
    return overrides_module.check_key(key, CONFIG_KEYS, where)


def apply_overrides(raw: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of ``raw`` with ``{"section.key": value}`` set (values as TOML would give them)."""
    return overrides_module.apply_overrides(raw, overrides, CONFIG_KEYS)


def expand_scenario_mapping(raw: Mapping[str, Any]) -> dict[str, Any]:
    """The plain SAConfig tables of a merged scenario: ``[generate]`` expanded into
    ``scene.objects`` (or ``[family]`` drawn for ``episode.seed``), ``description`` dropped."""
    out = {k: v for k, v in raw.items() if k not in ("description", "generate", "family")}
    family = raw.get("family")
    if family is not None:
        if "generate" in raw:
            raise UserError("a scenario has either [family] or [generate], not both")
        return expand_family(out, family)
    gen = raw.get("generate")
    if gen is not None:
        if not isinstance(gen, Mapping):
            raise UserError("generate must be a table")
        scene = dict(out.get("scene", {}))
        scene["objects"] = generate_objects(_generate_spec(gen))
        out["scene"] = scene
    return out


def scenario_mapping(
    path_or_name: str | Path,
    overrides: Mapping[str, Any] | Sequence[str] = (),
    relative_to: Path | None = None,
) -> dict[str, Any]:
    """The expanded SAConfig tables of a scenario with ``overrides`` applied (see module doc)."""
    path = resolve_scenario_path(path_or_name, relative_to)
    raw = read_scenario_mapping(path)
    if not isinstance(overrides, Mapping):
        overrides = overrides_module.parse_assignments(overrides)
    return expand_scenario_mapping(apply_overrides(raw, overrides))


def scenario_description(path_or_name: str | Path) -> str:
    """The scenario's ``description`` line ("" if it has none)."""
    raw = _read_toml(resolve_scenario_path(path_or_name))
    desc = raw.get("description", "")
    return desc if isinstance(desc, str) else ""


def pairwise_distances(config: SAConfig) -> list[float]:
    """Distances between every pair of objects, m (for documenting clutter scenarios)."""
    pts = [np.asarray(o.position) for o in config.scene.objects]
    return [float(np.linalg.norm(a - b)) for a, b in itertools.combinations(pts, 2)]
