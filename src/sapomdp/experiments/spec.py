"""Sweep specifications: a base scenario, a grid and/or random sample over config keys, seeds.

A spec is a TOML file::

    description = "what this sweep asks"
    scenario = "paper"        # scenario name (configs/scenarios/NAME.toml) or path (.toml,
                              # relative to this file)
    repetitions = 3           # episodes per configuration, seeds seed, seed+1, ...
    seed = 0                  # first episode seed (default 0)

    [set]                     # fixed overrides for every configuration (optional)
    "planner.budget_simulations" = 30

    [grid]                    # every combination of these lists
    "planner.kind" = ["pomcp", "teleop"]
    "belief.likelihood" = ["seed", "progress"]
    scenario = ["paper", "clutter"]   # the scenario itself may be swept

    [random]                  # `samples` draws from a seeded numpy Generator
    samples = 8
    seed = 1
    "belief.temperature" = { low = 0.002, high = 0.05, log = true }   # log-uniform float
    "planner.budget_simulations" = { low = 10, high = 60, integer = true }  # integer, inclusive
    "arbitration.weight" = [0.2, 0.3, 0.5]                              # uniform choice

Keys are ``"section.key"`` of :class:`~sapomdp.config.SAConfig` (quoted), or
``generate.*`` of a scenario's object generator, ``family.*`` of a family of layouts, or
``scenario``; a table per section
(``[grid.planner]``, ``kind = [...]``) means the same. With both ``[grid]`` and ``[random]`` the
configurations are every grid point × every random sample. Random draws that repeat an earlier
configuration are dropped (the count is reported). Float draws are rounded to 6 significant
digits. ``episode.seed`` is not sweepable: it comes from ``seed`` and ``repetitions``, the same
seeds for every configuration (common random numbers, so configurations compare pairwise);
in a family scenario the seed also draws the layout, the same for every configuration.

Every configuration is built and validated before anything runs; problems raise
:class:`~sapomdp.errors.UserError` with one line.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.config import SAConfig, config_from_mapping
from sapomdp.config.scenarios import (
    apply_overrides,
    check_key,
    expand_scenario_mapping,
    read_scenario_mapping,
    resolve_scenario_path,
)
from sapomdp.errors import UserError
from sapomdp.resources import ConfigKind, resolve_config

SCENARIO_KEY = "scenario"
#: The scenario table of a family of layouts (:mod:`sapomdp.config.families`).
FAMILY_KEY = "family"
_TOP_KEYS = ("description", "scenario", "repetitions", "seed", "set", "grid", "random")
_RANGE_KEYS = ("low", "high", "log", "integer")


@dataclass(frozen=True)
class Range:
    """A continuous (or, with ``integer``, whole-number) interval to draw from; ``log`` draws
    uniformly in log space (``low`` must be > 0)."""

    low: float
    high: float
    log: bool = False
    integer: bool = False

    def draw(self, rng: np.random.Generator) -> int | float:
        """One value from ``rng``; integers inclusive of both ends."""
        if self.integer:
            if self.log:
                x = math.exp(rng.uniform(math.log(self.low), math.log(self.high + 1)))
                return int(min(self.high, math.floor(x)))
            return int(rng.integers(int(self.low), int(self.high) + 1))
        if self.log:
            x = math.exp(rng.uniform(math.log(self.low), math.log(self.high)))
        else:
            x = rng.uniform(self.low, self.high)
        return float(f"{x:.6g}")


Choice = tuple[Any, ...]


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, checked sweep spec (see the module docstring for the file format)."""

    path: Path
    scenario: str
    repetitions: int
    seed: int = 0
    description: str = ""
    fixed: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, Choice] = field(default_factory=dict)
    random_samples: int = 0
    random_seed: int = 0
    random: dict[str, Choice | Range] = field(default_factory=dict)
    #: named bundles of overrides swept as one grid key: ``{key: {name: {"section.key": v}}}``;
    #: the grid lists the names (benchmark suites' ``[methods]``)
    bundles: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)

    @property
    def swept_keys(self) -> tuple[str, ...]:
        """The varied keys, grid first then random, in file order."""
        return (*self.grid, *self.random)

    @property
    def seeds(self) -> tuple[int, ...]:
        """The episode seeds every configuration runs with."""
        return tuple(range(self.seed, self.seed + self.repetitions))


@dataclass(frozen=True)
class Configuration:
    """One point of the sweep: the swept values and the validated config they give."""

    config_id: str
    index: int
    values: dict[str, Any]
    scenario: str
    config: SAConfig
    tables: dict[str, Any]  #: the expanded TOML tables the config was built from
    #: a family scenario's tables before the layout is drawn (``[family]`` kept), else ``None``:
    #: each seed then draws its own layout (:func:`tasks`)
    family_tables: dict[str, Any] | None = None


@dataclass(frozen=True)
class SweepTask:
    """One episode to run: a configuration at one seed. ``key`` identifies it in results."""

    config_id: str
    index: int
    seed: int
    config: SAConfig

    @property
    def key(self) -> tuple[str, int]:
        return (self.config_id, self.seed)


