"""The Gymnasium environment: the agent is the robot's assistance, the simulated operator is
inside.

Each :meth:`SharedAutonomyEnv.step` is one control period Δt of
:class:`~sapomdp.autonomy.loop.SharedControlLoop`: the configured simulated operator presses
(or not) → the agent's action is arbitrated with the input (the SAPOMDP's fixed blend) → the
arm (kinematic point arm or the robosuite Sawyer) → the loop's exact belief update. The reward
is the SAPOMDP's (:class:`~sapomdp.autonomy.model.Rewards`) on the *real* transition:
``progress_reward`` per m of progress toward the operator's true goal minus ``step_cost``, or
on a grasp ``+goal_reward`` / ``−wrong_goal_penalty``. A grasp terminates (on the Sawyer its
motion — approach, descend, close, lift — runs inside that step); ``episode.max_steps``
truncates.

Observation (a ``Dict``; positions in the workspace frame, m, float32):

- ``ee_position`` (3,): the achieved end-effector position;
- ``goal_positions`` (N, 3): each object's goal point (``hover_height`` above it);
- ``operator_input``: the operator's latest input (0 = none, then the keys, last = grasp);
- ``belief`` (N,), with ``observe_belief=True``: the loop's belief over the goals.

``info``: ``true_goal`` (name) and ``true_goal_index``, ``belief`` (N,), ``operator_input``
(name), ``operator_intervened`` (the operator pressed this step), ``grasped`` / ``reached``
(object names or ``None``), ``lift_height_m`` (the Sawyer's lift after a grasp, else
``None``), ``t``.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from sapomdp.assembly import build
from sapomdp.autonomy.arbitration import ArbitrationMode
from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.config import ArmKind, OperatorKind, SAConfig
from sapomdp.autonomy.loop import RobotAction, SharedControlLoop
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.operators import SimulatedOperator, make_operator
from sapomdp.autonomy.run import Run
from sapomdp.core.metrics import entropy_bits
from sapomdp.core.policy import Policy
from sapomdp.envs.options import (
    ActionKind,
    GoalSampling,
    RenderMode,
    parse_option,
    resolve_config,
)
from sapomdp.envs.spaces import (
    continuous_action_space,
    discrete_action_space,
    observation_space,
)
from sapomdp.errors import UserError

#: Control rate of the loop, frames/s (1 / Δt at the paper's Δt = 0.1 s).
RENDER_FPS = 10


class _AgentActs:
    """The loop's policy when the agent outside it acts: each step's action comes from
    :meth:`SharedControlLoop.step`'s ``robot_action``; the loop's own plan stays ``stay``."""

    def action(self, belief: GoalBelief) -> int:
        return 0

    def action_info(self, belief: GoalBelief) -> tuple[int, dict[str, Any]]:
        return 0, {}


def _agent_policy(
    config: SAConfig, model: SharedAutonomyPOMDP, seed: int
) -> tuple[Policy[Any], ArbitrationMode]:
    """A :data:`~sapomdp.autonomy.planners.PolicyFactory` for :func:`build`: the agent is the
    policy, arbitrated with the SAPOMDP's fixed blend."""
    return _AgentActs(), ArbitrationMode.FIXED


