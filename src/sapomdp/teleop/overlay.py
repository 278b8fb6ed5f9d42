"""The viewer overlay: status text fixed in the window's top-left corner and a belief label
above each object, drawn as labelled geoms in the passive viewer's ``user_scn``.

MuJoCo draws a geom's label as white text on a black box at the geom's projected position, in
a fixed pixel size, on top of the scene. Placing invisible geoms at window positions
(:func:`~sapomdp.teleop.framing.screen_point`) just in front of the camera therefore gives a
text panel that stays put while the arm moves and when the window is resized. (The viewer's own
text overlay, ``Handle.set_texts``, is not used: called once per control step in mujoco 3.3.7
under Xvfb, it slowed each ``sync`` from about 10 ms to 300–400 ms, and with keys arriving the
session hung.)
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping
from typing import Any

import numpy as np

from sapomdp.autonomy.arm import Vec3
from sapomdp.robot.robosuite_arm import CameraView
from sapomdp.teleop.framing import screen_point
from sapomdp.teleop.keymap import KeyMap
from sapomdp.teleop.status import SessionStatus, text_bar

#: Distance in front of the camera of the overlay's anchor geoms, m (beyond the near plane,
#: nearer than anything in the scene).
PANEL_DEPTH = 0.3

#: Line pitch and margin of the status panel, pixels.
LINE_PX = 22
MARGIN_PX = 14

#: Width of one character of MuJoCo's label font, pixels: a conservative bound (measured
#: 7.25 px per character on average over the post-grasp line under Xvfb, mujoco 3.3.7).
CHAR_PX = 8

#: Height of an object's belief label above the object's centre, m.
LABEL_HEIGHT = 0.12

_MAX_LABEL = 99  # mjvGeom.label holds 100 characters


def panel_lines(status: SessionStatus, keymap: KeyMap, show_help: bool) -> list[str]:
    """The status panel, top to bottom: belief per object (with a bar), entropy, mode, last
    input, what happened, then the help (or the key that shows it)."""
    width = max((len(name) for name in status.belief), default=0)
    lines = [f"belief   (episode {status.episode}, step {status.steps})"]
    lines += [f"{n:<{width}}  {p:4.2f}  {text_bar(p)}" for n, p in status.belief.items()]
    lines.append(f"entropy  {status.entropy_bits:.2f} bits")
    lines.append(f"mode  {status.mode}")
    lines.append(f"last input  {status.last_input}")
    lines.append(status.event)
    lines += keymap.help_lines() if show_help else [status.help_hint]
    return lines


def fit_lines(lines: list[str], width_px: int) -> list[str]:
    """``lines`` wrapped to a window ``width_px`` wide (the panel's margin on both sides), so
    none runs off its right edge: a long line breaks at its " - " (what happened - what to do
    next) and then between words; continuation lines are indented by two spaces."""
    columns = max(20, (width_px - 2 * MARGIN_PX) // CHAR_PX)
    fitted: list[str] = []
    for line in lines:
        if len(line) <= columns:
            fitted.append(line)
            continue
        parts = line.split(" - ")
        for k, part in enumerate(parts):
            fitted += textwrap.wrap(
                part,
                width=columns,
                initial_indent="" if k == 0 else "  ",
                subsequent_indent="  ",
                break_on_hyphens=False,
            )
    return fitted


def _add_label(scn: Any, pos_world: Vec3, text: str) -> None:
    """One invisible geom at ``pos_world`` (m) carrying ``text`` as its label."""
    import mujoco

    if scn.ngeom >= scn.maxgeom:
        raise RuntimeError(f"the viewer's user scene is full ({scn.maxgeom} geoms)")
    geom = scn.geoms[scn.ngeom]
    mujoco.mjv_initGeom(
        geom,
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=np.array([0.0005, 0.0, 0.0]),
        pos=np.asarray(pos_world, dtype=np.float64),
        mat=np.eye(3).flatten(),
        rgba=np.array([0.0, 0.0, 0.0, 0.0], dtype=np.float32),
    )
    geom.label = text[:_MAX_LABEL]
    scn.ngeom += 1


def draw_overlay(
    scn: Any,
    view: CameraView,
    fovy_deg: float,
    size_px: tuple[int, int],
    lines: list[str],
    object_labels: Mapping[str, tuple[Vec3, float]],
) -> None:
    """Replace the geoms of ``scn`` (the viewer's ``user_scn``; call under ``viewer.lock()``)
    with the panel ``lines`` (wrapped to the window's width, :func:`fit_lines`) in the top-left
    corner of a ``size_px`` = (width, height) pixel
    window seen through ``view``, and a ``"name  p"`` label above each object
    (``name → (centre in the world frame in m, probability)``)."""
    width, height = size_px
    scn.ngeom = 0
    if width <= 0 or height <= 0:
        return
    aspect = width / height
    sx = -1.0 + 2.0 * MARGIN_PX / width
    for i, line in enumerate(fit_lines(lines, width)):
        sy = 1.0 - 2.0 * (MARGIN_PX + LINE_PX * (i + 1)) / height
        _add_label(scn, screen_point(view, fovy_deg, aspect, sx, sy, PANEL_DEPTH), line)
    for name, (centre, p) in object_labels.items():
        above = np.asarray(centre, dtype=np.float64) + np.array([0.0, 0.0, LABEL_HEIGHT])
        _add_label(scn, above, f"{name}  {p:.2f}")
