"""The parts of one run and the random streams they draw from, all derived once from
``episode.seed`` (see :func:`sapomdp.assembly.build`, the one place that builds them), and
:meth:`Run.loop`, the one place that puts them together into a shared-control loop."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sapomdp.autonomy.arbitration import Arbitrator
from sapomdp.autonomy.arm import ArmBackend
from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.belief_filter import BeliefFilter
from sapomdp.autonomy.goal_set import GoalTracker
from sapomdp.autonomy.loop import SharedControlLoop
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.operators import SimulatedOperator
from sapomdp.config import SAConfig
from sapomdp.core.policy import Policy


@dataclass(frozen=True)
class RandomStreams:
    """The independent streams of a run, from ``SeedSequence(episode.seed).spawn(2)``:
    the simulated operator's generator and the planner's 32-bit seed."""

    operator_seed: np.random.SeedSequence
    planner_seed: int

    @classmethod
    def from_seed(cls, seed: int) -> RandomStreams:
        operator, planner = np.random.SeedSequence(seed).spawn(2)
        return cls(operator, int(planner.generate_state(1)[0]))

    def operator_rng(self) -> np.random.Generator:
        """A fresh generator for the operator (the same draws each time it is asked for)."""
        return np.random.default_rng(self.operator_seed)


@dataclass(frozen=True)
class Run:
    """Everything one shared-autonomy run needs. :meth:`close` releases the arm if the run
    owns it (``owns_arm``: it was built from the config, not handed in).

    Attributes:
        config: the validated configuration.
        model: the SAPOMDP the planner plans in.
        policy: the assistance policy (reads the belief, never mutates it).
        arbitrator: how the policy's action and the operator's input combine.
        belief_filter: the goal belief's prior and exact update (the loop's and the bench's).
        arm: the arm backend.
        operator: the simulated operator (ignored when a person drives).
        streams: the random streams, derived from ``config.episode.seed``.
        owns_arm: :meth:`close` closes the arm.
        goal_tracker: how the goals follow the arm's objects (``None``: as configured).
    """

    config: SAConfig
    model: SharedAutonomyPOMDP
    policy: Policy[GoalBelief]
    arbitrator: Arbitrator
    belief_filter: BeliefFilter
    arm: ArmBackend
    operator: SimulatedOperator
    streams: RandomStreams
    owns_arm: bool = True
    goal_tracker: GoalTracker | None = None

    def loop(self) -> SharedControlLoop:
        """A shared-control loop of these parts, at the start of its first episode (the arm
        reset to ``scene.ee_start``, the belief at the prior, the first action planned). The
        arm and the policy are this run's: one loop at a time."""
        return SharedControlLoop(
            self.model,
            self.arm,
            self.policy,
            self.arbitrator,
            self.belief_filter,
            np.asarray(self.config.scene.ee_start, dtype=np.float64),
            self.goal_tracker,
        )

    def close(self) -> None:
        if self.owns_arm:
            self.arm.close()

    def __enter__(self) -> Run:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
