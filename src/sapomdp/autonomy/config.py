"""Configuration of a shared-autonomy run: typed, validated, loaded from TOML.

``configs/paper.toml`` holds the paper's values (Table I, §III-A). Every field below has a
documented default; :func:`load_config` reads a file, applies ``section.key=value`` overrides and
validates everything, raising :class:`~sapomdp.errors.UserError` with one line naming the key,
the value and what is allowed.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum, StrEnum
from pathlib import Path
from typing import Any, TypeVar, get_args, get_origin, get_type_hints

from sapomdp.autonomy.overrides import apply_overrides, parse_assignments
from sapomdp.errors import UserError


class Space(StrEnum):
    """``2d``: the end effector moves in x/y at ``ee_start``'s height; ``3d``: x/y/z."""

    TWO_D = "2d"
    THREE_D = "3d"


class Prior(StrEnum):
    DEFAULT = "default"  #: ``default_goal_prior`` on the default goal, the rest shared evenly
    UNIFORM = "uniform"


class Likelihood(StrEnum):
    SEED = "seed"  #: the paper's Boltzmann update on the achieved end-effector motion (§III-A)
    PROGRESS = "progress"  #: noisy-rational progress (legibility) model, Q − V form


class Silence(StrEnum):
    """What a step without operator input says about the goal (:mod:`sapomdp.autonomy.silence`)."""

    IGNORE = "ignore"  #: nothing: the operator presses at a fixed rate whatever the robot does
    #: "the robot is going my way": the operator presses when the motion they saw made too
    #: little progress toward their goal (a ``reactive`` / ``corrective`` operator)
    REACTIVE = "reactive"
    #: the robot infers which kind of operator it has, jointly with the goal: an open-loop
    #: presser (presses at ``model.input_probability`` whatever the robot does, as ``ignore``
    #: assumes), a reactive one (as ``reactive``), or an inconsistent one (random keys at the
    #: open-loop rate); the planners' model uses the same mixture
    ADAPTIVE = "adaptive"


class AssistFrom(StrEnum):
    """When the robot starts to act on its own in an episode."""

    START = "start"  #: from the first step: a silent start is assisted on the prior
    #: once the operator has first pressed, moved or asked to grasp: until then the robot
    #: holds still and grasps nothing (for people, who may not want the robot to move first)
    FIRST_INPUT = "first_input"


class OperatorKind(StrEnum):
    SILENT = "silent"
    RATIONAL = "rational"
    SWITCHING = "switching"
    INCONSISTENT = "inconsistent"
    #: presses (noisy-rational keys) only when the robot's motion makes too little progress
    REACTIVE = "reactive"
    #: as ``reactive``, but presses the key that best counters the robot's motion
    CORRECTIVE = "corrective"


class RobotGrasp(StrEnum):
    """How the planners' model treats the robot's own ``grasp`` (the loop always lets an input
    pressed at the same step cancel it)."""

    #: as the loop: a key pressed at the same step cancels the grasp, so the model counts on
    #: the operator's chance presses to catch a wrong grasp
    VETOABLE = "vetoable"
    #: the model counts on no rescue: within reach the robot's grasp happens whatever the
    #: operator presses (docs/planning-diagnosis.md)
    FINAL = "final"


class PlannerKind(StrEnum):
    POMCP = "pomcp"
    HINDSIGHT = "hindsight"
    BLEND = "blend"
    TELEOP = "teleop"
    PBVI = "pbvi"  #: point-based value iteration on a workspace grid (mixed observability)


class PlannerBackend(StrEnum):
    """How POMCP runs: compiled (the default) or the pure-Python reference. For the same seed
    and a simulation budget both choose the same actions; numba is ~100× faster."""

    NUMBA = "numba"
    PYTHON = "python"


class Rollout(StrEnum):
    GREEDY = "greedy"  #: step toward the sampled goal
    RANDOM = "random"


