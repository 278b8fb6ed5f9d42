"""The sections of a run's configuration: scene, robot, model, belief, operator, planner,
arbitration, episode (the teleop devices are in :mod:`sapomdp.config.devices`).

Each section is a frozen dataclass whose keys are :func:`~sapomdp.config.settings.setting`
fields (meaning, unit and bounds written once, next to the default) and whose ``check`` holds
the rules between its own keys. Positions are in the SAPOMDP workspace frame, in m.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import ClassVar

from sapomdp.config.settings import Section, parse_bounds, require, setting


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


class GoalPoints(StrEnum):
    """Where the planners' goal points come from during an episode (docs/moving-goals.md)."""

    #: the objects' live poses, every control step (the simulated arm's bodies, the ROS node's
    #: object topic): a pushed object is planned for where it is, and on the ROS node objects
    #: may appear and vanish
    FOLLOW = "follow"
    #: the configured ``scene.objects`` positions, whatever happens to the objects
    CONFIGURED = "configured"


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


class GraspValue(StrEnum):
    """What POMCP's decision takes as the value of its own ``grasp`` at the root."""

    #: the mean return of the simulations that tried it (noisy: each drew one goal)
    SAMPLED = "sampled"
    #: with ``model.robot_grasp = "final"`` and an object within reach, the exact
    #: ``b(o)·R − (1 − b(o))·P`` of the root belief (docs/planning-pays.md); else sampled
    EXACT = "exact"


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
    ROBOSUITE = (
        "robosuite"  #: a robosuite arm in MuJoCo (``robot.name``; sapomdp.robot.robosuite_arm)
    )


class RobotName(StrEnum):
    """The robosuite single arms the ``robosuite`` backend drives, each with its default gripper."""

    SAWYER = "Sawyer"  #: Rethink Sawyer, Rethink two-finger gripper
    PANDA = "Panda"  #: Franka Emika Panda, Panda gripper
    UR5E = "UR5e"  #: Universal Robots UR5e, Robotiq 2F-85
    KINOVA3 = "Kinova3"  #: Kinova Gen3, Robotiq 2F-85
    IIWA = "IIWA"  #: KUKA LBR iiwa 7, Robotiq 2F-140
    JACO = "Jaco"  #: Kinova JACO 2 (j2s7s300), JACO three-finger hand


class ObjectModel(StrEnum):
    """Where an object's model comes from: the shipped kitchen objects, robosuite's object
    library, or a file (``scene.objects[].file``)."""

    AUTO = "auto"  #: by name: a name containing bowl, spoon or lemon gets that model, else a cube
    BOWL = "bowl"
    SPOON = "spoon"
    LEMON = "lemon"
    CUBE = "cube"  #: a 4 cm grey cube
    BREAD = "bread"  #: robosuite's object library from here on
    CAN = "can"
    MILK = "milk"
    CEREAL = "cereal"
    BOTTLE = "bottle"
    FILE = "file"  #: the MJCF (.xml) or mesh (.obj, .stl) in ``file``


#: File types an object's ``file`` may be: MJCF, and the meshes MuJoCo loads.
OBJECT_FILE_SUFFIXES = (".xml", ".obj", ".stl")


#: Upper bounds on sizes that would otherwise exhaust memory or time (one-line errors).
MAX_SIMULATIONS = 1_000_000  # POMCP tree: ~250 B per node for 3 objects in 3D
MAX_TIMED_SIMULATIONS = 1_000_000_000  # with a time budget, which then bounds the tree
MAX_DEPTH = 10_000
MAX_SECONDS = 3600.0
MIN_PBVI_RESOLUTION = 0.005  # m; the grid's cell count grows with its cube
MAX_PBVI_MARGIN = 0.5  # m
MAX_PBVI_BELIEFS = 10_000
MAX_PBVI_ITERATIONS = 100_000
MAX_OBJECTS = 10_000  # belief updates are measured up to 10 000 goals
MAX_EPISODE_STEPS = 1_000_000
MAX_SEED = 2**63 - 1
MAX_REACTION_S = 5.0  # reaction delay and hold time; the planner's state keeps delay/dt positions

_REACTION = f"[0, {MAX_REACTION_S}]"


def steps_of(seconds: float, dt: float) -> int:
    """A duration (s) as a whole number of control steps of ``dt`` s (rounded)."""
    return round(seconds / dt)


def _inside(point: tuple[float, ...], low: tuple[float, ...], high: tuple[float, ...]) -> bool:
    return all(lo <= x <= hi for x, lo, hi in zip(point, low, high, strict=True))


