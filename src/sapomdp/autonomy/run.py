"""The parts of one run and the random streams they draw from, all derived once from
``episode.seed`` (see :func:`sapomdp.assembly.build`, the one place that builds them)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sapomdp.autonomy.arm import ArmBackend
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.operators import SimulatedOperator
from sapomdp.autonomy.planners import ArbitrationMode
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
        arbitration: how the policy's action and the operator's input combine.
        arm: the arm backend.
        operator: the simulated operator (ignored when a person drives).
        streams: the random streams, derived from ``config.episode.seed``.
        owns_arm: :meth:`close` closes the arm.
    """

    config: SAConfig
    model: SharedAutonomyPOMDP
    policy: Policy[Any]
    arbitration: ArbitrationMode
    arm: ArmBackend
    operator: SimulatedOperator
    streams: RandomStreams
    owns_arm: bool = True

    def close(self) -> None:
        if self.owns_arm:
            self.arm.close()

    def __enter__(self) -> Run:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
