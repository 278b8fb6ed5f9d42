"""The shared-control loop: one owner of the belief, data flowing one way.

Each :meth:`SharedControlLoop.step` is one control period Δt:
operator input → arbitration with the planned robot action → arm → belief update on the
*achieved* motion → planner chooses the next action → an immutable :class:`StepRecord`.

A step may decide the grasp (:meth:`SharedAutonomyPOMDP.grasp_outcome
<sapomdp.autonomy.model.SharedAutonomyPOMDP.grasp_outcome>`: the operator's request, or the
robot's ``grasp`` while the operator is silent, with an object within reach; in direct teleop
only the request). The grasp motion then runs as further control steps
(:meth:`SharedControlLoop.grasp_records`) and the episode is over.

The loop takes finished parts — model, arm, policy, arbitrator, belief filter, goal tracker —
made by :func:`sapomdp.assembly.build`; :meth:`sapomdp.autonomy.run.Run.loop` is the one place
that constructs it.

Goals that follow the world (docs/moving-goals.md): on an arm that senses its objects
(:class:`~sapomdp.autonomy.arm.ObjectSensingArm`), each step's belief update is followed by
:meth:`GoalTracker.follow <sapomdp.autonomy.goal_set.GoalTracker.follow>`, and when the goal
set changed the loop's model becomes :meth:`SharedAutonomyPOMDP.with_goals
<sapomdp.autonomy.model.SharedAutonomyPOMDP.with_goals>` of it and its policy
``for_model`` of that (:class:`~sapomdp.core.policy.FollowsModel`), before the next action is
planned. A policy that cannot follow (PBVI's, solved offline) keeps the configured goals, and
the loop says so once.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from typing import Any

import numpy as np

from sapomdp.autonomy.arbitration import ArbitrationMode, Arbitrator
from sapomdp.autonomy.arm import ArmBackend, ObjectSensingArm
from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.belief_filter import BeliefFilter
from sapomdp.autonomy.geometry import FloatArray
from sapomdp.autonomy.goal_set import GoalTracker
from sapomdp.autonomy.grasp import GraspingArm, GraspOutcome
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.config import Space
from sapomdp.core.metrics import cross_entropy_to_index_bits, entropy_bits
from sapomdp.core.policy import FollowsModel, Policy
from sapomdp.solvers.assistance import WeightedPolicy

#: An action from outside the loop: an action index, a direction (3,) of norm ≤ 1 in units of
#: the step size, or ``None`` for the planned action.
RobotAction = int | FloatArray | None

#: ``robot_action`` of a step driven by a continuous direction.
CONTINUOUS = "continuous"

_log = logging.getLogger(__name__)


def _is_index(action: RobotAction) -> bool:
    """An action index (a Python or NumPy integer), not a direction."""
    return isinstance(action, int | np.integer)


class SharedControlLoop:
    """Runs the closed loop on an arm; owns the belief. Built by
    :meth:`sapomdp.autonomy.run.Run.loop` from the parts :func:`sapomdp.assembly.build` makes.

    Args:
        model: the SAPOMDP the planner plans in.
        arm: the arm backend (kinematic, simulated Sawyer, or a real arm).
        policy: the assistance policy; it reads the belief and never mutates it. A
            :class:`~sapomdp.solvers.assistance.WeightedPolicy` also chooses the confidence
            arbitration's weight.
        arbitrator: how the policy's action and the operator's input combine; the attribute
            may be replaced between steps (a teleop session's assistance toggle).
        belief_filter: the prior and the exact update of the goal belief.
        ee_start: where each episode starts, m, workspace frame.
        goal_tracker: how the goals follow the objects of an arm that senses them (``None``:
            the configured goals, ``scene.goal_points = "configured"``).

    Raises:
        ValueError: confidence arbitration with a policy that does not choose the weight.
    """

    def __init__(
        self,
        model: SharedAutonomyPOMDP,
        arm: ArmBackend,
        policy: Policy[GoalBelief],
        arbitrator: Arbitrator,
        belief_filter: BeliefFilter,
        ee_start: FloatArray,
        goal_tracker: GoalTracker | None = None,
    ) -> None:
        #: the model the planner plans in now: ``model`` over the goal set of the current
        #: belief (the configured one at every reset)
        self.model = model
        self._configured_model = model
        self.arm = arm
        #: the policy planning now: ``policy`` for :attr:`model`
        self.policy = policy
        self._configured_policy = policy
        self._weighted = policy if isinstance(policy, WeightedPolicy) else None
        self.goal_tracker = goal_tracker
        self._said_cannot_follow = False
        if arbitrator.mode is ArbitrationMode.CONFIDENCE and self._weighted is None:
            raise ValueError(
                f"confidence arbitration needs a policy that chooses its weight (a "
                f"WeightedPolicy); {type(policy).__name__} does not"
            )
        self.arbitrator = arbitrator
        self.belief_filter = belief_filter
        self.ee_start = np.asarray(ee_start, dtype=np.float64)
        self.reset()

    @property
    def names(self) -> tuple[str, ...]:
        """The goals' names, in the belief's (and the model's) order: the configured objects,
        unless objects appeared or vanished (docs/moving-goals.md)."""
        return self._belief.names

    def reset(self) -> None:
        """Return the arm to ``ee_start`` and the belief to the prior (the goals where the arm
        sees the objects); plan the first action."""
        ee = self.arm.reset(self.ee_start.copy())
        self._belief = self.belief_filter.initial(ee)
        self.model, self.policy = self._configured_model, self._configured_policy
        self._weighted = self.policy if isinstance(self.policy, WeightedPolicy) else None
        self.t = 0
        self.grasping: int | None = None
        self.grasp_result: GraspOutcome | None = None
        self._operator_has_acted = False
        self._follow_objects()
        self._plan()

    def _follow_objects(self) -> None:
        """The goal set of the objects as the arm sees them now: the belief, the model and the
        policy over it (:mod:`sapomdp.autonomy.goal_set`); nothing changes when the goal points
        did not move beyond the tolerance, or the arm does not sense its objects."""
        if self.goal_tracker is None or not isinstance(self.arm, ObjectSensingArm):
            return
        objects = self.arm.scene_objects_ws()
        if objects is None:
            return
        belief = self.goal_tracker.follow(self._belief, objects)
        if belief is self._belief:
            return
        policy = self._configured_policy
        if not isinstance(policy, FollowsModel):
            if not self._said_cannot_follow:
                _log.warning(
                    "%s cannot follow moving goals (an offline policy, solved for the "
                    "configured goal points): the goals stay as configured "
                    "(docs/moving-goals.md)",
                    type(policy).__name__,
                )
                self._said_cannot_follow = True
            return
        self._belief = belief
        self.model = self._configured_model.with_goals(belief.names, belief.positions)
        self.policy = policy.for_model(self.model)
        self._weighted = self.policy if isinstance(self.policy, WeightedPolicy) else None

    @property
    def robot_waiting(self) -> bool:
        """The robot holds still and grasps nothing until the operator first acts
        (``arbitration.assist_from = "first_input"``, nothing pressed yet this episode)."""
        return self.arbitrator.robot_waits(self._operator_has_acted)

    @property
    def belief(self) -> GoalBelief:
        return self._belief

    @property
    def ee_position(self) -> FloatArray:
        return self._belief.ee.copy()

    @property
    def last_planning_ms(self) -> float:
        """Wall-clock time of the latest planning call, ms."""
        return self._planning_ms

    @property
    def planned_action(self) -> int:
        return self._action

    @property
    def finished(self) -> bool:
        """A grasp was decided: the episode is over once :meth:`grasp_records` has run."""
        return self.grasping is not None

    def _check_robot_action(self, robot_action: RobotAction) -> None:
        if robot_action is None:
            return
        if _is_index(robot_action):
            if not 0 <= robot_action < self.model.n_actions:
                raise ValueError(
                    f"robot action {robot_action} is not one of 0..{self.model.n_actions - 1}"
                )
            return
        a = np.asarray(robot_action, dtype=np.float64)
        if a.shape != (3,) or not np.all(np.isfinite(a)) or float(np.linalg.norm(a)) > 1 + 1e-9:
            raise ValueError(
                f"robot direction {robot_action!r} must be 3 finite numbers of norm <= 1"
            )

    def _plan(self) -> None:
        start = time.perf_counter()
        self._info: dict[str, Any]
        self._weight: float | None = None  # the confidence arbitration's α, if chosen
        if self._weighted is None:
            self._action, self._info = self.policy.action_info(self._belief)
        else:
            decision = self._weighted.weighted_action(self._belief)
            self._action, self._info = decision.action, decision.info
            self._weight = decision.arbitration_weight
        self._planning_ms = 1000.0 * (time.perf_counter() - start)

    def command_for(self, operator_input: int, robot_action: RobotAction = None) -> FloatArray:
        """The displacement (m) arbitration gives for this input and the robot's action (the
        planned one unless ``robot_action`` is given) when nothing is grasped (a grasp request
        or action counts as ``none`` / ``stay``)."""
        key = 0 if operator_input == self.model.grasp else operator_input
        return self._arbitrate(self.model.directions[key], key != 0, robot_action)

    def _arbitrate(
        self, operator_dir: FloatArray, pressed: bool, robot_action: RobotAction = None
    ) -> FloatArray:
        """The displacement (m) for the operator's displacement ``operator_dir`` in units of
        ``step_size`` (a key's unit direction, or a stick's direction times its speed share)
        and the robot's action (the planned one unless ``robot_action`` is given)."""
        dirs, step, grasp = self.model.directions, self.model.step_size, self.model.grasp
        action = self._action if robot_action is None else robot_action
        if _is_index(action):
            a = dirs[0 if action == grasp else action]
        else:
            a = np.asarray(action, dtype=np.float64)
        return self.arbitrator.command(operator_dir, pressed, a, step, self._weight)

    def step(
        self,
        operator_input: int,
        true_goal: int | None = None,
        *,
        robot_action: RobotAction = None,
    ) -> StepRecord:
        """Advance one control step with the operator's input index (0 = none).

        ``robot_action`` replaces the planned action for this step, for an agent outside the
        loop (the Gymnasium environment): an action index of the model, or a direction (3,)
        of norm ≤ 1 in units of ``model.step_size`` (a continuous motion, never a grasp).

        Raises:
            ValueError: not an input index of the model, or not a valid ``robot_action``.
            RuntimeError: a grasp ended the episode (:meth:`reset` first).
        """
        if not 0 <= operator_input < self.model.n_observations:
            raise ValueError(
                f"operator input {operator_input} is not one of 0..{self.model.n_observations - 1}"
            )
        return self._advance(operator_input, true_goal, robot_action=robot_action)

    def step_velocity(
        self, velocity_mps: tuple[float, float, float], true_goal: int | None = None
    ) -> StepRecord:
        """Advance one control step with a continuous operator command (m/s, workspace frame;
        z is dropped in 2D), e.g. a stick or a ROS Twist.

        The operator asks for a displacement ``f·step_size`` along ``u = v/‖v‖`` with
        ``f = min(1, ‖v‖·Δt / step_size)``: arbitration blends ``f·u`` as it blends a key's
        unit direction. The belief scores ``u`` with the continuous progress likelihood
        (:class:`~sapomdp.autonomy.direction_likelihood.DirectionLikelihood`; with the
        ``seed`` likelihood, the achieved motion as for a key). The planner's observation
        model stays discrete: the record's ``operator_input`` is the nearest key (largest
        ``u·d``, ties to the first of +x, −x, +y, −y, +z, −z) and ``operator_velocity`` keeps
        the command as given. A zero command is ``none``.

        Raises:
            ValueError: a component is not finite.
            RuntimeError: a grasp ended the episode (:meth:`reset` first).
        """
        given = tuple(float(v) for v in velocity_mps)
        if len(given) != 3 or not all(np.isfinite(given)):
            raise ValueError(f"operator velocity {velocity_mps} must be 3 finite numbers (m/s)")
        v = np.array(given)
        if self.model.space is Space.TWO_D:
            v[2] = 0.0
        speed = float(np.linalg.norm(v))
        velocity = (given[0], given[1], given[2])
        if speed == 0.0:
            return self._advance(0, true_goal, operator_velocity=velocity)
        u = v / speed
        fraction = min(1.0, speed * self.model.dt / self.model.step_size)
        key = 1 + int(np.argmax(self.model.directions[1:] @ u))
        return self._advance(key, true_goal, (u, fraction), operator_velocity=velocity)

    def _advance(
        self,
        operator_input: int,
        true_goal: int | None,
        direction: tuple[FloatArray, float] | None = None,
        operator_velocity: tuple[float, float, float] | None = None,
        robot_action: RobotAction = None,
    ) -> StepRecord:
        """One step with input index ``operator_input``; a continuous command passes its
        unit ``direction`` and the share of a step it asks for instead of the key's."""
        if self.finished:
            raise RuntimeError("the episode ended with a grasp; reset() to start another")
        self._check_robot_action(robot_action)
        self._operator_has_acted |= operator_input != 0
        applied = self._action if robot_action is None else robot_action
        if self.robot_waiting:
            applied = 0  # "none": no motion, no grasp
        ee = self._belief.ee
        index = int(applied) if _is_index(applied) else 0  # a direction is a motion
        robot = index if self.arbitrator.robot_acts else 0
        target = self.model.grasp_outcome(ee, robot, operator_input)
        ignored = operator_input == self.model.grasp and self.model.reached(ee) is None
        if target is None:
            if direction is None:
                command = self.command_for(operator_input, applied)
            else:
                command = self._arbitrate(direction[1] * direction[0], True, applied)
            achieved = self.arm.apply(command)
        else:
            command, achieved = np.zeros(3), ee.copy()
        if self.robot_waiting:
            # Nothing has happened yet that the belief could learn from: no input, no motion
            # of the robot's, and the operator's intent is not yet on the clock of the
            # goal-switch model. The prior stays exact, at the position the arm holds.
            self._belief = self.belief_filter.unchanged(self._belief, achieved)
        elif direction is None:
            self._belief = self.belief_filter.update(self._belief, achieved, operator_input)
        else:
            self._belief = self.belief_filter.update_direction(
                self._belief, achieved, operator_input, *direction
            )
        self.t += 1
        if target is None:
            self._follow_objects()
            self._plan()
        else:
            self.grasping = target
            self._action, self._info, self._planning_ms = self.model.grasp, {}, 0.0
            self._weight = None
        reached = self.model.reached(achieved)
        return self._record(
            achieved,
            command,
            operator_input,
            true_goal,
            self.model.action_names()[int(applied)] if _is_index(applied) else CONTINUOUS,
            reached=None if reached is None else self.names[reached],
            grasp=None if target is None else self.names[target],
            grasp_ignored=ignored,
            operator_velocity=operator_velocity,
        )

    def grasp_records(self, true_goal: int | None = None) -> Iterator[StepRecord]:
        """Run the decided grasp on the arm, one record per control step of its motion (none
        on an arm without grasp physics, which grasps symbolically); afterwards
        :attr:`grasp_result` says what was held and how high it was lifted."""
        if self.grasping is None:
            raise RuntimeError("no grasp was decided")
        name = self.names[self.grasping]
        if not isinstance(self.arm, GraspingArm):
            self.grasp_result = GraspOutcome(name, lift_height_m=None, held=True)
            return
        for grasp_step in self.arm.grasp_steps(name):
            self.t += 1
            ee = np.asarray(grasp_step.ee_position_ws, dtype=np.float64)
            yield self._record(
                ee,
                np.zeros(3),
                0,
                true_goal,
                self.model.action_names()[self.model.grasp],
                reached=name,
                grasp=name,
                grasp_phase=grasp_step.phase.value,
            )
        self.grasp_result = self.arm.grasp_outcome()

    def _record(
        self,
        achieved: FloatArray,
        command: FloatArray,
        operator_input: int,
        true_goal: int | None,
        robot_action: str,
        *,
        reached: str | None,
        grasp: str | None,
        grasp_phase: str | None = None,
        grasp_ignored: bool = False,
        operator_velocity: tuple[float, float, float] | None = None,
    ) -> StepRecord:
        goals = self._belief.goals
        names = self.model.observation_names()
        operator_goal = None if true_goal is None else self.belief_filter.names[true_goal]
        goal_index = None
        if operator_goal is not None and operator_goal in self.names:
            goal_index = self.names.index(operator_goal)
        return StepRecord(
            t=self.t,
            time_s=self.t * self.model.dt,
            ee_position=(float(achieved[0]), float(achieved[1]), float(achieved[2])),
            operator_input=names[operator_input],
            operator_goal=operator_goal,
            robot_action=robot_action,
            command=(float(command[0]), float(command[1]), float(command[2])),
            belief=self._belief.as_dict(),
            entropy_bits=entropy_bits(goals),
            cross_entropy_bits=(
                None if goal_index is None else cross_entropy_to_index_bits(goal_index, goals)
            ),
            reached=reached,
            next_action=self.model.action_names()[self._action],
            planning_ms=self._planning_ms,
            planner_info=self._info,
            grasp=grasp,
            grasp_phase=grasp_phase,
            grasp_ignored=grasp_ignored,
            operator_velocity=operator_velocity,
            goal_points=self._goal_points_if_moved(),
            operator_model=self._operator_model(),
        )

    def _operator_model(self) -> dict[str, float]:
        """The belief's operator side (``StepRecord.operator_model``)."""
        belief = self._belief
        model = {"inconsistent": belief.p_inconsistent}
        if belief.adaptive:
            model["reactive"] = belief.p_reactive
        if belief.switch_regimes > 1:
            model["fast_switching"] = belief.p_fast_switching
        return model

    def _goal_points_if_moved(self) -> dict[str, tuple[float, float, float]] | None:
        """The goal points in use, name → point (m), unless they are the configured ones."""
        belief, configured = self._belief, self.belief_filter
        if belief.names == configured.names and np.array_equal(
            belief.positions, configured.goal_points
        ):
            return None
        return {
            name: (float(p[0]), float(p[1]), float(p[2]))
            for name, p in zip(belief.names, belief.positions, strict=True)
        }
