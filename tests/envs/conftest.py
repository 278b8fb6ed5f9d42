"""The environment's Sawyer tests render offscreen."""

from __future__ import annotations

import os

from sapomdp.robot.gl_backend import select_gl_backend

# MuJoCo fixes its OpenGL backend when first imported; choose an offscreen one first.
if "MUJOCO_GL" not in os.environ:
    select_gl_backend()