@dataclass(frozen=True)
class SceneObject:
    """An object on the table (one ``[[scene.objects]]`` table)."""

    name: str = setting(doc="The object's name, unique in the scene (goals name objects).")
    position: tuple[float, float, float] = setting(
        doc="The object's centre in the workspace frame.", unit="m"
    )
    model: ObjectModel = setting(
        ObjectModel.AUTO,
        doc="The object's model on the robosuite backend: shipped, robosuite's library, or file.",
    )
    file: str = setting(
        "",
        doc="MJCF (.xml) or mesh (.obj, .stl) of the object, relative to the working directory; "
        'sets model = "file".',
    )
    scale: float = setting(
        1.0, doc="Uniform scale of the model (library and file models).", bounds="(0, 10]"
    )
    mass: float = setting(
        0.0,
        doc="The object's mass; 0 = the model's own (library and file models).",
        unit="kg",
        bounds="[0, 5]",
    )
    grasp_height: float = setting(
        0.0,
        doc="Height above the object's bottom where the finger pads' lower edges close; 0 = the "
        "model's own (library and file models).",
        unit="m",
        bounds="[0, 1]",
    )

    @property
    def source(self) -> ObjectModel:
        """The model actually used: ``file`` when a file is given, else ``model``."""
        return ObjectModel.FILE if self.file else self.model

    def check(self) -> None:
        """``model``, ``file`` and the bounds of ``scale``, ``mass`` and ``grasp_height``."""
        where = f"scene.objects: {self.name!r}"
        require(
            not self.file or self.model in (ObjectModel.AUTO, ObjectModel.FILE),
            f'{where}: file = {self.file!r} and model = "{self.model}" contradict each other; '
            'give file with model = "file" (or no model)',
        )
        require(
            self.model is not ObjectModel.FILE or bool(self.file),
            f'{where}: model = "file" needs file = a .xml, .obj or .stl path',
        )
        if self.file:
            path = Path(self.file)
            require(
                path.suffix.lower() in OBJECT_FILE_SUFFIXES,
                f"{where}: file = {self.file!r} must be an MJCF (.xml) or a mesh (.obj, .stl)",
            )
            require(path.is_file(), f"{where}: file = {self.file!r} does not exist")
        for name in ("scale", "mass", "grasp_height"):
            field = next(f for f in dataclasses.fields(self) if f.name == name)
            interval = parse_bounds(field.metadata["bounds"])
            value = getattr(self, name)
            unit = field.metadata.get("unit", "")
            require(
                interval.contains(value),
                f"{where}: {name} = {value} must be {interval.requirement()}"
                + (f" {unit}" if unit else "")
                + (" (0 = the model's own)" if name != "scale" else ""),
            )


_PAPER_OBJECTS = (
    SceneObject("bowl", (0.62, -0.15, 0.83)),
    SceneObject("spoon", (0.48, 0.20, 0.81)),
    SceneObject("lemon", (0.70, 0.16, 0.83)),
)


