"""The options of the Gymnasium environment: closed sets as enums, parsed with one-line errors."""

from __future__ import annotations

from collections.abc import Mapping
from enum import StrEnum
from pathlib import Path
from typing import Any, TypeVar

from sapomdp.config import SAConfig, config_from_mapping, load
from sapomdp.config.scenarios import available_scenarios
from sapomdp.errors import UserError

E = TypeVar("E", bound=StrEnum)


class ActionKind(StrEnum):
    """What the agent's action is."""

    DISCRETE = "discrete"  #: the SAPOMDP's actions: stay, the axis motions, grasp
    CONTINUOUS = "continuous"  #: a direction (x, y, z) and a grasp score, each in [-1, 1]


class GoalSampling(StrEnum):
    """Where the simulated operator's goal comes from at each reset."""

    CONFIG = "config"  #: the operator's goals as configured (the scenario's story)
    UNIFORM = "uniform"  #: ``operator.goal`` drawn uniformly from the objects at each reset


class RenderMode(StrEnum):
    RGB_ARRAY = "rgb_array"  #: ``render()`` returns the Sawyer scene as an H×W×3 uint8 frame
    HUMAN = "human"  #: the MuJoCo viewer window, updated every step (needs a display)


def parse_option(name: str, value: object, enum: type[E]) -> E:
    """``enum(value)``, or a :class:`UserError` naming ``name`` and the valid choices."""
    allowed = [m.value for m in enum]
    if value not in allowed:
        raise UserError(f"{name} = {value!r} is not one of {', '.join(map(repr, allowed))}")
    return enum(value)


def resolve_config(
    config: SAConfig | Mapping[str, Any] | str | Path | None, scenario: str | None
) -> SAConfig:
    """The environment's configuration: ``config`` (an :class:`SAConfig`, a TOML path, or the
    mapping a run's ``config.json`` holds, as a recorded dataset's env spec carries it), else
    the shipped ``scenario`` by name, else the paper's scenario.

    Raises:
        UserError: both given, or an unknown scenario / unreadable or invalid file.
    """
    if config is not None and scenario is not None:
        raise UserError("give config= or scenario=, not both")
    if isinstance(config, SAConfig):
        return config
    if isinstance(config, Mapping):
        return config_from_mapping(config)
    if config is not None:
        if not isinstance(config, str | Path):
            raise UserError(
                f"config = {config!r} must be an SAConfig, a TOML path or a config mapping"
            )
        return load(Path(config))
    if scenario is None:
        return load("paper")
    if scenario not in available_scenarios():
        known = ", ".join(available_scenarios())
        raise UserError(f"scenario = {scenario!r} is not one of {known}")
    return load(scenario)