class ArmKind(StrEnum):
    KINEMATIC = "kinematic"
    ROBOSUITE = "robosuite"  #: robosuite's Sawyer in MuJoCo (sapomdp.robot.sawyer)


@dataclass(frozen=True)
class SceneObject:
    """An object on the table; ``position`` in the workspace frame, in m."""

    name: str
    position: tuple[float, float, float]


_PAPER_OBJECTS = (
    SceneObject("bowl", (0.62, -0.15, 0.83)),
    SceneObject("spoon", (0.48, 0.20, 0.81)),
    SceneObject("lemon", (0.70, 0.16, 0.83)),
)


@dataclass(frozen=True)
class SceneConfig:
    workspace_low: tuple[float, float, float] = (0.0, -1.0, 0.0)  #: m
    workspace_high: tuple[float, float, float] = (2.0, 1.0, 2.0)  #: m
    obstacles: tuple[tuple[float, float, float], ...] = ()  #: unsupported beyond "none"
    space: Space = Space.THREE_D
    ee_start: tuple[float, float, float] = (0.50, 0.0, 1.00)  #: m
    hover_height: float = 0.05  #: goal point = object position + this, m
    default_goal: str = "bowl"
    objects: tuple[SceneObject, ...] = _PAPER_OBJECTS


@dataclass(frozen=True)
class ModelConfig:
    discount: float = 0.7  #: γ, Table I
    dt: float = 0.1  #: Δt, s
    step_size: float = 0.01  #: displacement per robot action, m
    goal_threshold: float = 0.02  #: m, Table I
    goal_reward: float = 10.0
    wrong_goal_penalty: float = 10.0
    step_cost: float = 0.1
    progress_reward: float = 50.0  #: shaping reward per m of progress toward the goal
    goal_switch_probability: float = 0.001  #: per step
    input_probability: float = 0.5  #: the planner's model: chance the operator presses a key
    #: the planners' model of the robot's grasp: cancelled by a key at the same step or not
    robot_grasp: RobotGrasp = RobotGrasp.FINAL
    prior: Prior = Prior.DEFAULT
    default_goal_prior: float = 0.6


@dataclass(frozen=True)
class BeliefConfig:
    likelihood: Likelihood = Likelihood.PROGRESS
    temperature: float = 0.01  #: β, m (Table I)
    #: prior probability that the operator presses keys at random (progress likelihood only)
    inconsistency_prior: float = 0.1
    #: the observation model of silence, in the filter and in the planners' model
    silence: Silence = Silence.IGNORE
    #: ``reactive`` silence: the operator's assumed reaction delay, s (rounded to steps of dt)
    silence_delay: float = 0.2
    #: ``reactive`` silence: progress per step toward a goal, as a fraction of
    #: ``model.step_size``, below which the operator is taken to be dissatisfied
    silence_tolerance: float = 0.5
    #: ``reactive`` silence: P(press) when the motion seen stalls or strays (or at the goal)
    press_when_stalled: float = 0.9
    #: ``reactive`` silence: P(press) when the motion seen makes progress toward the goal
    press_when_progressing: float = 0.1
    #: ``adaptive`` silence: prior probability that a consistent operator is reactive (the
    #: rest: an open-loop presser); the inconsistent kind keeps ``inconsistency_prior``
    reactive_prior: float = 0.5
    #: ``adaptive`` silence: a pressed key is held at least this long, s (rounded to steps of
    #: dt); the same key again within it is the same press, which says nothing about *when* the
    #: operator presses, so it leaves the operator's kind where it was (0: every step counts)
    silence_hold: float = 0.2


