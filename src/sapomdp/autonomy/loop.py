"""The shared-control loop: one owner of the belief, data flowing one way.

Each :meth:`SharedControlLoop.step` is one control period Δt:
operator input → arbitration with the planned robot action → arm → belief update on the
*achieved* motion → planner chooses the next action → an immutable :class:`StepRecord`.

A step may decide the grasp (:meth:`SharedAutonomyPOMDP.grasp_outcome
<sapomdp.autonomy.model.SharedAutonomyPOMDP.grasp_outcome>`: the operator's request, or the
robot's ``grasp`` while the operator is silent, with an object within reach; in direct teleop
only the request). The grasp motion then runs as further control steps
(:meth:`SharedControlLoop.grasp_records`) and the episode is over.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from typing import Any

import numpy as np

from sapomdp.autonomy.arbitration import blend_with_weight, fixed_blend
from sapomdp.autonomy.arm import ArmBackend
from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.config import Likelihood, Prior, SAConfig
from sapomdp.autonomy.geometry import FloatArray
from sapomdp.autonomy.grasp import GraspingArm, GraspOutcome
from sapomdp.autonomy.likelihood import IntentLikelihood, ProgressLikelihood, SeedLikelihood
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.planners import ArbitrationMode
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.metrics import cross_entropy_to_index_bits, entropy_bits
from sapomdp.core.policy import Policy


def make_likelihood(config: SAConfig, model: SharedAutonomyPOMDP) -> IntentLikelihood:
    beta = config.belief.temperature
    if config.belief.likelihood is Likelihood.SEED:
        return SeedLikelihood(beta)
    return ProgressLikelihood(beta, model.step_size, model.directions)


def initial_goal_belief(config: SAConfig) -> CategoricalBelief:
    """The prior over goals: ``default_goal_prior`` on the default goal, or uniform."""
    names = list(config.object_names)
    n = len(names)
    if config.model.prior is Prior.UNIFORM or n == 1:
        return CategoricalBelief.uniform(n)
    probs = np.full(n, (1.0 - config.model.default_goal_prior) / (n - 1))
    probs[names.index(config.scene.default_goal)] = config.model.default_goal_prior
    return CategoricalBelief.from_probs(probs)


class SharedControlLoop:
    """Runs the closed loop on an arm; owns the belief.

    Args:
        config: the validated run configuration.
        model: the SAPOMDP the planner plans in.
        arm: the arm backend (kinematic, simulated Sawyer, or a real arm).
        policy: the assistance policy; it reads the belief and never mutates it.
        arbitration: how the policy's action and the operator's input combine.
    """

    def __init__(
        self,
        config: SAConfig,
        model: SharedAutonomyPOMDP,
        arm: ArmBackend,
        policy: Policy[GoalBelief],
        arbitration: ArbitrationMode,
    ) -> None:
        self.config = config
        self.model = model
        self.arm = arm
        self.policy = policy
        self.arbitration = arbitration
        self.updater = GoalBeliefUpdater(
            make_likelihood(config, model),
            config.model.goal_switch_probability,
            n_keys=len(model.directions) - 1,
            grasp_input=model.grasp,
            grasp_threshold=model.goal_threshold,
            silence=model.silence,  # the planner's model and the filter share the choice
        )
        self.names = config.object_names
        self.reset()

    def reset(self) -> None:
        """Return the arm to ``ee_start`` and the belief to the prior; plan the first action."""
        ee = self.arm.reset(np.asarray(self.config.scene.ee_start, dtype=np.float64))
        uses_modes = self.config.belief.likelihood is Likelihood.PROGRESS
        self._belief = GoalBelief.from_prior(
            ee,
            initial_goal_belief(self.config),
            self.names,
            self.model.environment.goals,
            self.config.belief.inconsistency_prior if uses_modes else 0.0,
            self.model.silence,
        )
        self.t = 0
        self.grasping: int | None = None
        self.grasp_result: GraspOutcome | None = None
        self._plan()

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

    def _plan(self) -> None:
        start = time.perf_counter()
        self._info: dict[str, Any]
        self._action, self._info = self.policy.action_info(self._belief)
        self._planning_ms = 1000.0 * (time.perf_counter() - start)

    def command_for(self, operator_input: int) -> FloatArray:
        """The displacement (m) arbitration gives for this input and the planned action when
        nothing is grasped (a grasp request or action counts as ``none`` / ``stay``)."""
        dirs, step, grasp = self.model.directions, self.model.step_size, self.model.grasp
        key = 0 if operator_input == grasp else operator_input
        u, a = dirs[key], dirs[0 if self._action == grasp else self._action]
        if self.arbitration is ArbitrationMode.OPERATOR_ONLY:
            return step * u
        if self.arbitration is ArbitrationMode.CONFIDENCE:
            return blend_with_weight(u, a, float(self._info["arbitration_weight"]), step)
        return fixed_blend(u, a, key != 0, self.config.arbitration.weight, step)

    def step(self, operator_input: int, true_goal: int | None = None) -> StepRecord:
        """Advance one control step with the operator's input index (0 = none).

        Raises:
            ValueError: not an input index of the model.
            RuntimeError: a grasp ended the episode (:meth:`reset` first).
        """
        if not 0 <= operator_input < self.model.n_observations:
            raise ValueError(
                f"operator input {operator_input} is not one of 0..{self.model.n_observations - 1}"
            )
        if self.finished:
            raise RuntimeError("the episode ended with a grasp; reset() to start another")
        applied = self._action
        ee = self._belief.ee
        robot = applied if self.arbitration is not ArbitrationMode.OPERATOR_ONLY else 0
        target = self.model.grasp_outcome(ee, robot, operator_input)
        ignored = operator_input == self.model.grasp and self.model.reached(ee) is None
        if target is None:
            command = self.command_for(operator_input)
            achieved = self.arm.apply(command)
        else:
            command, achieved = np.zeros(3), ee.copy()
        self._belief = self.updater.update(self._belief, achieved, operator_input)
        self.t += 1
        if target is None:
            self._plan()
        else:
            self.grasping = target
            self._action, self._info, self._planning_ms = self.model.grasp, {}, 0.0
        reached = self.model.reached(achieved)
        return self._record(
            achieved,
            command,
            operator_input,
            true_goal,
            applied,
            reached=None if reached is None else self.names[reached],
            grasp=None if target is None else self.names[target],
            grasp_ignored=ignored,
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
                self.model.grasp,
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
        applied: int,
        *,
        reached: str | None,
        grasp: str | None,
        grasp_phase: str | None = None,
        grasp_ignored: bool = False,
    ) -> StepRecord:
        goals = self._belief.goals
        names = self.model.observation_names()
        return StepRecord(
            t=self.t,
            time_s=self.t * self.model.dt,
            ee_position=(float(achieved[0]), float(achieved[1]), float(achieved[2])),
            operator_input=names[operator_input],
            operator_goal=None if true_goal is None else self.names[true_goal],
            robot_action=self.model.action_names()[applied],
            command=(float(command[0]), float(command[1]), float(command[2])),
            belief=self._belief.as_dict(),
            entropy_bits=entropy_bits(goals),
            cross_entropy_bits=(
                None if true_goal is None else cross_entropy_to_index_bits(true_goal, goals)
            ),
            reached=reached,
            next_action=self.model.action_names()[self._action],
            planning_ms=self._planning_ms,
            planner_info=self._info,
            grasp=grasp,
            grasp_phase=grasp_phase,
            grasp_ignored=grasp_ignored,
        )
