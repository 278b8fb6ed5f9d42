"""What the moving-goals tests share: the paper's objects and an external arm without ROS."""

from __future__ import annotations

import threading

import numpy as np

from sapomdp.ros.external_arm import ExternalArm

#: the paper's objects (configs/paper.toml), centres in the workspace frame, m
PAPER = {"bowl": (0.62, -0.15, 0.83), "spoon": (0.48, 0.20, 0.81), "lemon": (0.70, 0.16, 0.83)}


def integrating_arm(start: tuple[float, float, float], dt: float) -> ExternalArm:
    """The ROS node's external arm without ROS: its pose follows its commands at once
    (``dt`` s times the commanded velocity), its objects are fed with ``on_objects`` as the
    object topic would."""
    pose = [np.asarray(start, dtype=np.float64)]

    def publish(velocity: tuple[float, float, float]) -> None:
        pose[0] = pose[0] + dt * np.asarray(velocity)
        arm.on_pose(pose[0])

    arm = ExternalArm(publish, dt, 0.0, threading.Event())
    arm.on_pose(pose[0])
    return arm