def _integer(value: Any, key: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise UserError(f"{key} = {value!r} must be an integer")
    if value < minimum:
        raise UserError(f"{key} = {value} must be >= {minimum}")
    return value


def _flatten(table: Mapping[str, Any], where: str, allow_scenario: bool) -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in table.items():
        if "." in key or (key == SCENARIO_KEY and allow_scenario):
            items = [(key, value)]
        elif isinstance(value, Mapping) and not set(value) <= set(_RANGE_KEYS):
            items = [(f"{key}.{k}", v) for k, v in value.items()]
        else:
            raise UserError(
                f'{where}: key {key!r} must be a quoted "section.key", e.g. "planner.kind"'
            )
        for k, v in items:
            if k != SCENARIO_KEY:
                check_key(k, where)
                if k == "episode.seed":
                    raise UserError(
                        f"{where}: episode.seed is not sweepable; use seed and repetitions"
                    )
            if k in flat:
                raise UserError(f"{where}: key {k!r} is given twice")
            flat[k] = v
    return flat


def _choices(value: Any, key: str, where: str) -> Choice:
    if not isinstance(value, list):
        raise UserError(f"{where} {key} = {value!r} must be a list of values")
    if not value:
        raise UserError(f"{where} {key} is an empty list; give at least one value")
    return tuple(value)


def _range(value: Mapping[str, Any], key: str) -> Range:
    unknown = sorted(set(value) - set(_RANGE_KEYS))
    if unknown:
        raise UserError(
            f"[random] {key}: unknown range key {unknown[0]!r}; valid: low, high, log, integer"
        )
    if "low" not in value or "high" not in value:
        raise UserError(f"[random] {key} needs low and high")
    low, high = value["low"], value["high"]
    for name, v in (("low", low), ("high", high)):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise UserError(f"[random] {key}.{name} = {v!r} must be a finite number")
    log, integer = value.get("log", False), value.get("integer", False)
    if not isinstance(log, bool) or not isinstance(integer, bool):
        raise UserError(f"[random] {key}: log and integer must be true or false")
    if low > high:
        raise UserError(f"[random] {key}: low = {low} is above high = {high}")
    if log and low <= 0:
        raise UserError(f"[random] {key}: log = true needs low > 0 (got {low})")
    if integer and (low != int(low) or high != int(high)):
        raise UserError(f"[random] {key}: integer = true needs whole-number low and high")
    return Range(float(low), float(high), log, integer)


def spec_from_mapping(raw: Mapping[str, Any], path: Path) -> SweepSpec:
    """Check a parsed spec table; ``path`` is where relative scenario paths start."""
    unknown = sorted(set(raw) - set(_TOP_KEYS))
    if unknown:
        raise UserError(f"unknown spec key {unknown[0]!r}; valid keys: {', '.join(_TOP_KEYS)}")
    scenario = raw.get(SCENARIO_KEY)
    if not isinstance(scenario, str) or not scenario:
        raise UserError('the spec needs scenario = "NAME" (a scenario name or .toml path)')
    repetitions = _integer(raw.get("repetitions", 1), "repetitions", 1)
    seed = _integer(raw.get("seed", 0), "seed", 0)
    description = raw.get("description", "")
    if not isinstance(description, str):
        raise UserError("description must be a string")
    tables = {}
    for name in ("set", "grid", "random"):
        t = raw.get(name, {})
        if not isinstance(t, Mapping):
            raise UserError(f"{name} must be a table ([{name}])")
        tables[name] = t
    if "grid" not in raw and "random" not in raw:
        raise UserError("the spec needs a [grid] or a [random] table of keys to vary")
    fixed = _flatten(tables["set"], "[set]", allow_scenario=False)
    grid_raw = _flatten(tables["grid"], "[grid]", allow_scenario=True)
    if "grid" in raw and not grid_raw:
        raise UserError('[grid] is empty; give at least one "section.key" = [values]')
    grid = {k: _choices(v, k, "[grid]") for k, v in grid_raw.items()}
    rnd = dict(tables["random"])
    samples, random_seed = 0, 0
    random: dict[str, Choice | Range] = {}
    if "random" in raw:
        if "samples" not in rnd:
            raise UserError("[random] needs samples = N")
        samples = _integer(rnd.pop("samples"), "[random] samples", 1)
        random_seed = _integer(rnd.pop("seed", 0), "[random] seed", 0)
        flat = _flatten(rnd, "[random]", allow_scenario=True)
        if not flat:
            raise UserError(
                '[random] has no keys to draw; add "section.key" = [values] or {low, high}'
            )
        for k, v in flat.items():
            random[k] = _range(v, k) if isinstance(v, Mapping) else _choices(v, k, "[random]")
    for a, b, name_a, name_b in (
        (fixed, grid, "[set]", "[grid]"),
        (fixed, random, "[set]", "[random]"),
        (grid, random, "[grid]", "[random]"),
    ):
        both = sorted(set(a) & set(b))
        if both:
            raise UserError(f"key {both[0]!r} is in both {name_a} and {name_b}")
    return SweepSpec(
        path=path,
        scenario=scenario,
        repetitions=repetitions,
        seed=seed,
        description=description,
        fixed=fixed,
        grid=grid,
        random_samples=samples,
        random_seed=random_seed,
        random=random,
    )


def load_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep spec: a path, ``configs/sweeps/...`` or a shipped name
    (:func:`sapomdp.resources.resolve_config`)."""
    p = resolve_config(path, ConfigKind.SWEEPS)
    try:
        raw = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"sweep spec {p} is not valid TOML: {exc}") from None
    return spec_from_mapping(raw, p)


def format_value(value: Any) -> str:
    """A swept value as it appears in results and reports (strings bare, others as JSON)."""
    if isinstance(value, str):
        return value
    return json.dumps(value, separators=(",", ":"), sort_keys=True)


def assignments(spec: SweepSpec) -> list[dict[str, Any]]:
    """The swept values of every configuration, grid × random, before deduplication."""
    grid_points = [
        dict(zip(spec.grid, combo, strict=True)) for combo in itertools.product(*spec.grid.values())
    ]
    if not spec.random:
        return grid_points
    rng = np.random.default_rng(spec.random_seed)
    samples: list[dict[str, Any]] = []
    for _ in range(spec.random_samples):
        sample: dict[str, Any] = {}
        for key, dist in spec.random.items():
            if isinstance(dist, Range):
                sample[key] = dist.draw(rng)
            else:
                sample[key] = dist[int(rng.integers(len(dist)))]
        samples.append(sample)
    return [{**g, **s} for g in grid_points for s in samples]


def config_id_for(values: Mapping[str, Any]) -> str:
    """A stable id for a configuration's swept values (its key in results, with the seed)."""
    text = json.dumps(dict(values), sort_keys=True, separators=(",", ":"), default=str)
    return "c" + hashlib.sha256(text.encode()).hexdigest()[:10]


def _label(values: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={format_value(v)}" for k, v in values.items()) or "(base)"


def expand(spec: SweepSpec) -> list[Configuration]:
    """Every distinct configuration of ``spec``, built and validated, in expansion order."""
    base_dir = spec.path.parent
    scenario_tables: dict[str, dict[str, Any]] = {}
    out: list[Configuration] = []
    seen: set[str] = set()
    for values in assignments(spec):
        scenario = values.get(SCENARIO_KEY, spec.scenario)
        if not isinstance(scenario, str):
            raise UserError(f"scenario = {scenario!r} must be a scenario name or path")
        if scenario not in scenario_tables:
            path = resolve_scenario_path(scenario, base_dir)
            scenario_tables[scenario] = read_scenario_mapping(path)
        overrides = dict(spec.fixed)
        for k, v in values.items():
            if k in spec.bundles:
                overrides.update(spec.bundles[k][v])
            elif k != SCENARIO_KEY:
                overrides[k] = v
        try:
            merged = apply_overrides(scenario_tables[scenario], overrides)
            tables = expand_scenario_mapping(merged)
            config = config_from_mapping(tables)
        except UserError as exc:
            raise UserError(f"configuration {_label(values)}: {exc}") from None
        cid = config_id_for({SCENARIO_KEY: scenario, **values})
        if cid in seen:
            continue
        seen.add(cid)
        family = merged if FAMILY_KEY in merged else None
        out.append(Configuration(cid, len(out), dict(values), scenario, config, tables, family))
    return out


def spec_id(spec: SweepSpec, configurations: list[Configuration]) -> str:
    """A fingerprint of what the sweep runs: every configuration's tables and the seeds.

    Editing the spec or a scenario it uses changes it; so results files of different sweeps
    are told apart. (Code defaults not written in any file do not enter it.)
    """
    payload = {
        "seeds": list(spec.seeds),
        "configurations": [
            [c.config_id, c.tables]
            if c.family_tables is None
            else [c.config_id, c.tables, c.family_tables[FAMILY_KEY]]
            for c in configurations
        ],
    }
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), default=str)
    return "s" + hashlib.sha256(text.encode()).hexdigest()[:12]


def seeded_config(c: Configuration, seed: int) -> SAConfig:
    """Configuration ``c`` at ``episode.seed = seed``; a family draws the seed's layout."""
    if c.family_tables is None:
        return c.config.replace(episode=dataclasses.replace(c.config.episode, seed=seed))
    try:
        tables = expand_scenario_mapping(apply_overrides(c.family_tables, {"episode.seed": seed}))
        return config_from_mapping(tables)
    except UserError as exc:
        raise UserError(f"configuration {_label(c.values)}, seed {seed}: {exc}") from None


def tasks(spec: SweepSpec, configurations: list[Configuration]) -> list[SweepTask]:
    """Every episode of the sweep: configurations × seeds, configuration-major. Every
    family layout is drawn (and checked) here, before anything runs."""
    return [
        SweepTask(c.config_id, c.index, seed, seeded_config(c, seed))
        for c in configurations
        for seed in spec.seeds
    ]
