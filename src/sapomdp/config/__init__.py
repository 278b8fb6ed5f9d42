"""The configuration of a shared-autonomy run: typed, validated, loaded from TOML (the bottom
layer: it imports only the standard library, NumPy and ``sapomdp.errors``/``resources``).

- :func:`load` reads a TOML file or a shipped scenario (``"paper"``, ``"clutter"``, a family
  of layouts) with ``section.key=value`` overrides; :func:`read_run_config` a run directory's
  ``config.json``. They are the only loaders (:mod:`sapomdp.config.loading`).
- :class:`SAConfig` holds the sections (:mod:`sapomdp.config.sections`, the teleop devices in
  :mod:`sapomdp.config.devices`); each checks its own keys when it is made.
- Every key is declared once with :func:`~sapomdp.config.settings.setting` (meaning, unit,
  bounds); :func:`sapomdp.config.reference.config_reference` lists them for the docs.

``configs/paper.toml`` holds the paper's values (Table I, §III-A), which are also the defaults.
"""

from sapomdp.config.devices import (
    ControllerAxis,
    ControllerButton,
    GamepadConfig,
    SpaceMouseAxis,
    SpaceMouseConfig,
    TeleopConfig,
    TerminalKeys,
)
from sapomdp.config.loading import CONFIG_FILE, load, read_run_config
from sapomdp.config.sa_config import SAConfig
from sapomdp.config.sections import (
    ArbitrationConfig,
    ArmKind,
    AssistFrom,
    BeliefConfig,
    EpisodeConfig,
    GoalPoints,
    GraspValue,
    Likelihood,
    ModelConfig,
    ObjectModel,
    OperatorConfig,
    OperatorKind,
    PlannerBackend,
    PlannerConfig,
    PlannerKind,
    Prior,
    RobotConfig,
    RobotGrasp,
    RobotName,
    Rollout,
    SceneConfig,
    SceneObject,
    Silence,
    Space,
    steps_of,
)
from sapomdp.config.tables import config_from_mapping, config_keys, config_to_json

__all__ = [
    "CONFIG_FILE",
    "ArbitrationConfig",
    "ArmKind",
    "AssistFrom",
    "BeliefConfig",
    "ControllerAxis",
    "ControllerButton",
    "EpisodeConfig",
    "GamepadConfig",
    "GoalPoints",
    "GraspValue",
    "Likelihood",
    "ModelConfig",
    "ObjectModel",
    "OperatorConfig",
    "OperatorKind",
    "PlannerBackend",
    "PlannerConfig",
    "PlannerKind",
    "Prior",
    "RobotConfig",
    "RobotGrasp",
    "RobotName",
    "Rollout",
    "SAConfig",
    "SceneConfig",
    "SceneObject",
    "Silence",
    "Space",
    "SpaceMouseAxis",
    "SpaceMouseConfig",
    "TeleopConfig",
    "TerminalKeys",
    "config_from_mapping",
    "config_keys",
    "config_to_json",
    "load",
    "read_run_config",
    "steps_of",
]