@dataclass(frozen=True)
class OperatorConfig:
    kind: OperatorKind = OperatorKind.SWITCHING
    goal: str = "lemon"
    initial_goal: str = "bowl"
    switch_step: int = 6
    press_probability: float = 0.8
    rationality: float = 0.004  #: m; Boltzmann temperature of the simulated operator
    #: reactive / corrective: the motion the operator reacts to is this old, s (→ steps of dt)
    reaction_delay: float = 0.2
    #: reactive / corrective: once pressed, a key is held at least this long, s (≥ one step)
    hold_time: float = 0.2
    #: reactive / corrective: progress per step toward the goal, as a fraction of
    #: ``model.step_size``, that satisfies the operator (below it they press)
    progress_tolerance: float = 0.5


@dataclass(frozen=True)
class PlannerConfig:
    kind: PlannerKind = PlannerKind.POMCP
    max_depth: int = 100  #: Table I
    #: simulations per decision: 1000 take ~5 ms with the numba backend, so the Sawyer loop
    #: runs > 5× real time; over 10 000 fit in one Δt = 0.1 s (sapomdp bench)
    budget_simulations: int = 1000
    budget_seconds: float = 0.0  #: s per decision; 0 = no time cap (keeps runs reproducible)
    exploration_constant: float = 5.0
    rollout: Rollout = Rollout.GREEDY
    #: POMCP backend; "python" is the reference (~600 simulations/s: lower the budget)
    backend: PlannerBackend = PlannerBackend.NUMBA
    pbvi_resolution: float = 0.02  #: grid spacing for PBVI on the arm, m
    pbvi_margin: float = 0.04  #: PBVI grid: padding around the start and the goal points, m
    pbvi_beliefs: int = 12  #: PBVI: belief points cap (the N corners + centre always kept)
    pbvi_time_s: float = 30.0  #: PBVI: wall-clock cap on the offline solve, s


@dataclass(frozen=True)
class ArbitrationConfig:
    weight: float = 0.3  #: α, share of the robot's action while the operator presses
    assist_from: AssistFrom = AssistFrom.START


@dataclass(frozen=True)
class EpisodeConfig:
    max_steps: int = 300
    seed: int = 0
    backend: ArmKind = ArmKind.ROBOSUITE


@dataclass(frozen=True)
class TerminalKeys:
    """The keys of ``sapomdp teleop --input terminal``, one character each (``" "`` = Space)."""

    plus_x: str = "w"
    minus_x: str = "s"
    plus_y: str = "a"
    minus_y: str = "d"
    plus_z: str = "r"
    minus_z: str = "f"
    grasp: str = "g"
    assistance: str = " "
    reset: str = "x"
    help: str = "h"
    quit: str = "q"


class ControllerAxis(StrEnum):
    """An SDL game-controller axis (SDL's mapping names; sticks −1…1, triggers 0…1)."""

    LEFTX = "leftx"
    LEFTY = "lefty"
    RIGHTX = "rightx"
    RIGHTY = "righty"
    LEFTTRIGGER = "lefttrigger"
    RIGHTTRIGGER = "righttrigger"


class ControllerButton(StrEnum):
    """An SDL game-controller button (SDL's mapping names; ``a`` is the bottom face button)."""

    A = "a"
    B = "b"
    X = "x"
    Y = "y"
    BACK = "back"
    GUIDE = "guide"
    START = "start"
    LEFTSTICK = "leftstick"
    RIGHTSTICK = "rightstick"
    LEFTSHOULDER = "leftshoulder"
    RIGHTSHOULDER = "rightshoulder"
    DPUP = "dpup"
    DPDOWN = "dpdown"
    DPLEFT = "dpleft"
    DPRIGHT = "dpright"