class SharedAutonomyEnv(gym.Env[dict[str, Any], Any]):
    """``sapomdp/SharedAutonomy-v0`` (discrete actions) and
    ``sapomdp/SharedAutonomyContinuous-v0`` (``action="continuous"``); see the module doc.

    Args:
        config: an :class:`SAConfig` or the path of a TOML config / scenario file.
        scenario: a shipped scenario name (``paper``, ``clutter``, ...), instead of ``config``;
            neither: the paper's scenario.
        backend: the arm, an :class:`ArmKind` value: ``kinematic`` (default, fast) or
            ``robosuite`` (the Sawyer in MuJoCo; needed for rendering). Overrides the config's.
        action: ``discrete`` (the SAPOMDP's actions: stay, ±x, ±y[, ±z], grasp) or
            ``continuous`` (a Box [-1, 1]⁴: a direction in units of ``model.step_size``,
            scaled to norm ≤ 1, and a grasp score; > 0 asks for the grasp).
        observe_belief: add the loop's belief to the observation.
        goal_sampling: ``config`` (the operator as configured) or ``uniform`` (each reset draws
            ``operator.goal`` uniformly from the objects).
        render_mode: ``rgb_array`` or ``human`` (Sawyer only).

    Raises:
        UserError: an invalid option, naming it and the valid choices.
    """

    #: rendering on the Sawyer; an instance lists the modes it can use (see ``__init__``)
    metadata: dict[str, Any] = {  # noqa: RUF012 (Gymnasium's class attribute)
        "render_modes": [m.value for m in RenderMode],
        "render_fps": RENDER_FPS,
    }

    def __init__(
        self,
        config: SAConfig | Mapping[str, Any] | str | Path | None = None,
        scenario: str | None = None,
        backend: ArmKind | str = ArmKind.KINEMATIC,
        action: ActionKind | str = ActionKind.DISCRETE,
        observe_belief: bool = False,
        goal_sampling: GoalSampling | str = GoalSampling.CONFIG,
        render_mode: str | None = None,
    ) -> None:
        base = resolve_config(config, scenario)
        arm_kind = parse_option("backend", backend, ArmKind)
        self.action_kind = parse_option("action", action, ActionKind)
        self.goal_sampling = parse_option("goal_sampling", goal_sampling, GoalSampling)
        if not isinstance(observe_belief, bool):
            raise UserError(f"observe_belief = {observe_belief!r} must be True or False")
        self.observe_belief = observe_belief
        # the modes usable here, for Gymnasium's checks: none on the kinematic arm (nothing to
        # draw), human only with a display
        usable = [] if arm_kind is not ArmKind.ROBOSUITE else [RenderMode.RGB_ARRAY.value]
        if usable and os.environ.get("DISPLAY"):
            usable.append(RenderMode.HUMAN.value)
        self.metadata = {**self.metadata, "render_modes": usable}
        self.render_mode = None
        if render_mode is not None:
            self.render_mode = parse_option("render_mode", render_mode, RenderMode).value
            if arm_kind is not ArmKind.ROBOSUITE:
                raise UserError(
                    f"render_mode = {render_mode!r} needs backend = 'robosuite' "
                    "(the kinematic arm has no scene to draw)"
                )
            self._select_gl(RenderMode(render_mode))
        if self.goal_sampling is GoalSampling.UNIFORM and base.operator.kind is OperatorKind.SILENT:
            with_goal = ", ".join(
                repr(k.value) for k in OperatorKind if k is not OperatorKind.SILENT
            )
            raise UserError(
                f"goal_sampling = 'uniform' needs an operator with a goal: operator.kind one of "
                f"{with_goal}"
            )
        self.config = base.replace(episode=dataclasses.replace(base.episode, backend=arm_kind))
        self._run: Run = build(self.config, policy_factory=_agent_policy)
        self.model = self._run.model
        self._loop: SharedControlLoop = self._run.loop()
        self._operator: SimulatedOperator = self._run.operator
        self._viewer: Any = None
        self._framed_for = (0, 0)  # the viewer window size the camera was framed for, px
        self.observation_space = observation_space(self.model, observe_belief)
        self.action_space = self._action_space()
        self._t = 0
        self._last_input = 0
        self._lift_height_m: float | None = None

    # -- spaces ------------------------------------------------------------------------------

    def _action_space(self) -> spaces.Space[Any]:
        if self.action_kind is ActionKind.DISCRETE:
            return discrete_action_space(self.model)
        return continuous_action_space()

    # -- the loop's state --------------------------------------------------------------------

    @property
    def goal_belief(self) -> GoalBelief:
        """The loop's belief (what sapomdp's policies read; see :mod:`sapomdp.envs.agents`)."""
        return self._loop.belief

    @property
    def true_goal(self) -> int:
        """Index of the operator's goal at the current step."""
        return self._operator.goal_at(self._t)

    def robot_action(self, action: Any) -> RobotAction:
        """The loop's action for an element of :attr:`action_space`: an action index, or for
        the continuous variant a direction (norm ≤ 1; z dropped in 2D) or ``grasp``.

        Raises:
            ValueError: not an element of the action space.
        """
        if self.action_kind is ActionKind.DISCRETE:
            index = int(action)
            if not 0 <= index < self.model.n_actions:
                raise ValueError(f"action {action!r} is not one of 0..{self.model.n_actions - 1}")
            return index
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (4,) or not np.all(np.isfinite(a)):
            raise ValueError(f"action {action!r} must be 4 finite numbers in [-1, 1]")
        if a[3] > 0:
            return self.model.grasp
        direction = np.clip(a[:3], -1.0, 1.0) * np.abs(self.model.directions).max(axis=0)
        norm = float(np.linalg.norm(direction))
        return direction / norm if norm > 1.0 else direction

    def _observation(self) -> dict[str, Any]:
        env = self.model.environment
        ee = np.clip(self._loop.ee_position, env.workspace_low, env.workspace_high)
        obs: dict[str, Any] = {
            "ee_position": ee.astype(np.float32),
            "goal_positions": env.goals.astype(np.float32),
            "operator_input": self._last_input,
        }
        if self.observe_belief:
            obs["belief"] = self.goal_belief.probs.astype(np.float32)
        return obs

    def _info(self, goal: int, grasped: str | None, reached: str | None) -> dict[str, Any]:
        return {
            "t": self._t,
            "true_goal": self.config.object_names[goal],
            "true_goal_index": goal,
            "belief": self.goal_belief.probs.copy(),
            "operator_input": self.model.observation_names()[self._last_input],
            "operator_intervened": self._last_input != 0,
            "grasped": grasped,
            "reached": reached,
            "lift_height_m": self._lift_height_m,
        }

    # -- Gymnasium API -----------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Start an episode; ``options={"goal": NAME}`` sets the operator's goal for it.

        Every random choice (the operator's presses and keys, the sampled goal) comes from
        :attr:`np_random`, seeded by ``seed``: the same seed gives the same episode.
        """
        super().reset(seed=seed)
        goal = (options or {}).get("goal")
        if goal is None and self.goal_sampling is GoalSampling.UNIFORM:
            goal = self.config.object_names[int(self.np_random.integers(self.model.n_goals))]
        if goal is not None:
            if goal not in self.config.object_names:
                names = ", ".join(map(repr, self.config.object_names))
                raise UserError(f"options['goal'] = {goal!r} is not one of {names}")
            operator = dataclasses.replace(self.config.operator, goal=goal)
            self._operator = make_operator(self.config.replace(operator=operator))
        else:
            self._operator = self._run.operator
        self._loop.reset()
        self._t = 0
        self._last_input = 0
        self._lift_height_m = None
        if self.render_mode == RenderMode.HUMAN:
            self.render()
        return self._observation(), self._info(self.true_goal, None, None)

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        robot_action = self.robot_action(action)
        goal = self.true_goal
        ee_before = self._loop.ee_position
        operator_input = self._operator.act(self._t, ee_before, self.np_random)
        record = self._loop.step(operator_input, goal, robot_action=robot_action)
        self._t += 1
        self._last_input = operator_input
        terminated = self._loop.finished
        if record.grasp is not None:
            reward = self.model.grasp_reward(self.config.object_names.index(record.grasp), goal)
            for _ in self._loop.grasp_records(goal):  # the Sawyer's grasp motion
                if self.render_mode == RenderMode.HUMAN:
                    self.render()
            outcome = self._loop.grasp_result
            self._lift_height_m = None if outcome is None else outcome.lift_height_m
        else:
            achieved = np.asarray(record.ee_position, dtype=np.float64)
            reward = self.model.move_reward(ee_before, achieved, goal)
        truncated = not terminated and self._t >= self.config.episode.max_steps
        if self.render_mode == RenderMode.HUMAN:
            self.render()
        info = self._info(goal, record.grasp, record.reached)
        return self._observation(), float(reward), terminated, truncated, info

    def render(self) -> NDArray[np.uint8] | None:
        """``rgb_array``: the Sawyer scene (objects tinted grey → green by the belief, the
        belief drawn on the frame); ``human``: the MuJoCo viewer window; no mode: ``None``."""
        if self.render_mode is None:
            return None
        from sapomdp.robot.sawyer import RobosuiteSawyerArm
        from sapomdp.robot.video import belief_lines, belief_tints

        arm = self._run.arm
        assert isinstance(arm, RobosuiteSawyerArm)  # checked in __init__
        belief = self.goal_belief.as_dict()
        if self.render_mode == RenderMode.RGB_ARRAY:
            header = f"t = {self._t * self.model.dt:.1f} s   goal: {self.true_goal_name}"
            lines = belief_lines(belief, entropy_bits(self.goal_belief.goals), header)
            return arm.render_frame(belief_tints(belief), lines)
        if self._viewer is None:
            import mujoco.viewer

            self._viewer = mujoco.viewer.launch_passive(
                arm.mj_model, arm.mj_data, show_left_ui=False, show_right_ui=False
            )
            with self._viewer.lock():
                self._viewer.opt.geomgroup[0] = 0  # hide robosuite's collision geoms
        from sapomdp.teleop.framing import OPERATOR_VIEW, apply_view, fitted_view

        rect = self._viewer.viewport
        size = (0, 0) if rect is None else (int(rect.width), int(rect.height))
        with self._viewer.lock():
            if size != self._framed_for and min(size) > 0:  # the operator's view, refitted
                apply_view(self._viewer.cam, fitted_view(OPERATOR_VIEW, *size))
                self._framed_for = size
            arm.set_tints(belief_tints(belief))
        self._viewer.sync()
        return None

    @property
    def true_goal_name(self) -> str:
        return self.config.object_names[self.true_goal]

    def close(self) -> None:
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        self._run.close()

    @staticmethod
    def _select_gl(mode: RenderMode) -> None:
        """Choose MuJoCo's GL backend before MuJoCo is imported (``rgb_array``: offscreen egl
        or osmesa) or check for a display (``human``).

        Raises:
            UserError: no offscreen GL backend works, or no display.
        """
        if mode is RenderMode.HUMAN:
            from sapomdp.teleop.viewer import require_display

            require_display()
            return
        from sapomdp.robot.gl_backend import select_gl_backend

        selection = select_gl_backend()
        if not selection.available:
            raise UserError(selection.message)
