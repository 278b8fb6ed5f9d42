"""``sapomdp ros``: run the shared-control loop as a ROS 1 node (see :mod:`sapomdp.ros.node`)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from sapomdp.commands._config_args import PERSON_FACING_DEFAULTS, add_config_arguments
from sapomdp.commands.view import (
    add_live_arguments,
    check_live_arguments,
    keep_serving,
    open_live,
)
from sapomdp.errors import UserError

if TYPE_CHECKING:
    from sapomdp.autonomy.episode import StepObserver
    from sapomdp.config import SAConfig

NAME = "ros"
HELP = (
    "Run the shared-control loop as a ROS 1 node: Twist operator input in; belief, entropy, "
    "goal, command and RViz markers out. ROS private params (~config, ~set, ~mode, ...) "
    "override these options."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from sapomdp.ros.parameters import Mode

    add_config_arguments(parser)
    parser.add_argument(
        "--mode",
        choices=[m.value for m in Mode],
        default=Mode.SIM.value,
        help="sim: simulate the arm in the node; external: command a separate arm over topics",
    )
    parser.add_argument("--backend", help="sim-mode arm backend (overrides episode.backend)")
    parser.add_argument(
        "--input-topic", default="/cmd_vel", help="operator geometry_msgs/Twist topic"
    )
    parser.add_argument(
        "--pose-topic",
        default="~ee_pose_in",
        help="external mode: end-effector geometry_msgs/PoseStamped topic",
    )
    parser.add_argument(
        "--objects-topic",
        default="~objects_in",
        help="external mode: visualization_msgs/MarkerArray of the objects present now (the "
        "goals follow it; docs/moving-goals.md)",
    )
    parser.add_argument("--true-goal", help="object the operator wants; enables ~cross_entropy")
    parser.add_argument(
        "--max-steps",
        type=int,
        default=0,
        help="stop after this many steps (0: run until shutdown)",
    )
    parser.add_argument(
        "--master-wait",
        type=float,
        default=10.0,
        metavar="S",
        help="wait this long for a ROS master at start-up (default 10 s)",
    )
    add_live_arguments(parser)
    parser.add_argument(
        "ros_args",
        nargs="*",
        metavar="NAME:=VALUE",
        help="ROS remappings and private params as rosrun/roslaunch pass them (_mode:=sim, "
        "__name:=other, cmd_vel:=/teleop)",
    )


def run(args: argparse.Namespace) -> int:
    from sapomdp.ros.node import run_node
    from sapomdp.ros.parameters import Mode, NodeSettings

    bad = [a for a in args.ros_args if ":=" not in a]
    if bad:
        raise UserError(f"unexpected argument {bad[0]!r}; ROS arguments look like name:=value")
    if args.max_steps < 0:
        raise UserError(f"--max-steps must be ≥ 0, got {args.max_steps}")
    if not args.master_wait >= 0:
        raise UserError(f"--master-wait must be ≥ 0 s, got {args.master_wait}")
    settings = NodeSettings(
        config_path=None if args.config is None else str(args.config),
        overrides=(*PERSON_FACING_DEFAULTS, *args.overrides),
        mode=Mode(args.mode),
        backend=args.backend,
        input_topic=args.input_topic,
        pose_topic=args.pose_topic,
        objects_topic=args.objects_topic,
        true_goal=args.true_goal,
        max_steps=args.max_steps,
        master_wait_s=args.master_wait,
        ros_argv=("sapomdp-ros", *args.ros_args),
    )
    check_live_arguments(args)
    if not args.live:
        return run_node(settings)
    lives: list[StepObserver] = []

    def live_explorer(config: SAConfig) -> StepObserver:
        lives.append(open_live(args, config, "ros", NAME))
        return lives[-1]

    status = run_node(settings, live_explorer)
    if lives:
        keep_serving(args, NAME)
    return status