@dataclass(frozen=True)
class GamepadConfig:
    """``sapomdp teleop --input gamepad`` (pygame's SDL2 game-controller API). Stick up is
    +x (away from the robot) and stick left +y (the robot's left), as on the keypad."""

    deadband: float = 0.15  #: share of full deflection read as rest (radial on the stick)
    max_speed_mps: float = 0.1  #: full deflection, m/s (the loop moves ≤ step_size per Δt)
    axis_x: ControllerAxis = ControllerAxis.LEFTY
    invert_x: bool = True  #: SDL reports stick up as negative
    axis_y: ControllerAxis = ControllerAxis.LEFTX
    invert_y: bool = True  #: SDL reports stick right as positive
    axis_plus_z: ControllerAxis = ControllerAxis.RIGHTTRIGGER
    axis_minus_z: ControllerAxis = ControllerAxis.LEFTTRIGGER
    button_grasp: ControllerButton = ControllerButton.A
    button_assistance: ControllerButton = ControllerButton.X
    button_reset: ControllerButton = ControllerButton.B
    button_help: ControllerButton = ControllerButton.BACK
    button_quit: ControllerButton = ControllerButton.START


class SpaceMouseAxis(StrEnum):
    """A translation axis of pyspacemouse's state (x right, y forward, z up; −1…1)."""

    X = "x"
    Y = "y"
    Z = "z"


@dataclass(frozen=True)
class SpaceMouseConfig:
    """``sapomdp teleop --input spacemouse`` (pyspacemouse): pushing the cap forward is +x,
    left +y, lifting it +z. Buttons are pyspacemouse's indices; -1 leaves an action unbound."""

    deadband: float = 0.1  #: share of full deflection read as rest, per axis
    max_speed_mps: float = 0.1  #: full deflection, m/s
    axis_x: SpaceMouseAxis = SpaceMouseAxis.Y
    invert_x: bool = False
    axis_y: SpaceMouseAxis = SpaceMouseAxis.X
    invert_y: bool = True  #: the cap pushed right is x > 0: the robot's right, −y
    axis_z: SpaceMouseAxis = SpaceMouseAxis.Z
    invert_z: bool = False
    button_grasp: int = 0  #: the left button
    button_assistance: int = 1  #: the right button
    button_reset: int = -1


@dataclass(frozen=True)
class TeleopConfig:
    hold_steps: int = 3  #: control steps one key press keeps its direction active
    terminal_keys: TerminalKeys = field(default_factory=TerminalKeys)
    gamepad: GamepadConfig = field(default_factory=GamepadConfig)
    spacemouse: SpaceMouseConfig = field(default_factory=SpaceMouseConfig)


@dataclass(frozen=True)
class SAConfig:
    """A whole run. Sections match the TOML tables."""

    scene: SceneConfig = field(default_factory=SceneConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    belief: BeliefConfig = field(default_factory=BeliefConfig)
    operator: OperatorConfig = field(default_factory=OperatorConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    arbitration: ArbitrationConfig = field(default_factory=ArbitrationConfig)
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    teleop: TeleopConfig = field(default_factory=TeleopConfig)

    @property
    def object_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.scene.objects)

    def replace(self, **sections: Any) -> SAConfig:
        return dataclasses.replace(self, **sections)


# ---------------------------------------------------------------------------------------------
# Loading: TOML tables -> dataclasses, with one-line errors.

T = TypeVar("T")


def _coerce(key: str, value: Any, annotation: Any) -> Any:
    origin = get_origin(annotation)
    if isinstance(annotation, type) and issubclass(annotation, Enum):
        allowed = [m.value for m in annotation]
        if value not in allowed:
            raise UserError(f"{key} = {value!r} is not one of {', '.join(map(repr, allowed))}")
        return annotation(value)
    if annotation is bool:
        if not isinstance(value, bool):
            raise UserError(f"{key} = {value!r} must be true or false")
        return value
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise UserError(f"{key} = {value!r} must be an integer")
        return value
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise UserError(f"{key} = {value!r} must be a number")
        if not math.isfinite(value):
            raise UserError(f"{key} = {value!r} must be finite (NaN and inf are not allowed)")
        return float(value)
    if annotation is str:
        if not isinstance(value, str):
            raise UserError(f"{key} = {value!r} must be a string")
        return value
    if origin is tuple:
        args = get_args(annotation)
        if not isinstance(value, list | tuple):
            raise UserError(f"{key} = {value!r} must be a list")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(f"{key}[{i}]", v, args[0]) for i, v in enumerate(value))
        if len(value) != len(args):
            raise UserError(f"{key} = {value!r} must have {len(args)} entries")
        return tuple(
            _coerce(f"{key}[{i}]", v, a) for i, (v, a) in enumerate(zip(value, args, strict=True))
        )
    if dataclasses.is_dataclass(annotation) and isinstance(annotation, type):
        if not isinstance(value, Mapping):
            raise UserError(f"{key} must be a table")
        return _build(annotation, value, key)
    raise TypeError(f"unsupported config annotation {annotation!r} for {key}")


