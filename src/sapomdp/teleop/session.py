"""A teleoperation session: device input → operator input → shared-control loop → record.

Input devices (:mod:`sapomdp.teleop.devices`) report presses and, for analog devices, a
velocity command (:meth:`TeleopSession.apply`). A press of a move key sets the operator's input
for the next ``teleop.hold_steps`` control steps, so a tap moves the arm a few centimetres and
holding a key (auto-repeat) keeps it moving; the grasp key or button requests a grasp for one
step; an analog command is held until the device reports another and drives
:meth:`~sapomdp.autonomy.loop.SharedControlLoop.step_velocity`. Each episode (the first, and
one after every reset) is appended to ``episode.jsonl`` with an ``"episode"`` index; every
step's input goes to ``inputs.jsonl`` (:mod:`sapomdp.teleop.input_trace`, for replay);
``summary.json`` is written when the session ends.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from sapomdp.assembly import build
from sapomdp.autonomy.arm import ArmBackend
from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.episode import StepObserver
from sapomdp.autonomy.geometry import FloatArray
from sapomdp.autonomy.grasp import GraspOutcome
from sapomdp.autonomy.loop import SharedControlLoop
from sapomdp.autonomy.planners import PolicyFactory, make_policy
from sapomdp.autonomy.run_directory import RunWriter, StepRecord
from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.metrics import entropy_bits
from sapomdp.teleop.devices import InputFrame, Velocity
from sapomdp.teleop.input_trace import InputTraceWriter
from sapomdp.teleop.keymap import Action


class TeleopSession:
    """Owns the loop and the recording; one :meth:`step` per control period.

    Args:
        config: the run configuration (scene, planner, dt).
        arm: the arm (normally :class:`~sapomdp.robot.sawyer.RobosuiteSawyerArm`).
        out_dir: where ``episode.jsonl`` and ``summary.json`` go.
        observers: also receive every step (e.g. the live run explorer); closed by
            :meth:`close`.
        policy_factory: builds the policy (:func:`sapomdp.assembly.build`'s; a replay that
            inspects the planner wraps it).
    The model, policy and planner stream come from :func:`sapomdp.assembly.build` (seeded by
    ``config.episode.seed``, as in ``sapomdp demo``).
    """

    def __init__(
        self,
        config: SAConfig,
        arm: ArmBackend,
        out_dir: Path,
        observers: Sequence[StepObserver] = (),
        policy_factory: PolicyFactory = make_policy,
    ) -> None:
        self.config = config
        self._observers = tuple(observers)
        run = build(config, arm=arm, policy_factory=policy_factory)
        self.model = run.model
        self._assisted = run.arbitrator
        self.loop: SharedControlLoop = run.loop()
        self.hold_steps = config.teleop.hold_steps
        self.input_names = self.model.observation_names()
        self.assistance = True
        self.show_help = False
        self.quit_requested = False
        self.episode = 1
        self.records: list[tuple[int, StepRecord]] = []
        self._held_input = 0
        self._held_left = 0
        #: The last key action handled (``None`` before the first).
        self.last_action: Action | None = None
        #: Move and grasp presses since this episode ended (they cannot move the arm).
        self.ignored_presses = 0
        self._grasp_requested = False
        self._grasp_steps: Iterator[StepRecord] | None = None
        #: The grasp that ended this episode, once its motion is over.
        self.outcome: GraspOutcome | None = None
        #: The analog command held (m/s, workspace frame); ``None``: no analog device.
        self.velocity_mps: Velocity | None = None
        self._writer = RunWriter(out_dir, config)
        self._trace = InputTraceWriter(out_dir)
        self._trace_actions: list[Action] = []

    def apply(self, frame: InputFrame) -> None:
        """Apply a device's report: its presses in order, then its analog command (held)."""
        for action in frame.actions:
            self.handle(action)
        if frame.velocity_mps is not None:
            self.velocity_mps = frame.velocity_mps

    def handle(self, action: Action) -> None:
        """Apply one key press."""
        self.last_action = action
        self._trace_actions.append(action)
        if (action.is_move or action is Action.GRASP) and self.loop.finished:
            self.ignored_presses += 1
        elif action is Action.GRASP:
            self._grasp_requested = True
        elif action.is_move:
            name = action.value
            if name in self.input_names:  # ±z keys do nothing in 2D
                self._held_input = self.input_names.index(name)
                self._held_left = self.hold_steps
        elif action is Action.TOGGLE_ASSISTANCE:
            self.assistance = not self.assistance
            self.loop.arbitrator = self._assisted if self.assistance else self._assisted.direct()
        elif action is Action.RESET:
            self.loop.reset()
            self.episode += 1
            self._held_left = 0
            self.ignored_presses = 0
            self._grasp_requested, self._grasp_steps, self.outcome = False, None, None
            self.velocity_mps = None  # a new episode starts still, until the device reports
        elif action is Action.HELP:
            self.show_help = not self.show_help
        elif action is Action.QUIT:
            self.quit_requested = True

    def current_input(self) -> int:
        """The operator input index for this step (0 = none): a grasp request for one step,
        else the held move, decaying after ``hold_steps``."""
        if self._grasp_requested:
            self._grasp_requested = False
            return self.model.grasp
        if self._held_left <= 0:
            return 0
        self._held_left -= 1
        return self._held_input

    def last_record(self) -> StepRecord | None:
        """This episode's latest step, or ``None`` before its first."""
        if self.records and self.records[-1][0] == self.episode:
            return self.records[-1][1]
        return None

    def steps_since_grasp_ignored(self, within: int) -> int | None:
        """Steps since this episode's latest grasp request that had no object within reach
        (0: on the latest step), if one was among its last ``within`` steps; else ``None``."""
        for age, (episode, record) in enumerate(reversed(self.records[-within:])):
            if episode != self.episode:
                return None
            if record.grasp_ignored:
                return age
        return None

    def steps_in_episode(self) -> int:
        """Control steps taken in the current episode."""
        return sum(1 for ep, _ in self.records if ep == self.episode)

    def ee_position(self) -> FloatArray:
        """The end-effector position the belief uses, workspace frame, m."""
        return self.loop.ee_position

    def step(self) -> StepRecord | None:
        """One control step: with the operator's input, or one step of the grasp motion once a
        grasp was decided; ``None`` once the grasp is over (the episode has ended)."""
        self._trace.write(self._trace_actions, self.velocity_mps, step=True)
        self._trace_actions = []
        if self.outcome is not None:
            return None
        if self._grasp_steps is None:
            record = self._loop_step()
            if self.loop.finished:
                self._grasp_steps = self.loop.grasp_records()
        else:
            next_record = next(self._grasp_steps, None)
            if next_record is None:
                self.outcome = self.loop.grasp_result
                return None
            record = next_record
        self.records.append((self.episode, record))
        self._writer.write_step(record, {"episode": self.episode, "assistance": self.assistance})
        for observer in self._observers:
            observer.on_step(record, self.loop)
        return record

    def _loop_step(self) -> StepRecord:
        """One decision step: a grasp request or held key as the discrete input, else the
        analog command as a continuous one."""
        if self._grasp_requested or self.velocity_mps is None or self._held_left > 0:
            return self.loop.step(self.current_input())
        return self.loop.step_velocity(self.velocity_mps)

    def belief(self) -> dict[str, float]:
        return self.loop.belief.as_dict()

    def entropy(self) -> float:
        probs = list(self.belief().values())
        return entropy_bits(CategoricalBelief.from_probs(probs))

    def close(self) -> dict[str, Any]:
        """Close ``episode.jsonl`` and ``inputs.jsonl`` and write ``summary.json``; returns the
        summary."""
        if self._trace_actions:
            self._trace.write(self._trace_actions, self.velocity_mps, step=False)
        self._trace.close()
        self._writer.close()
        for observer in self._observers:
            observer.close()
        episodes: dict[int, list[StepRecord]] = {}
        for ep, rec in self.records:
            episodes.setdefault(ep, []).append(rec)
        summary = {
            "episodes": [
                {
                    "episode": ep,
                    "steps": len(recs),
                    "grasped": next((r.grasp for r in recs if r.grasp is not None), None),
                    "grasp_requests_ignored": sum(r.grasp_ignored for r in recs),
                    "reached": recs[-1].reached,
                    "user_inputs": sum(r.operator_input != "none" for r in recs),
                    "final_belief": recs[-1].belief,
                    "final_entropy_bits": recs[-1].entropy_bits,
                }
                for ep, recs in episodes.items()
            ],
            "steps": len(self.records),
            "planner": self.config.planner.kind.value,
            "backend": self.config.episode.backend.value,
            "space": self.config.scene.space.value,
        }
        self._writer.write_summary(summary)
        return summary