@dataclass(frozen=True)
class SceneConfig(Section):
    """The table: workspace box, the arm's start, the objects and the robot's default goal."""

    KEY: ClassVar[str] = "scene"

    workspace_low: tuple[float, float, float] = setting(
        (0.0, -1.0, 0.0), doc="Lower corner of the workspace box (§III-A).", unit="m"
    )
    workspace_high: tuple[float, float, float] = setting(
        (2.0, 1.0, 2.0), doc="Upper corner of the workspace box (§III-A).", unit="m"
    )
    obstacles: tuple[tuple[float, float, float], ...] = setting(
        (), doc="Static obstacles; none are supported, so this must stay empty (§III-A)."
    )
    space: Space = setting(Space.THREE_D, doc="The space the end effector moves in.")
    ee_start: tuple[float, float, float] = setting(
        (0.50, 0.0, 1.00), doc="The end effector's position at the start of an episode.", unit="m"
    )
    hover_height: float = setting(
        0.05,
        doc="A goal point is its object's position raised by this height.",
        unit="m",
        bounds="[0, inf)",
    )
    default_goal: str = setting(
        "bowl", doc="The object the robot's prior favours (Table I); one of the objects' names."
    )
    goal_points: GoalPoints = setting(
        GoalPoints.FOLLOW,
        doc="Where the goal points come from during an episode: the objects' live poses "
        "(follow) or the configured positions.",
    )
    follow_tolerance: float = setting(
        0.01,
        doc="With goal_points = follow, an object's goal point moves to its live pose once the "
        "object is this far from the point in use (smaller motions, e.g. settling, are ignored).",
        unit="m",
        bounds="[0, 1]",
    )
    objects: tuple[SceneObject, ...] = setting(
        _PAPER_OBJECTS,
        doc="The objects on the table (``[[scene.objects]]``, each a name and a position); "
        f"1 to {MAX_OBJECTS}, inside the workspace.",
    )

    @property
    def object_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects)

    def check(self) -> None:
        low, high = self.workspace_low, self.workspace_high
        require(
            all(lo < hi for lo, hi in zip(low, high, strict=True)),
            f"scene.workspace_low = {list(low)} must be below scene.workspace_high = {list(high)}",
        )
        require(not self.obstacles, "scene.obstacles: static obstacles are not supported; use []")
        require(
            len(self.objects) > 0, "scene.objects is empty; give at least one [[scene.objects]]"
        )
        require(
            len(self.objects) <= MAX_OBJECTS,
            f"scene.objects: {len(self.objects)} objects; at most {MAX_OBJECTS} are supported",
        )
        names = list(self.object_names)
        dupes = sorted({n for n in names if names.count(n) > 1})
        require(
            not dupes, f"scene.objects: duplicate object name {dupes[:1]}; names must be unique"
        )
        for obj in self.objects:
            require(bool(obj.name.strip()), "scene.objects: an object has an empty name")
            obj.check()
            require(
                _inside(obj.position, low, high),
                f"scene.objects: {obj.name!r} at {list(obj.position)} is outside the workspace "
                f"{list(low)}..{list(high)} m",
            )
        require(
            _inside(self.ee_start, low, high),
            f"scene.ee_start = {list(self.ee_start)} is outside the workspace",
        )
        require(
            self.default_goal in names,
            f"scene.default_goal = {self.default_goal!r} is not an object; choose one of {names}",
        )


@dataclass(frozen=True)
class RobotConfig(Section):
    """The arm of the robosuite backend."""

    KEY: ClassVar[str] = "robot"

    name: RobotName = setting(
        RobotName.SAWYER,
        doc="The robosuite arm (with its default gripper) of the robosuite backend.",
    )


@dataclass(frozen=True)
class ModelConfig(Section):
    """The planners' SAPOMDP model: time step, motion, rewards and the operator model."""

    KEY: ClassVar[str] = "model"

    discount: float = setting(
        0.7, doc="γ, the planners' discount per step (Table I).", bounds="(0, 1)"
    )
    dt: float = setting(0.1, doc="Δt, the control step (§III-A).", unit="s", bounds="(0, inf)")
    step_size: float = setting(
        0.01, doc="The end effector's displacement per robot action.", unit="m", bounds="(0, inf)"
    )
    goal_threshold: float = setting(
        0.02,
        doc="Distance to a goal point within which the object is reached (Table I).",
        unit="m",
        bounds="(0, inf)",
    )
    goal_reward: float = setting(
        10.0, doc="Reward for grasping the operator's goal.", bounds="[0, inf)"
    )
    wrong_goal_penalty: float = setting(
        20.0,
        doc=(
            "Cost of grasping another object than the operator's goal (twice the reward: the"
            " person must undo a wrong grasp; docs/planning-pays.md §8)."
        ),
        bounds="[0, inf)",
    )
    step_cost: float = setting(0.1, doc="Cost of every step.", bounds="[0, inf)")
    progress_reward: float = setting(
        50.0,
        doc="Shaping reward per m of progress toward the goal (dense: γ = 0.7 hides a far goal).",
        bounds="[0, inf)",
    )
    goal_switch_probability: float = setting(
        0.001, doc="Chance per step that the operator changes their goal.", bounds="[0, 1)"
    )
    input_probability: float = setting(
        0.5,
        doc="The planners' model: chance the operator presses a key on a step.",
        bounds="[0, 1]",
    )
    robot_grasp: RobotGrasp = setting(
        RobotGrasp.FINAL,
        doc="The planners' model of the robot's grasp: cancelled by a key pressed at the same "
        "step (vetoable) or not (final).",
    )
    prior: Prior = setting(Prior.DEFAULT, doc="The goal prior of the belief and the planners.")
    default_goal_prior: float = setting(
        0.6,
        doc="With prior = default: the prior probability of scene.default_goal.",
        bounds="(0, 1)",
    )