def _build(cls: type[T], table: Mapping[str, Any], prefix: str) -> T:
    hints = get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
    unknown = sorted(set(table) - set(names))
    if unknown:
        where = f"[{prefix}]" if prefix else "the top level"
        raise UserError(
            f"unknown key {prefix + '.' if prefix else ''}{unknown[0]} in {where}; "
            f"valid keys: {', '.join(names)}"
        )
    kwargs = {
        name: _coerce(f"{prefix}.{name}" if prefix else name, table[name], hints[name])
        for name in names
        if name in table
    }
    return cls(**kwargs)


def config_keys() -> dict[str, tuple[str, ...]]:
    """The config's keys by section, ``{"planner": ("kind", "max_depth", ...), ...}``."""
    out: dict[str, tuple[str, ...]] = {}
    for section in dataclasses.fields(SAConfig):
        cls = section.default_factory
        out[section.name] = tuple(f.name for f in dataclasses.fields(cls))  # type: ignore[arg-type]
    return out


def config_from_mapping(raw: Mapping[str, Any]) -> SAConfig:
    """Build and validate an :class:`SAConfig` from nested tables (as read from TOML)."""
    config = _build(SAConfig, raw, "")
    validate(config)
    return config


def load_config(path: str | Path | None = None, overrides: Sequence[str] = ()) -> SAConfig:
    """Read ``path`` (TOML; ``None`` = all defaults), apply ``section.key=value`` overrides."""
    raw: dict[str, Any] = {}
    if path is not None:
        p = Path(path)
        try:
            raw = tomllib.loads(p.read_text())
        except FileNotFoundError:
            raise UserError(f"config file {p} does not exist") from None
        except tomllib.TOMLDecodeError as exc:
            raise UserError(f"config file {p} is not valid TOML: {exc}") from None
    raw = apply_overrides(raw, parse_assignments(overrides), config_keys(), "--set")
    return config_from_mapping(raw)


# ---------------------------------------------------------------------------------------------
# Semantic validation.


#: Upper bounds on sizes that would otherwise exhaust memory or time (one-line errors).
MAX_SIMULATIONS = 1_000_000  # POMCP tree: ~250 B per node for 3 objects in 3D
MAX_TIMED_SIMULATIONS = 1_000_000_000  # with a time budget, which then bounds the tree
MAX_DEPTH = 10_000
MAX_SECONDS = 3600.0
MIN_PBVI_RESOLUTION = 0.005  # m; the grid's cell count grows with its cube
MAX_PBVI_MARGIN = 0.5  # m
MAX_PBVI_BELIEFS = 10_000
MAX_OBJECTS = 10_000  # belief updates are measured up to 10 000 goals
MAX_EPISODE_STEPS = 1_000_000
MAX_SEED = 2**63 - 1
MAX_REACTION_S = 5.0  # reaction delay and hold time; the planner's state keeps delay/dt positions


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise UserError(message)


