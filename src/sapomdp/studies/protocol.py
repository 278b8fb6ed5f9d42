"""Study protocols: the conditions a participant drives under, on which scenarios, how often.

A protocol is a TOML file (``configs/studies/*.toml``)::

    description = "what the study asks"
    instructions = "shown to the participant before the first trial"
    scenarios = ["paper"]          # scenario names or .toml paths (relative to this file)
    trials_per_condition = 2       # measured trials per condition and scenario (>= 1)
    practice_trials = 1            # per condition, before its measured trials (>= 0)
    seed = 0                       # first episode seed (see sapomdp.studies.schedule)
    baseline = "teleop"            # condition the others are compared with (default: the
                                   # condition whose planner is teleop, if there is one)
    targets = ["lemon", "spoon"]   # optional: the object to grasp, cycled over trials
                                   # (default: each scenario's operator.goal)
    trial_seconds = 120            # optional: wall-clock limit of a person's trial (viewer)

    [set]                          # overrides for every condition (optional)
    "planner.budget_simulations" = 1000

    [[conditions]]                 # two or more; the order here is the Latin square's 0, 1, ...
    name = "teleop"                # lowercase letters, digits, - and _ (used in directory names)
    label = "A"                    # what the participant is told (default A, B, C, ...)
    description = "direct teleoperation"
    [conditions.set]
    "planner.kind" = "teleop"

Every condition × scenario configuration is built and validated when the protocol is loaded,
so an unknown planner, key or scenario is a one-line error before anything runs.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sapomdp.autonomy.config import PlannerKind, SAConfig, config_from_mapping
from sapomdp.errors import UserError
from sapomdp.experiments.scenarios import (
    apply_overrides,
    check_key,
    expand_scenario_mapping,
    read_scenario_mapping,
    resolve_scenario_path,
)
from sapomdp.resources import ConfigKind, resolve_config

_TOP_KEYS = (
    "description",
    "instructions",
    "scenarios",
    "trials_per_condition",
    "practice_trials",
    "seed",
    "baseline",
    "targets",
    "trial_seconds",
    "set",
    "conditions",
)
_CONDITION_KEYS = ("name", "label", "description", "set")
_REQUIRED = ("scenarios", "trials_per_condition", "conditions")
_NAME = re.compile(r"[a-z0-9][a-z0-9_-]{0,31}")

#: Bounds that keep a protocol a study a person can sit through (and seeds distinct).
MAX_CONDITIONS = 26
MAX_TRIALS_PER_PARTICIPANT = 1000
MAX_TRIAL_SECONDS = 3600.0


@dataclass(frozen=True)
class Condition:
    """One assistance condition: its overrides and, per scenario, the validated config."""

    name: str
    label: str
    description: str
    overrides: dict[str, Any]
    #: scenario → the expanded config tables (before a trial's seed, target and operator)
    tables: dict[str, dict[str, Any]]
    configs: dict[str, SAConfig]

    @property
    def planner(self) -> str:
        """The planner of the condition (the same in every scenario; checked on loading)."""
        return next(iter(self.configs.values())).planner.kind.value


@dataclass(frozen=True)
class StudyProtocol:
    """A parsed, checked protocol (the file format is in the module docstring)."""

    path: Path
    text: str
    description: str
    instructions: str
    scenarios: tuple[str, ...]
    trials_per_condition: int
    practice_trials: int
    seed: int
    baseline: str | None
    targets: tuple[str, ...]
    trial_seconds: float | None
    conditions: tuple[Condition, ...]

    @property
    def condition_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.conditions)

    def condition(self, name: str) -> Condition:
        for c in self.conditions:
            if c.name == name:
                return c
        raise KeyError(name)

    @property
    def trials_per_participant(self) -> int:
        """Measured and practice trials of one participant."""
        per_condition = len(self.scenarios) * self.trials_per_condition + self.practice_trials
        return len(self.conditions) * per_condition

    @property
    def protocol_id(self) -> str:
        """A fingerprint of what the protocol runs: every condition's tables per scenario,
        trial counts, seed and targets. A study directory holds one protocol id."""
        payload = {
            "scenarios": list(self.scenarios),
            "trials_per_condition": self.trials_per_condition,
            "practice_trials": self.practice_trials,
            "seed": self.seed,
            "targets": list(self.targets),
            "conditions": [[c.name, c.tables] for c in self.conditions],
        }
        text = json.dumps(payload, sort_keys=True, separators=(",", ":"), default=str)
        return "p" + hashlib.sha256(text.encode()).hexdigest()[:12]


def _integer(raw: Mapping[str, Any], key: str, minimum: int, default: int | None = None) -> int:
    value = raw.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int):
        raise UserError(f"{key} = {value!r} must be an integer")
    if value < minimum:
        raise UserError(f"{key} = {value} must be >= {minimum}")
    return value


def _text(raw: Mapping[str, Any], key: str, where: str = "") -> str:
    value = raw.get(key, "")
    if not isinstance(value, str):
        raise UserError(f"{where}{key} = {value!r} must be a string")
    return value


def _overrides(table: Any, where: str) -> dict[str, Any]:
    if not isinstance(table, Mapping):
        raise UserError(f'{where} must be a table of "section.key" = value')
    flat: dict[str, Any] = {}
    for key, value in table.items():
        items = (
            [(f"{key}.{k}", v) for k, v in value.items()]
            if isinstance(value, Mapping) and "." not in key
            else [(key, value)]
        )
        for k, v in items:
            check_key(k, where)
            if k == "episode.seed":
                raise UserError(f"{where}: episode.seed is set by the study (seed and the trial)")
            flat[k] = v
    return flat


def _scenarios(raw: Mapping[str, Any]) -> tuple[str, ...]:
    value = raw["scenarios"]
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(s, str) and s for s in value):
        raise UserError(f"scenarios = {value!r} must be a list of scenario names or paths")
    if not value:
        raise UserError('scenarios is empty; name at least one scenario, e.g. ["paper"]')
    if len(set(value)) != len(value):
        raise UserError(f"scenarios = {value!r} names a scenario twice")
    return tuple(value)


def _condition(
    raw: Any,
    position: int,
    common: Mapping[str, Any],
    scenario_tables: Mapping[str, Mapping[str, Any]],
) -> Condition:
    where = f"conditions[{position}]"
    if not isinstance(raw, Mapping):
        raise UserError(f"{where} must be a table ([[conditions]])")
    unknown = sorted(set(raw) - set(_CONDITION_KEYS))
    if unknown:
        raise UserError(
            f"{where}: unknown key {unknown[0]!r}; valid keys: {', '.join(_CONDITION_KEYS)}"
        )
    name = raw.get("name")
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise UserError(
            f"{where}: name = {name!r} must be 1-32 lowercase letters, digits, - or _ "
            "(it names directories)"
        )
    where = f"condition {name!r}"
    label = _text(raw, "label", f"{where}: ") or chr(ord("A") + position)
    overrides = {**common, **_overrides(raw.get("set", {}), f"{where} [conditions.set]")}
    tables: dict[str, dict[str, Any]] = {}
    configs: dict[str, SAConfig] = {}
    for scenario, base in scenario_tables.items():
        try:
            tables[scenario] = expand_scenario_mapping(apply_overrides(base, overrides))
            configs[scenario] = config_from_mapping(tables[scenario])
        except UserError as exc:
            raise UserError(f"{where}, scenario {scenario!r}: {exc}") from None
    planners = {c.planner.kind for c in configs.values()}
    if len(planners) > 1:
        raise UserError(f"{where} has different planners in different scenarios: {planners}")
    return Condition(
        name, label, _text(raw, "description", f"{where}: "), overrides, tables, configs
    )


def _baseline(raw: Mapping[str, Any], conditions: Sequence[Condition]) -> str | None:
    names = [c.name for c in conditions]
    if "baseline" in raw:
        value = raw["baseline"]
        if value not in names:
            raise UserError(f"baseline = {value!r} is not a condition; one of {', '.join(names)}")
        return str(value)
    teleop = [c.name for c in conditions if c.planner == PlannerKind.TELEOP.value]
    return teleop[0] if teleop else None


def _targets(raw: Mapping[str, Any], conditions: Sequence[Condition]) -> tuple[str, ...]:
    value = raw.get("targets", [])
    if not isinstance(value, list) or not all(isinstance(t, str) for t in value):
        raise UserError(f"targets = {value!r} must be a list of object names")
    for c in conditions:
        for scenario, config in c.configs.items():
            missing = [t for t in value if t not in config.object_names]
            if missing:
                raise UserError(
                    f"targets: {missing[0]!r} is not an object of scenario {scenario!r}; "
                    f"one of {', '.join(config.object_names)}"
                )
    return tuple(value)


def _trial_seconds(raw: Mapping[str, Any]) -> float | None:
    if "trial_seconds" not in raw:
        return None
    value = raw["trial_seconds"]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise UserError(f"trial_seconds = {value!r} must be a number of seconds")
    if not 0 < value <= MAX_TRIAL_SECONDS:
        raise UserError(f"trial_seconds = {value} must be in (0, {MAX_TRIAL_SECONDS:.0f}] s")
    return float(value)


def protocol_from_mapping(raw: Mapping[str, Any], path: Path, text: str = "") -> StudyProtocol:
    """Check a parsed protocol; ``path`` is where relative scenario paths start."""
    unknown = sorted(set(raw) - set(_TOP_KEYS))
    if unknown:
        raise UserError(f"unknown protocol key {unknown[0]!r}; valid keys: {', '.join(_TOP_KEYS)}")
    missing = [k for k in _REQUIRED if k not in raw]
    if missing:
        raise UserError(f"the protocol needs {missing[0]!r} (required: {', '.join(_REQUIRED)})")
    scenarios = _scenarios(raw)
    trials = _integer(raw, "trials_per_condition", 1)
    practice = _integer(raw, "practice_trials", 0, 0)
    seed = _integer(raw, "seed", 0, 0)
    common = _overrides(raw.get("set", {}), "[set]")
    scenario_tables = {
        s: read_scenario_mapping(resolve_scenario_path(s, path.parent)) for s in scenarios
    }
    raw_conditions = raw["conditions"]
    if not isinstance(raw_conditions, list) or len(raw_conditions) < 2:
        raise UserError(
            "the protocol needs at least two [[conditions]] (a within-subject comparison)"
        )
    if len(raw_conditions) > MAX_CONDITIONS:
        raise UserError(f"{len(raw_conditions)} conditions: at most {MAX_CONDITIONS}")
    conditions = tuple(
        _condition(c, i, common, scenario_tables) for i, c in enumerate(raw_conditions)
    )
    for attr in ("name", "label"):
        values = [getattr(c, attr) for c in conditions]
        twice = sorted({v for v in values if values.count(v) > 1})
        if twice:
            raise UserError(f"two conditions have the {attr} {twice[0]!r}")
    protocol = StudyProtocol(
        path=path,
        text=text,
        description=_text(raw, "description"),
        instructions=_text(raw, "instructions"),
        scenarios=scenarios,
        trials_per_condition=trials,
        practice_trials=practice,
        seed=seed,
        baseline=_baseline(raw, conditions),
        targets=_targets(raw, conditions),
        trial_seconds=_trial_seconds(raw),
        conditions=conditions,
    )
    if protocol.trials_per_participant > MAX_TRIALS_PER_PARTICIPANT:
        raise UserError(
            f"{protocol.trials_per_participant} trials per participant: at most "
            f"{MAX_TRIALS_PER_PARTICIPANT}"
        )
    return protocol


def load_protocol(path_or_name: str | Path) -> StudyProtocol:
    """Read and check a protocol: a path, ``configs/studies/...`` or a shipped name."""
    p = resolve_config(path_or_name, ConfigKind.STUDIES)
    text = p.read_text(encoding="utf-8")
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"study protocol {p} is not valid TOML: {exc}") from None
    return protocol_from_mapping(raw, p, text)
