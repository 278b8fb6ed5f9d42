"""Where the viewer's camera looks: the operator's view of the table, fitted to the window.

MuJoCo's passive viewer starts with ``mjv_defaultCamera`` — looking at the world origin (the
floor below the centre of the table) from 2 m — and only frames the model when it loads one from
a file, so the camera has to be set. :data:`OPERATOR_VIEW` is close to the demo video's view
(:class:`~sapomdp.robot.robosuite_arm.CameraView`): across the table toward the robot, from the
operator's side. :func:`fitted_view` moves it back when the window is narrower than the view
was framed for, so the table, the arm and every object stay in frame at any window size.

:func:`screen_point` maps a point of the window to the world, for overlay text that must stay
at a fixed place on screen.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from sapomdp.autonomy.arm import Vec3
from sapomdp.robot.robosuite_arm import CameraView

#: The view the viewer opens with: the demo video's camera (:class:`CameraView`'s defaults)
#: turned 5° and moved back and up so the raised arm stays in frame, with the scene right of
#: centre, leaving the top-left corner to the status panel.
OPERATOR_VIEW = CameraView(
    lookat_world=(-0.2, -0.15, 1.05), distance=1.9, azimuth=150.0, elevation=-28.0
)

#: Width / height :data:`OPERATOR_VIEW` is framed for (the 853 × 533 window MuJoCo opens on a
#: 1280 × 800 screen).
FRAMED_ASPECT = 16.0 / 10.0


def fitted_view(
    view: CameraView, width: int, height: int, framed_aspect: float = FRAMED_ASPECT
) -> CameraView:
    """``view`` for a ``width`` × ``height`` pixel window: when the window is narrower than
    ``framed_aspect``, the distance grows by ``framed_aspect / aspect`` so the horizontal extent
    at the look-at point stays (the vertical field of view is fixed); otherwise unchanged."""
    if width <= 0 or height <= 0:
        return view
    aspect = width / height
    if aspect >= framed_aspect:
        return view
    return replace(view, distance=view.distance * framed_aspect / aspect)


def apply_view(cam: Any, view: CameraView) -> None:
    """Point a ``mujoco.MjvCamera`` (made free) along ``view``."""
    import mujoco

    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = view.lookat_world
    cam.distance = view.distance
    cam.azimuth = view.azimuth
    cam.elevation = view.elevation


def camera_axes(view: CameraView) -> tuple[Vec3, Vec3, Vec3, Vec3]:
    """The camera's position (world frame, m) and its forward, right and up unit vectors,
    as MuJoCo places a free camera (``mjv_updateCamera``)."""
    az, el = math.radians(view.azimuth), math.radians(view.elevation)
    forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    up = np.array([-math.sin(el) * math.cos(az), -math.sin(el) * math.sin(az), math.cos(el)])
    right = np.cross(forward, up)
    position = np.asarray(view.lookat_world, dtype=np.float64) - view.distance * forward
    return position, forward, right, up


def screen_point(
    view: CameraView, fovy_deg: float, aspect: float, sx: float, sy: float, depth: float
) -> Vec3:
    """The world point (m) at ``depth`` m in front of the camera that appears at normalised
    window coordinates ``sx``, ``sy`` (−1 = left / bottom edge, +1 = right / top edge) for a
    vertical field of view of ``fovy_deg`` degrees and a window of width / height ``aspect``."""
    position, forward, right, up = camera_axes(view)
    half_h = math.tan(math.radians(fovy_deg) / 2.0)
    offset = forward + sx * half_h * aspect * right + sy * half_h * up
    return np.asarray(position + depth * offset, dtype=np.float64)