@dataclass(frozen=True)
class BeliefConfig(Section):
    """The goal belief: the intent likelihood and the observation model of silence."""

    KEY: ClassVar[str] = "belief"

    likelihood: Likelihood = setting(
        Likelihood.PROGRESS, doc="The intent likelihood of an operator input."
    )
    temperature: float = setting(
        0.01,
        doc="β, the likelihood's Boltzmann temperature (Table I).",
        unit="m",
        bounds="(0, inf)",
    )
    inconsistency_prior: float = setting(
        0.1,
        doc="Prior probability that the operator presses keys at random (progress likelihood).",
        bounds="[0, 1)",
    )
    silence: Silence = setting(
        Silence.ADAPTIVE,
        doc="The observation model of a step without input, in the filter and the planners' model.",
    )
    silence_delay: float = setting(
        0.2,
        doc="Reactive silence: the operator's assumed reaction delay (rounded to steps of dt).",
        unit="s",
        bounds=_REACTION,
    )
    silence_tolerance: float = setting(
        0.5,
        doc="Reactive silence: progress per step toward a goal, as a fraction of "
        "model.step_size, below which the operator is taken to be dissatisfied.",
        bounds="(0, 1]",
    )
    press_when_stalled: float = setting(
        0.9,
        doc="Reactive silence: P(press) when the motion seen stalls or strays (or at the goal).",
        bounds="(0, 1)",
    )
    press_when_progressing: float = setting(
        0.1,
        doc="Reactive silence: P(press) when the motion seen makes progress toward the goal; "
        "below press_when_stalled.",
        bounds="(0, 1)",
    )
    reactive_prior: float = setting(
        0.5,
        doc="Adaptive silence: prior probability that a consistent operator is reactive (the "
        "rest press open-loop); the inconsistent kind keeps inconsistency_prior.",
        bounds="[0, 1]",
    )
    silence_hold: float = setting(
        0.2,
        doc="Adaptive silence: a pressed key is held at least this long (rounded to steps of dt); "
        "the same key again within it is the same press, which says nothing about when the "
        "operator presses, so it leaves the operator's kind where it was (0: every step counts).",
        unit="s",
        bounds=_REACTION,
    )
    fast_switch_probability: float = setting(
        0.0,
        doc="A second goal-switch rate per step the filter weighs against "
        "model.goal_switch_probability by how well each predicts the operator's inputs "
        "(0: none, the model's rate alone).",
        bounds="[0, 1)",
    )
    fast_switch_prior: float = setting(
        0.5,
        doc="With fast_switch_probability > 0: prior probability that the operator switches "
        "goals at that rate.",
        bounds="(0, 1)",
    )

    def check(self) -> None:
        require(
            self.press_when_progressing < self.press_when_stalled,
            f"belief.press_when_progressing = {self.press_when_progressing} must be below "
            f"belief.press_when_stalled = {self.press_when_stalled}",
        )


#: The operator kinds that steer toward a goal, and those that also switch from an initial one.
GOAL_DIRECTED = (
    OperatorKind.RATIONAL,
    OperatorKind.SWITCHING,
    OperatorKind.REACTIVE,
    OperatorKind.CORRECTIVE,
)
SWITCHING_KINDS = (OperatorKind.SWITCHING, OperatorKind.REACTIVE, OperatorKind.CORRECTIVE)


@dataclass(frozen=True)
class OperatorConfig(Section):
    """The simulated operator of demos, sweeps and the Gymnasium environments."""

    KEY: ClassVar[str] = "operator"

    kind: OperatorKind = setting(OperatorKind.SWITCHING, doc="How the simulated operator behaves.")
    goal: str = setting("lemon", doc="The object the operator wants (after a switch).")
    initial_goal: str = setting(
        "bowl", doc="Switching, reactive, corrective: the operator's goal before the switch."
    )
    switch_step: int = setting(
        6,
        doc="Switching, reactive, corrective: the step at which the operator changes goal (>= 0).",
    )
    press_probability: float = setting(
        0.8, doc="Chance that the operator presses a key on a step.", bounds="[0, 1]"
    )
    rationality: float = setting(
        0.004,
        doc="The simulated operator's Boltzmann temperature (smaller: sharper).",
        unit="m",
        bounds="(0, inf)",
    )
    reaction_delay: float = setting(
        0.2,
        doc="Reactive, corrective: the motion the operator reacts to is this old "
        "(rounded to steps of dt).",
        unit="s",
        bounds=_REACTION,
    )
    hold_time: float = setting(
        0.2,
        doc="Reactive, corrective: a pressed key is held at least this long (at least one step).",
        unit="s",
        bounds=_REACTION,
    )
    progress_tolerance: float = setting(
        0.5,
        doc="Reactive, corrective: progress per step toward the goal, as a fraction of "
        "model.step_size, that satisfies the operator (below it they press).",
        bounds="(0, 1]",
    )

    def check(self) -> None:
        if self.kind in SWITCHING_KINDS:
            require(
                self.switch_step >= 0, f"operator.switch_step = {self.switch_step} must be >= 0"
            )


