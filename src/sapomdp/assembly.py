"""The composition root: :func:`build` makes every part of a run from its configuration —
model, policy, arbitrator, belief filter (likelihoods, prior, silence model), arm, operator —
with every random stream derived once from ``episode.seed``
(:class:`~sapomdp.autonomy.run.RandomStreams`); :meth:`Run.loop
<sapomdp.autonomy.run.Run.loop>` puts them together. ``sapomdp demo``, sweeps, teleop, the ROS
node, the Gymnasium environments and the bench all start here, so the same seed means the same
planner and operator streams everywhere, and no part reads the configuration after this."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from sapomdp.autonomy.arbitration import ArbitrationMode, Arbitrator
from sapomdp.autonomy.arm import ArmBackend
from sapomdp.autonomy.belief_filter import make_belief_filter
from sapomdp.autonomy.episode import EpisodeResult, StepObserver, run_episode
from sapomdp.autonomy.goal_set import GoalTracker
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.operators import make_operator
from sapomdp.autonomy.planners import PolicyFactory, make_policy
from sapomdp.autonomy.run import RandomStreams, Run
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.config import ArmKind, SAConfig
from sapomdp.robot.kinematic import KinematicArm


def make_arm(config: SAConfig) -> ArmBackend:
    """The arm ``config.episode.backend`` names."""
    if config.episode.backend is ArmKind.KINEMATIC:
        return KinematicArm(
            np.asarray(config.scene.workspace_low, dtype=np.float64),
            np.asarray(config.scene.workspace_high, dtype=np.float64),
            max_step=config.model.step_size,
        )
    if config.episode.backend is ArmKind.ROBOSUITE:
        from sapomdp.robot.robosuite_arm import RobosuiteArm  # lazy: imports MuJoCo

        return RobosuiteArm.from_config(config)
    raise AssertionError(f"unhandled arm {config.episode.backend}")


def make_arbitrator(config: SAConfig, mode: ArbitrationMode) -> Arbitrator:
    """The arbitrator of ``mode`` (the policy factory's) with ``config.arbitration``'s fixed
    weight and start of assistance."""
    return Arbitrator(mode, config.arbitration.weight, config.arbitration.assist_from)


def build(
    config: SAConfig,
    *,
    arm: ArmBackend | None = None,
    policy_factory: PolicyFactory = make_policy,
) -> Run:
    """Every part of a run (:meth:`Run.loop <sapomdp.autonomy.run.Run.loop>` makes its
    loop). ``arm`` replaces the configured one (a real or external arm, or one shared between
    runs); the caller keeps ownership of an arm it hands in."""
    streams = RandomStreams.from_seed(config.episode.seed)
    model = SharedAutonomyPOMDP.from_config(config)
    policy, mode = policy_factory(config, model, streams.planner_seed)
    return Run(
        config=config,
        model=model,
        policy=policy,
        arbitrator=make_arbitrator(config, mode),
        belief_filter=make_belief_filter(config, model),
        arm=make_arm(config) if arm is None else arm,
        operator=make_operator(config),
        streams=streams,
        owns_arm=arm is None,
        goal_tracker=GoalTracker.from_config(config),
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