def validate(config: SAConfig) -> None:
    """Check cross-field constraints; raise :class:`UserError` naming the first violation."""
    s, m, b, o, p = config.scene, config.model, config.belief, config.operator, config.planner
    low, high = s.workspace_low, s.workspace_high
    _require(
        all(lo < hi for lo, hi in zip(low, high, strict=True)),
        f"scene.workspace_low = {list(low)} must be below scene.workspace_high = {list(high)}",
    )
    _require(not s.obstacles, "scene.obstacles: static obstacles are not supported; use []")
    _require(len(s.objects) > 0, "scene.objects is empty; give at least one [[scene.objects]]")
    _require(
        len(s.objects) <= MAX_OBJECTS,
        f"scene.objects: {len(s.objects)} objects; at most {MAX_OBJECTS} are supported",
    )
    names = [obj.name for obj in s.objects]
    dupes = sorted({n for n in names if names.count(n) > 1})
    _require(not dupes, f"scene.objects: duplicate object name {dupes[:1]}; names must be unique")
    for obj in s.objects:
        _require(bool(obj.name.strip()), "scene.objects: an object has an empty name")
        inside = all(lo <= x <= hi for x, lo, hi in zip(obj.position, low, high, strict=True))
        _require(
            inside,
            f"scene.objects: {obj.name!r} at {list(obj.position)} is outside the workspace "
            f"{list(low)}..{list(high)} m",
        )
    inside = all(lo <= x <= hi for x, lo, hi in zip(s.ee_start, low, high, strict=True))
    _require(inside, f"scene.ee_start = {list(s.ee_start)} is outside the workspace")
    _require(s.hover_height >= 0, f"scene.hover_height = {s.hover_height} must be >= 0 m")
    _require(
        s.default_goal in names,
        f"scene.default_goal = {s.default_goal!r} is not an object; choose one of {names}",
    )
    _require(0 < m.discount < 1, f"model.discount = {m.discount} must be in (0, 1)")
    _require(m.dt > 0, f"model.dt = {m.dt} must be > 0 s")
    _require(m.step_size > 0, f"model.step_size = {m.step_size} must be > 0 m")
    _require(m.goal_threshold > 0, f"model.goal_threshold = {m.goal_threshold} must be > 0 m")
    _require(m.step_cost >= 0, f"model.step_cost = {m.step_cost} must be >= 0")
    _require(m.goal_reward >= 0, f"model.goal_reward = {m.goal_reward} must be >= 0")
    _require(m.wrong_goal_penalty >= 0, f"model.wrong_goal_penalty = {m.wrong_goal_penalty} >= 0")
    _require(m.progress_reward >= 0, f"model.progress_reward = {m.progress_reward} must be >= 0")
    _require(
        0 <= m.goal_switch_probability < 1,
        f"model.goal_switch_probability = {m.goal_switch_probability} must be in [0, 1)",
    )
    _require(
        0 <= m.input_probability <= 1,
        f"model.input_probability = {m.input_probability} must be in [0, 1]",
    )
    _require(
        0 < m.default_goal_prior < 1,
        f"model.default_goal_prior = {m.default_goal_prior} must be in (0, 1)",
    )
    _require(b.temperature > 0, f"belief.temperature = {b.temperature} must be > 0 m")
    _require(
        0 <= b.inconsistency_prior < 1,
        f"belief.inconsistency_prior = {b.inconsistency_prior} must be in [0, 1)",
    )
    _require(
        0 <= b.reactive_prior <= 1,
        f"belief.reactive_prior = {b.reactive_prior} must be in [0, 1]",
    )
    if b.silence is Silence.ADAPTIVE:
        _require(
            0 < m.input_probability < 1,
            f"model.input_probability = {m.input_probability} must be in (0, 1) with "
            'belief.silence = "adaptive" (the open-loop kind presses at this rate)',
        )
        _require(
            p.kind is not PlannerKind.PBVI,
            'planner.kind = "pbvi" cannot plan with belief.silence = "adaptive": its grid '
            "model has no operator kind; choose pomcp, hindsight, blend or teleop, or "
            "silence ignore or reactive",
        )
    reacting = (OperatorKind.REACTIVE, OperatorKind.CORRECTIVE)
    if o.kind in (OperatorKind.RATIONAL, OperatorKind.SWITCHING, *reacting):
        _require(o.goal in names, f"operator.goal = {o.goal!r} is not an object; one of {names}")
    if o.kind in (OperatorKind.SWITCHING, *reacting):
        _require(
            o.initial_goal in names,
            f"operator.initial_goal = {o.initial_goal!r} is not an object; one of {names}",
        )
        _require(o.switch_step >= 0, f"operator.switch_step = {o.switch_step} must be >= 0")
    _require(
        0 <= o.press_probability <= 1,
        f"operator.press_probability = {o.press_probability} must be in [0, 1]",
    )
    _require(o.rationality > 0, f"operator.rationality = {o.rationality} must be > 0 m")
    _validate_reaction(config)
    _require(
        1 <= p.max_depth <= MAX_DEPTH,
        f"planner.max_depth = {p.max_depth} must be in [1, {MAX_DEPTH}] steps",
    )
    # The tree grows by a node per simulation; a time budget caps it too.
    most = MAX_SIMULATIONS if p.budget_seconds == 0 else MAX_TIMED_SIMULATIONS
    _require(
        1 <= p.budget_simulations <= most,
        f"planner.budget_simulations = {p.budget_simulations} must be in [1, {MAX_SIMULATIONS}] "
        f"(or up to {MAX_TIMED_SIMULATIONS} with planner.budget_seconds > 0): the search tree "
        "grows by a node per simulation",
    )
    _require(
        0 <= p.budget_seconds <= MAX_SECONDS,
        f"planner.budget_seconds = {p.budget_seconds} must be in [0, {MAX_SECONDS}] s",
    )
    _require(
        p.exploration_constant >= 0,
        f"planner.exploration_constant = {p.exploration_constant} must be >= 0",
    )
    _require(
        p.pbvi_resolution >= MIN_PBVI_RESOLUTION,
        f"planner.pbvi_resolution = {p.pbvi_resolution} must be >= {MIN_PBVI_RESOLUTION} m",
    )
    _require(
        0 <= p.pbvi_margin <= MAX_PBVI_MARGIN,
        f"planner.pbvi_margin = {p.pbvi_margin} must be in [0, {MAX_PBVI_MARGIN}] m",
    )
    _require(
        1 <= p.pbvi_beliefs <= MAX_PBVI_BELIEFS,
        f"planner.pbvi_beliefs = {p.pbvi_beliefs} must be in [1, {MAX_PBVI_BELIEFS}]",
    )
    _require(
        0 < p.pbvi_time_s <= MAX_SECONDS,
        f"planner.pbvi_time_s = {p.pbvi_time_s} must be in (0, {MAX_SECONDS}] s",
    )
    w = config.arbitration.weight
    _require(0 <= w <= 1, f"arbitration.weight = {w} must be in [0, 1]")
    _validate_teleop(config.teleop)
    steps = config.episode.max_steps
    _require(
        1 <= steps <= MAX_EPISODE_STEPS,
        f"episode.max_steps = {steps} must be in [1, {MAX_EPISODE_STEPS}]",
    )
    seed = config.episode.seed
    _require(0 <= seed <= MAX_SEED, f"episode.seed = {seed} must be in [0, 2**63 - 1]")


