"""The composition root: :func:`build` makes every part of a run from its configuration —
model, policy, arbitration, arm, operator — with every random stream derived once from
``episode.seed`` (:class:`~sapomdp.autonomy.run.RandomStreams`). ``sapomdp demo``, sweeps,
teleop, the ROS node and the bench all start here, so the same seed means the same planner and
operator streams everywhere."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.autonomy.arm import ArmBackend
from sapomdp.autonomy.episode import EpisodeResult, StepObserver, run_episode
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.operators import make_operator
from sapomdp.autonomy.planners import ArbitrationMode, make_policy
from sapomdp.autonomy.run import RandomStreams, Run
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.config import ArmKind, SAConfig
from sapomdp.core.policy import Policy
from sapomdp.robot.kinematic import KinematicArm

#: Builds the policy for a model: ``(config, model, planner_seed) -> (policy, arbitration)``.
PolicyFactory = Callable[[SAConfig, SharedAutonomyPOMDP, int], tuple[Policy[Any], ArbitrationMode]]


def make_arm(config: SAConfig) -> ArmBackend:
    """The arm ``config.episode.backend`` names."""
    if config.episode.backend is ArmKind.KINEMATIC:
        return KinematicArm(
            np.asarray(config.scene.workspace_low, dtype=np.float64),
            np.asarray(config.scene.workspace_high, dtype=np.float64),
            max_step=config.model.step_size,
        )
    if config.episode.backend is ArmKind.ROBOSUITE:
        from sapomdp.robot.sawyer import RobosuiteSawyerArm  # lazy: imports MuJoCo

        return RobosuiteSawyerArm.from_config(config)
    raise AssertionError(f"unhandled arm {config.episode.backend}")


def build(
    config: SAConfig,
    *,
    arm: ArmBackend | None = None,
    policy_factory: PolicyFactory = make_policy,
) -> Run:
    """Every part of a run. ``arm`` replaces the configured one (a real or external arm, or
    one shared between runs); the caller keeps ownership of an arm it hands in."""
    streams = RandomStreams.from_seed(config.episode.seed)
    model = SharedAutonomyPOMDP.from_config(config)
    policy, arbitration = policy_factory(config, model, streams.planner_seed)
    return Run(
        config=config,
        model=model,
        policy=policy,
        arbitration=arbitration,
        arm=make_arm(config) if arm is None else arm,
        operator=make_operator(config),
        streams=streams,
        owns_arm=arm is None,
    )


def run_config(
    config: SAConfig,
    out_dir: Path | None = None,
    *,
    arm: ArmBackend | None = None,
    observers: Sequence[StepObserver] = (),
    on_progress: Callable[[StepRecord], None] | None = None,
) -> EpisodeResult:
    """Build the run for ``config`` and run one episode (:func:`run_episode`); closes the arm
    unless it was handed in."""
    with build(config, arm=arm) as run:
        return run_episode(run, out_dir, observers=observers, on_progress=on_progress)
