"""The shared-autonomy POMDP (SAPOMDP, §III-A of the paper).

``SharedAutonomyPOMDP.from_objects(objects)`` maps a collection of objects to
``(E, N, γ, Δt)``: the environment ``E`` (workspace box, no obstacles, one goal point per
object), the number of goals, the discount and the time step.

- State ``(ee, g)``: end-effector position (observed, workspace frame, m) and the operator's goal
  index ``g`` (hidden).
- Actions: ``stay``, a step of ``step_size`` m along ±x, ±y (±z in 3D), or ``grasp``.
- Observations: the operator's input: ``none``, one of the directions, or ``grasp`` (a grasp
  request). The planner's operator model presses with ``input_probability``: ``grasp`` when the
  end effector is within ``goal_threshold`` of ``g``'s goal point, otherwise a key chosen by
  noisy-rational progress toward ``g`` (the same model as
  :class:`~sapomdp.autonomy.likelihood.ProgressLikelihood`). With ``belief.silence = "reactive"``
  the press probability depends instead on the motion the operator saw
  (:class:`~sapomdp.autonomy.silence.ReactiveSilence`), and the state carries the positions
  before the current one (``SAState.history``). With ``"adaptive"`` the operator's kind is
  hidden too (``SAState.reactive``): a reactive operator presses so, an open-loop one with
  ``input_probability``.
- Grasping (the commit decision): a grasp happens when the operator requests it, or when the
  robot's action is ``grasp`` and the operator presses nothing, provided the end effector is
  within ``goal_threshold`` of an object's goal point (the nearest such object is grasped);
  it is terminal and pays ``+goal_reward`` if that object is ``g``, ``−wrong_goal_penalty``
  otherwise. Out of reach a grasp (request or action) does nothing: the robot stays. With
  ``model.robot_grasp = "final"`` the model's robot grasp within reach happens whatever the
  operator presses (the loop still lets a press cancel it): the planner does not count on a
  chance key to catch a wrong grasp (docs/planning-diagnosis.md).
- Transition otherwise: the commanded displacement (robot action arbitrated with the input)
  applied and clipped to the workspace; passing near or hovering over an object ends nothing.
  ``g`` persists, switching to another goal with ``goal_switch_probability``.
- Reward otherwise: ``progress_reward`` per m of progress toward ``g`` minus ``step_cost``.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from sapomdp.autonomy.arbitration import fixed_blend
from sapomdp.autonomy.geometry import (
    REACH_TOLERANCE,
    FloatArray,
    action_names,
    directions,
    distances,
    goal_points,
    greedy_direction,
    input_names,
    reached_index,
)
from sapomdp.autonomy.likelihood import key_log_probs
from sapomdp.autonomy.silence import ReactiveSilence
from sapomdp.compiled.model import CompiledModel
from sapomdp.config import RobotGrasp, SAConfig, SceneObject, Space
from sapomdp.core.pomdp import Step

#: The name of the ``grasp`` action and of the operator's grasp request.
GRASP = "grasp"


class SAState(NamedTuple):
    """``ee``: end-effector position (3,), m, workspace frame; ``goal``: goal index;
    ``history``: under reactive or adaptive silence the positions before ``ee`` the operator's
    reaction depends on, oldest first (H, 3), m (``None`` otherwise); ``reactive``: under
    adaptive silence, whether the operator is the reactive kind (else an open-loop presser;
    hidden, as the goal)."""

    ee: FloatArray
    goal: int
    history: FloatArray | None = None
    reactive: bool = False


class PositionedGoalBelief(Protocol):
    """A root belief as :meth:`SharedAutonomyPOMDP.exact_root_values` reads it
    (:class:`~sapomdp.autonomy.belief.GoalBelief` is one)."""

    @property
    def ee(self) -> FloatArray:
        """The known end-effector position (3,), m, workspace frame."""
        ...

    @property
    def probs(self) -> FloatArray:
        """The goal marginal (N,)."""
        ...


@dataclass(frozen=True)
class Environment:
    """``E`` of §III-A: the workspace box (m), static obstacles (none), goal points (N, 3)."""

    workspace_low: FloatArray
    workspace_high: FloatArray
    goals: FloatArray
    obstacles: tuple[FloatArray, ...] = ()


@dataclass(frozen=True)
class Rewards:
    goal_reward: float = 10.0
    wrong_goal_penalty: float = 20.0  #: twice the reward: a wrong grasp must be undone
    step_cost: float = 0.1
    progress_reward: float = 50.0  #: per m of progress toward the goal


class SharedAutonomyPOMDP:
    """Generative SAPOMDP (implements :class:`~sapomdp.core.pomdp.GenerativePOMDP`)."""

    def __init__(
        self,
        environment: Environment,
        goal_names: Sequence[str],
        *,
        discount: float = 0.7,
        dt: float = 0.1,
        space: Space = Space.THREE_D,
        step_size: float = 0.01,
        goal_threshold: float = 0.02,
        rewards: Rewards | None = None,
        goal_switch_probability: float = 0.001,
        input_probability: float = 0.5,
        input_temperature: float = 0.01,
        arbitration_weight: float = 0.3,
        silence: ReactiveSilence | None = None,
        robot_grasp: RobotGrasp = RobotGrasp.FINAL,
    ) -> None:
        self.environment = environment
        self.goal_names = tuple(goal_names)
        self._discount = float(discount)
        self.dt = float(dt)
        self.space = space
        self.step_size = float(step_size)
        self.goal_threshold = float(goal_threshold)
        self.rewards = rewards if rewards is not None else Rewards()
        self.goal_switch_probability = float(goal_switch_probability)
        self.input_probability = float(input_probability)
        self.input_temperature = float(input_temperature)
        self.arbitration_weight = float(arbitration_weight)
        #: the reactive silence model (``None``: the operator presses with ``input_probability``)
        self.silence = silence
        #: the model's robot grasp: cancelled by a key pressed at the same step, or final
        self.robot_grasp = robot_grasp
        self.directions = directions(space)
        self._action_names = action_names(space)
        self._input_names = input_names(space)
        if len(self.goal_names) != len(environment.goals):
            raise ValueError(f"{len(goal_names)} names for {len(environment.goals)} goals")

    # -- construction ------------------------------------------------------------------------

    @classmethod
    def from_objects(
        cls,
        objects: Sequence[SceneObject],
        *,
        hover_height: float = 0.05,
        workspace_low: Sequence[float] = (0.0, -1.0, 0.0),
        workspace_high: Sequence[float] = (2.0, 1.0, 2.0),
        **kwargs: object,
    ) -> SharedAutonomyPOMDP:
        """The SAPOMDP constructor of §III-A: objects ↦ (E, N, γ, Δt) with the paper's
        defaults (γ = 0.7, Δt = 0.1 s, workspace [0,2]×[−1,1]×[0,2] m, no obstacles)."""
        goals = np.array([o.position for o in objects], dtype=np.float64).reshape(-1, 3)
        goals[:, 2] += hover_height
        env = Environment(
            np.asarray(workspace_low, float), np.asarray(workspace_high, float), goals
        )
        return cls(env, [o.name for o in objects], **kwargs)  # type: ignore[arg-type]

    @classmethod
    def from_config(cls, config: SAConfig) -> SharedAutonomyPOMDP:
        m = config.model
        env = Environment(
            np.asarray(config.scene.workspace_low, float),
            np.asarray(config.scene.workspace_high, float),
            goal_points(config),
        )
        return cls(
            env,
            config.object_names,
            discount=m.discount,
            dt=m.dt,
            space=config.scene.space,
            step_size=m.step_size,
            goal_threshold=m.goal_threshold,
            rewards=Rewards(m.goal_reward, m.wrong_goal_penalty, m.step_cost, m.progress_reward),
            goal_switch_probability=m.goal_switch_probability,
            input_probability=m.input_probability,
            input_temperature=config.belief.temperature,
            arbitration_weight=config.arbitration.weight,
            silence=ReactiveSilence.from_config(config),
            robot_grasp=m.robot_grasp,
        )

    def with_goals(self, names: Sequence[str], points: FloatArray) -> SharedAutonomyPOMDP:
        """This model (the same parameters, workspace and silence model) over the goal set
        ``names`` at the goal points ``points`` (N, 3), m, workspace frame: the model the
        planners replan in when objects move, appear or vanish (docs/moving-goals.md).

        Raises:
            ValueError: not one point (3 numbers) per name, or no name.
        """
        goals = np.array(points, dtype=np.float64)
        if not names or goals.shape != (len(names), 3):
            raise ValueError(f"{len(names)} goal names for goal points of shape {goals.shape}")
        model = copy.copy(self)
        model.environment = dataclasses.replace(self.environment, goals=goals)
        model.goal_names = tuple(names)
        return model

    # -- GenerativePOMDP ---------------------------------------------------------------------

    @property
    def discount(self) -> float:
        return self._discount

    @property
    def n_actions(self) -> int:
        """The motions and ``grasp``."""
        return len(self.directions) + 1

    @property
    def n_observations(self) -> int:
        """``none``, the keys and the grasp request."""
        return len(self.directions) + 1

    @property
    def grasp(self) -> int:
        """The index of the ``grasp`` action and of the operator's grasp request (the last)."""
        return len(self.directions)

    @property
    def n_goals(self) -> int:
        return len(self.goal_names)

    def action_names(self) -> Sequence[str]:
        return (*self._action_names, GRASP)

    def observation_names(self) -> Sequence[str]:
        return (*self._input_names, GRASP)

    def is_terminal(self, state: SAState) -> bool:
        """No state is terminal: an episode ends with the grasp *transition*."""
        return False

    def at_goal(self, ee: FloatArray, goal: int) -> bool:
        """``ee`` is within the threshold of goal ``goal``'s point."""
        d = float(distances(ee, self.environment.goals[goal]))
        return d <= self.goal_threshold + REACH_TOLERANCE

    def grasp_outcome(self, ee: FloatArray, action: int, operator_input: int) -> int | None:
        """The object grasped this step, or ``None``: a grasp requested by the operator, or the
        robot's ``grasp`` while the operator presses nothing, and an object within reach."""
        wants = operator_input == self.grasp or (action == self.grasp and operator_input == 0)
        return self.reached(ee) if wants else None

    def planned_grasp_outcome(self, ee: FloatArray, action: int, operator_input: int) -> int | None:
        """The object grasped this step in the planners' model: :meth:`grasp_outcome`, except
        that with ``robot_grasp = "final"`` the robot's ``grasp`` happens whatever the input."""
        if action == self.grasp and self.robot_grasp is RobotGrasp.FINAL:
            return self.reached(ee)
        return self.grasp_outcome(ee, action, operator_input)

    def reached(self, ee: FloatArray) -> int | None:
        """Index of the goal whose point lies within the threshold of ``ee``, or ``None``."""
        return reached_index(ee, self.environment.goals, self.goal_threshold)

    def sample_input(
        self,
        ee: FloatArray,
        goal: int,
        rng: np.random.Generator,
        history: FloatArray | None = None,
        reactive: bool = True,
    ) -> int:
        """Draw the operator's input from the planner's operator model (``history``: the
        positions before ``ee`` under reactive or adaptive silence; ``reactive``: under
        adaptive silence, the operator's kind)."""
        press = self.input_probability
        open_loop = self.silence is not None and self.silence.adaptive and not reactive
        if self.silence is not None and history is not None and not open_loop:
            press = self.silence.press_probability(history, ee, self.environment.goals[goal])
        if rng.random() >= press:
            return 0
        if self.at_goal(ee, goal):
            return self.grasp
        logp = key_log_probs(
            ee,
            self.environment.goals[goal : goal + 1],
            self.directions,
            self.step_size,
            self.input_temperature,
        )[0]
        return 1 + int(rng.choice(len(logp), p=np.exp(logp)))

    def move(self, ee: FloatArray, action: int, operator_input: int) -> FloatArray:
        """Next end-effector position after arbitrating ``action`` with ``operator_input`` when
        nothing is grasped (a ``grasp`` that did not happen counts as ``stay`` / ``none``)."""
        key = 0 if operator_input == self.grasp else operator_input
        command = fixed_blend(
            self.directions[key],
            self.directions[0 if action == self.grasp else action],
            key != 0,
            self.arbitration_weight,
            self.step_size,
        )
        env = self.environment
        return np.clip(ee + command, env.workspace_low, env.workspace_high)

    def step(self, state: SAState, action: int, rng: np.random.Generator) -> Step[SAState]:
        ee, goal, history, reactive = state
        operator_input = self.sample_input(ee, goal, rng, history, reactive)
        grasped = self.planned_grasp_outcome(ee, action, operator_input)
        if grasped is not None:
            return Step(state, operator_input, self.grasp_reward(grasped, goal), True)
        next_ee = self.move(ee, action, operator_input)
        reward = self.move_reward(ee, next_ee, goal)
        next_goal = goal
        n = self.n_goals
        if n > 1 and rng.random() < self.goal_switch_probability:
            next_goal = int((goal + 1 + rng.integers(n - 1)) % n)
        next_history = None if history is None else ReactiveSilence.shifted(history, ee)
        next_state = SAState(next_ee, next_goal, next_history, reactive)
        return Step(next_state, operator_input, reward, False)

    def grasp_reward(self, grasped: int, goal: int) -> float:
        """Reward of grasping object ``grasped`` when the operator wants ``goal``."""
        rw = self.rewards
        return rw.goal_reward if grasped == goal else -rw.wrong_goal_penalty

    def move_reward(self, ee: FloatArray, next_ee: FloatArray, goal: int) -> float:
        """Reward of moving from ``ee`` to ``next_ee`` (m): ``progress_reward`` per m of
        progress toward ``goal``'s point, minus ``step_cost``."""
        goal_pt = self.environment.goals[goal]
        # distances() sums the squares in a fixed order, which the compiled kernel reproduces
        progress = float(distances(ee, goal_pt) - distances(next_ee, goal_pt))
        return self.rewards.progress_reward * progress - self.rewards.step_cost

    def compiled_model(self) -> CompiledModel:
        """This model as arrays for the compiled POMCP backend (same step, same draws)."""
        from sapomdp.autonomy import compiled_dynamics as cd  # lazy: numba

        params = np.zeros(cd.N_PARAMS)
        params[cd.STEP_SIZE] = self.step_size
        params[cd.REACH_RADIUS] = self.goal_threshold + REACH_TOLERANCE  # as reached_index
        params[cd.GOAL_REWARD] = self.rewards.goal_reward
        params[cd.WRONG_GOAL_PENALTY] = self.rewards.wrong_goal_penalty
        params[cd.STEP_COST] = self.rewards.step_cost
        params[cd.PROGRESS_REWARD] = self.rewards.progress_reward
        params[cd.SWITCH_PROBABILITY] = self.goal_switch_probability
        params[cd.INPUT_PROBABILITY] = self.input_probability
        params[cd.INPUT_TEMPERATURE] = self.input_temperature
        params[cd.ARBITRATION_WEIGHT] = self.arbitration_weight
        params[cd.FINAL_GRASP] = float(self.robot_grasp is RobotGrasp.FINAL)
        history = 0
        if self.silence is not None:
            params[cd.SILENCE_TOLERANCE] = self.silence.tolerance
            params[cd.PRESS_WHEN_STALLED] = self.silence.press_when_stalled
            params[cd.PRESS_WHEN_PROGRESSING] = self.silence.press_when_progressing
            params[cd.ADAPTIVE] = float(self.silence.adaptive)
            history = self.silence.history_length
        env = self.environment
        bounds = np.stack([env.workspace_low, env.workspace_high])
        return CompiledModel(
            "shared-autonomy",
            self._discount,
            self.n_actions,
            self.n_observations,
            cd.SAData(params, env.goals.reshape(-1, 3), self.directions.reshape(-1, 3), bounds),
            state_size=3 * (1 + history),  # the position, then the history (reactive silence)
            scratch_size=cd.SCRATCH_SIZE,
            has_rollout_policy=True,
        )

    def exact_root_values(self, belief: PositionedGoalBelief) -> FloatArray:
        """The exact value of each root action where this model knows it, NaN elsewhere
        (:class:`~sapomdp.solvers.pomcp.HasExactRootValues`).

        With ``robot_grasp = "final"`` and an object ``o`` within reach of ``belief.ee``, the
        robot's ``grasp`` ends the episode whatever the operator presses, with ``R`` if the
        goal is ``o`` and ``−P`` otherwise: its value is ``b(o)·R − (1 − b(o))·P`` for the
        goal marginal ``b`` (the operator's kind does not enter it). POMCP's sampled mean of
        the same action is this plus the noise of the goals its root samples drew.
        """
        values = np.full(self.n_actions, np.nan)
        target = self.reached(belief.ee)
        if self.robot_grasp is RobotGrasp.FINAL and target is not None:
            p = float(belief.probs[target])
            values[self.grasp] = (
                p * self.rewards.goal_reward - (1.0 - p) * self.rewards.wrong_goal_penalty
            )
        return values

    def rollout_action(self, state: SAState, rng: np.random.Generator) -> int:
        """:meth:`greedy_rollout_action` (no randomness)."""
        return self.greedy_rollout_action(state.ee, state.goal)

    def greedy_rollout_action(self, ee: FloatArray, goal: int) -> int:
        """``grasp`` at goal ``goal``, else the step that brings ``ee`` closest to it."""
        if self.at_goal(ee, goal):
            return self.grasp
        return self.greedy_action(ee, goal)

    def goal_q_values(self, ee: FloatArray) -> FloatArray:
        """``Q_g(ee, a)`` of each known-goal problem, for every goal and action, shape (N, A).

        Hindsight optimisation (Javdani et al. 2015): in the problem where the goal is known to
        be ``g``, a move is one exact step (progress reward, step cost) plus the value of then
        heading straight to ``g`` and grasping it: ``V_g(x) = R`` within reach of ``g``, else
        ``Σ_{t<n} γ^t (k·(d−θ)/n − c) + γ^n·R`` with ``n`` the axis steps still needed.
        ``grasp`` pays ``R`` if ``g`` is the object within reach, ``−P`` if another one is, and
        is a ``stay`` out of reach.
        """
        env, rw, gamma = self.environment, self.rewards, self._discount
        low, high = env.workspace_low, env.workspace_high
        after = np.clip(ee + self.step_size * self.directions, low, high)  # (A−1, 3)
        d_now = np.sqrt(np.sum((env.goals - ee) ** 2, axis=1))  # (N,)
        d_next = np.sqrt(np.sum((env.goals[:, None, :] - after[None]) ** 2, axis=2))  # (N, A−1)
        hit = d_next <= self.goal_threshold + REACH_TOLERANCE
        reward = rw.progress_reward * (d_now[:, None] - d_next) - rw.step_cost
        l1 = np.sum(np.abs(env.goals[:, None, :] - after[None]), axis=2)
        n = np.maximum(1.0, np.ceil(np.maximum(0.0, l1 - self.goal_threshold) / self.step_size))
        per_step = rw.progress_reward * np.maximum(0.0, d_next - self.goal_threshold) / n
        geometric = (1.0 - gamma**n) / (1.0 - gamma)
        future = (per_step - rw.step_cost) * geometric + gamma**n * rw.goal_reward
        moves = reward + gamma * np.where(hit, rw.goal_reward, future)
        target = self.reached(ee)
        if target is None:
            grasp = moves[:, 0]
        else:
            grasp = np.full(self.n_goals, -rw.wrong_goal_penalty)
            grasp[target] = rw.goal_reward
        return np.column_stack([moves, grasp])

    def greedy_action(self, ee: FloatArray, goal: int) -> int:
        """The action whose step brings ``ee`` closest to goal ``goal``."""
        return greedy_direction(ee, self.environment.goals[goal], self.directions, self.step_size)