@dataclass(frozen=True)
class PlannerConfig(Section):
    """The assistance planner and its budget."""

    KEY: ClassVar[str] = "planner"

    kind: PlannerKind = setting(PlannerKind.POMCP, doc="The assistance planner.")
    max_depth: int = setting(
        100, doc="The planners' maximum search depth (Table I).", bounds=f"[1, {MAX_DEPTH}]"
    )
    budget_simulations: int = setting(
        1000,
        doc="POMCP simulations per decision (numba: ~5 ms per 1000; over 10 000 fit in one "
        f"Δt); at most {MAX_SIMULATIONS} without a time budget (the tree grows a node per "
        "simulation).",
        bounds=f"[1, {MAX_TIMED_SIMULATIONS}]",
    )
    budget_seconds: float = setting(
        0.0,
        doc="Time cap per decision; 0 = no cap (keeps runs reproducible).",
        unit="s",
        bounds=f"[0, {MAX_SECONDS}]",
    )
    exploration_constant: float = setting(5.0, doc="POMCP's UCB1 constant c.", bounds="[0, inf)")
    rollout: Rollout = setting(Rollout.GREEDY, doc="POMCP's rollout policy.")
    grasp_value: GraspValue = setting(
        GraspValue.EXACT,
        doc="POMCP: the root grasp's value its decision uses (the search is the same).",
    )
    backend: PlannerBackend = setting(
        PlannerBackend.NUMBA,
        doc="How POMCP runs: compiled, or the Python reference (~600 simulations/s: lower the "
        "budget).",
    )
    pbvi_resolution: float = setting(
        0.02,
        doc="PBVI: spacing of its workspace grid.",
        unit="m",
        bounds=f"[{MIN_PBVI_RESOLUTION}, inf)",
    )
    pbvi_margin: float = setting(
        0.04,
        doc="PBVI: padding of the grid around the start and the goal points.",
        unit="m",
        bounds=f"[0, {MAX_PBVI_MARGIN}]",
    )
    pbvi_beliefs: int = setting(
        12,
        doc="PBVI: cap on belief points (the corners and the centre are always kept).",
        bounds=f"[1, {MAX_PBVI_BELIEFS}]",
    )
    pbvi_iterations: int = setting(
        200,
        doc="PBVI: cap on backup sweeps of the offline solve (it also stops once V changes by "
        "less than 1e-3); a sweep count, so the same seed gives the same policy on any machine.",
        bounds=f"[1, {MAX_PBVI_ITERATIONS}]",
    )
    pbvi_time_s: float = setting(
        0.0,
        doc="PBVI: optional wall-clock cap on the offline solve (0: none). A cap that binds "
        "makes the policy, and so the episode, depend on the machine's speed and load.",
        unit="s",
        bounds=f"[0, {MAX_SECONDS}]",
    )

    def check(self) -> None:
        require(
            self.budget_seconds > 0 or self.budget_simulations <= MAX_SIMULATIONS,
            f"planner.budget_simulations = {self.budget_simulations} must be in "
            f"[1, {MAX_SIMULATIONS}] (or up to {MAX_TIMED_SIMULATIONS} with "
            "planner.budget_seconds > 0): the search tree grows by a node per simulation",
        )


@dataclass(frozen=True)
class ArbitrationConfig(Section):
    """How the operator's and the robot's actions are combined."""

    KEY: ClassVar[str] = "arbitration"

    weight: float = setting(
        0.3, doc="α, the share of the robot's action while the operator presses.", bounds="[0, 1]"
    )
    assist_from: AssistFrom = setting(
        AssistFrom.START, doc="When the robot starts to act on its own in an episode."
    )


@dataclass(frozen=True)
class EpisodeConfig(Section):
    """One episode: its length, its seed (every random stream derives from it) and the arm."""

    KEY: ClassVar[str] = "episode"

    max_steps: int = setting(
        300, doc="Control steps before the episode ends.", bounds=f"[1, {MAX_EPISODE_STEPS}]"
    )
    seed: int = setting(
        0,
        doc="The episode's seed: the planner's, the operator's and a family's layout streams.",
        bounds=f"[0, {MAX_SEED}]",
    )
    backend: ArmKind = setting(ArmKind.ROBOSUITE, doc="The arm the episode runs on.")