def _validate_reaction(config: SAConfig) -> None:
    """The reactive operator's and the reactive silence model's parameters."""
    o, b = config.operator, config.belief
    for key, value in (
        ("operator.reaction_delay", o.reaction_delay),
        ("operator.hold_time", o.hold_time),
        ("belief.silence_delay", b.silence_delay),
        ("belief.silence_hold", b.silence_hold),
    ):
        _require(
            0 <= value <= MAX_REACTION_S, f"{key} = {value} must be in [0, {MAX_REACTION_S}] s"
        )
    for key, value in (
        ("operator.progress_tolerance", o.progress_tolerance),
        ("belief.silence_tolerance", b.silence_tolerance),
    ):
        _require(0 < value <= 1, f"{key} = {value} must be in (0, 1] (fraction of model.step_size)")
    for key, value in (
        ("belief.press_when_stalled", b.press_when_stalled),
        ("belief.press_when_progressing", b.press_when_progressing),
    ):
        _require(0 < value < 1, f"{key} = {value} must be in (0, 1) (log-likelihoods stay finite)")
    _require(
        b.press_when_progressing < b.press_when_stalled,
        f"belief.press_when_progressing = {b.press_when_progressing} must be below "
        f"belief.press_when_stalled = {b.press_when_stalled}",
    )


