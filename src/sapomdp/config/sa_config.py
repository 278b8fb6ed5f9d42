"""The whole configuration of a run, :class:`SAConfig`: its sections and the rules across them."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from sapomdp.config.devices import TeleopConfig
from sapomdp.config.sections import (
    GOAL_DIRECTED,
    SWITCHING_KINDS,
    ArbitrationConfig,
    BeliefConfig,
    EpisodeConfig,
    ModelConfig,
    OperatorConfig,
    PlannerConfig,
    RobotConfig,
    SceneConfig,
    Silence,
)
from sapomdp.config.settings import require, setting


@dataclass(frozen=True)
class SAConfig:
    """A whole run. Sections match the TOML tables; each checks its own keys when made, and
    :meth:`__post_init__` the few rules that involve two sections."""

    scene: SceneConfig = setting(
        factory=SceneConfig, doc="The table, the objects and the arm's start."
    )
    robot: RobotConfig = setting(factory=RobotConfig, doc="The arm of the robosuite backend.")
    model: ModelConfig = setting(factory=ModelConfig, doc="The planners' SAPOMDP model.")
    belief: BeliefConfig = setting(factory=BeliefConfig, doc="The goal belief.")
    operator: OperatorConfig = setting(factory=OperatorConfig, doc="The simulated operator.")
    planner: PlannerConfig = setting(factory=PlannerConfig, doc="The assistance planner.")
    arbitration: ArbitrationConfig = setting(
        factory=ArbitrationConfig, doc="How the operator's and the robot's actions combine."
    )
    episode: EpisodeConfig = setting(factory=EpisodeConfig, doc="Length, seed and arm.")
    teleop: TeleopConfig = setting(factory=TeleopConfig, doc="A person at the controls.")

    def __post_init__(self) -> None:
        names = list(self.object_names)
        m, b, o = self.model, self.belief, self.operator
        if b.silence is Silence.ADAPTIVE:
            require(
                0 < m.input_probability < 1,
                f"model.input_probability = {m.input_probability} must be in (0, 1) with "
                'belief.silence = "adaptive" (the open-loop kind presses at this rate)',
            )
        if o.kind in GOAL_DIRECTED:
            require(o.goal in names, f"operator.goal = {o.goal!r} is not an object; one of {names}")
        if o.kind in SWITCHING_KINDS:
            require(
                o.initial_goal in names,
                f"operator.initial_goal = {o.initial_goal!r} is not an object; one of {names}",
            )

    @property
    def object_names(self) -> tuple[str, ...]:
        return self.scene.object_names

    def replace(self, **sections: Any) -> SAConfig:
        return dataclasses.replace(self, **sections)