def steps_of(seconds: float, dt: float) -> int:
    """A duration (s) as a whole number of control steps of ``dt`` s (rounded)."""
    return round(seconds / dt)


#: Fastest device command, m/s (the loop moves at most ``step_size`` per Δt anyway).
MAX_DEVICE_SPEED_MPS = 10.0
#: pyspacemouse reports at most this many buttons.
MAX_SPACEMOUSE_BUTTONS = 32


def _validate_devices(t: TeleopConfig) -> None:
    """``[teleop.gamepad]`` and ``[teleop.spacemouse]``: deadbands, speeds, distinct mappings."""
    for section in ("gamepad", "spacemouse"):
        device = getattr(t, section)
        _require(
            0 <= device.deadband < 1,
            f"teleop.{section}.deadband = {device.deadband} must be in [0, 1)",
        )
        _require(
            0 < device.max_speed_mps <= MAX_DEVICE_SPEED_MPS,
            f"teleop.{section}.max_speed_mps = {device.max_speed_mps} must be in "
            f"(0, {MAX_DEVICE_SPEED_MPS}] m/s",
        )
    g, m = t.gamepad, t.spacemouse
    for name, button in _fields(m, "button_").items():
        _require(
            -1 <= button < MAX_SPACEMOUSE_BUTTONS,
            f"teleop.spacemouse.{name} = {button} must be -1 (unbound) or a button in "
            f"[0, {MAX_SPACEMOUSE_BUTTONS - 1}]",
        )
    _require_distinct("teleop.gamepad", _fields(g, "axis_"), "axis")
    _require_distinct("teleop.gamepad", _fields(g, "button_"), "button")
    _require_distinct("teleop.spacemouse", _fields(m, "axis_"), "axis")
    _require_distinct("teleop.spacemouse", _fields(m, "button_"), "action", unbound=-1)


def _fields(section: Any, prefix: str) -> dict[str, Any]:
    """The fields of a config dataclass whose names start with ``prefix``, by name."""
    return {
        f.name: getattr(section, f.name)
        for f in dataclasses.fields(section)
        if f.name.startswith(prefix)
    }


def _require_distinct(
    where: str, mapping: Mapping[str, Any], kind: str, unbound: object = None
) -> None:
    """Each value of ``mapping`` (other than ``unbound``) belongs to one name only."""
    for name, value in mapping.items():
        first = next(n for n, v in mapping.items() if v == value)
        shown = value.value if isinstance(value, Enum) else value
        _require(
            value == unbound or first == name,
            f"{where}.{name} = {shown!r} is already {first}; every {kind} needs its own",
        )


def _validate_teleop(t: TeleopConfig) -> None:
    _require(1 <= t.hold_steps <= 100, f"teleop.hold_steps = {t.hold_steps} must be in [1, 100]")
    _validate_devices(t)
    keys = dataclasses.asdict(t.terminal_keys)
    for name, key in keys.items():
        _require(
            len(key) == 1 and key.isprintable(),
            f"teleop.terminal_keys.{name} = {key!r} must be one printable character",
        )
    for name, key in keys.items():
        first = next(n for n, k in keys.items() if k == key)
        _require(
            first == name,
            f"teleop.terminal_keys.{name} = {key!r} is already the key of {first}; "
            "every action needs its own key",
        )
