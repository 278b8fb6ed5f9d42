"""``sapomdp teleop``: drive the simulated Sawyer from the MuJoCo viewer with shared autonomy.

The passive viewer (``mujoco.viewer.launch_passive``) shows the robosuite scene; its key
callback pushes presses onto a :class:`~sapomdp.teleop.devices.KeyQueue` (the viewer's input
device); this thread runs one control step per ``dt`` (real time),
tints each object by its belief (grey → green) and redraws the overlay
(:mod:`sapomdp.teleop.overlay`: belief, entropy, mode, last input, what happened, help) under
``viewer.lock()``, then calls ``viewer.sync()`` — the viewer draws only what the last ``sync``
copied, so the picture changes once per control step (10 frames/s at ``dt`` = 0.1 s) and again
whenever a key or a window resize changes the overlay.

The camera starts on the operator's view of the table (:mod:`sapomdp.teleop.framing`) and is
fitted again whenever the window size changes; in between, the mouse moves it as usual.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.episode import StepObserver
from sapomdp.errors import UserError
from sapomdp.robot.sawyer import CameraView
from sapomdp.robot.video import belief_tints
from sapomdp.teleop.devices import InputDevice, KeyQueue
from sapomdp.teleop.framing import OPERATOR_VIEW, apply_view, fitted_view
from sapomdp.teleop.keymap import VIEWER_KEYMAP, KeyMap
from sapomdp.teleop.overlay import draw_overlay, panel_lines
from sapomdp.teleop.session import TeleopSession
from sapomdp.teleop.status import session_status

if TYPE_CHECKING:
    from sapomdp.robot.sawyer import RobosuiteSawyerArm


def require_display() -> None:
    """Raise :class:`UserError` (one line, exit status 2) when there is no X display."""
    if not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        raise UserError(
            "no display: DISPLAY is not set; run on a desktop, under `xvfb-run`, "
            "or use `sapomdp demo --backend robosuite` for a headless video"
        )


def _current_view(cam: Any) -> CameraView:
    """The ``CameraView`` a free ``mujoco.MjvCamera`` is at now (the mouse may have moved it)."""
    x, y, z = (float(v) for v in cam.lookat)
    return CameraView((x, y, z), float(cam.distance), float(cam.azimuth), float(cam.elevation))


def _viewport_size(viewer: Any) -> tuple[int, int]:
    """The 3-D area of the viewer window, (width, height) in framebuffer pixels."""
    rect = viewer.viewport
    return (0, 0) if rect is None else (int(rect.width), int(rect.height))


def _redraw(viewer: Any, arm: RobosuiteSawyerArm, session: TeleopSession, keymap: KeyMap) -> None:
    """Tints and overlay for the current state (call under ``viewer.lock()``)."""
    belief = session.belief()
    arm.set_tints(belief_tints(belief))
    lines = panel_lines(session_status(session, keymap), keymap, session.show_help)
    labels = {name: (arm.frame.to_world(arm.objects_ws[name]), p) for name, p in belief.items()}
    fovy = float(arm.mj_model.vis.global_.fovy)
    draw_overlay(
        viewer.user_scn, _current_view(viewer.cam), fovy, _viewport_size(viewer), lines, labels
    )


def run_viewer_teleop(
    config: SAConfig,
    out_dir: Path,
    keymap: KeyMap = VIEWER_KEYMAP,
    max_seconds: float | None = None,
    device: InputDevice | None = None,
    device_keymap: KeyMap | None = None,
    observers: Sequence[StepObserver] = (),
) -> dict[str, object]:
    """Run a session until quit, the window closes, or ``max_seconds`` (wall clock) pass.

    ``max_seconds`` counts from the moment the window is shown: a participant's trial does not
    lose the viewer's start-up (seconds under software GL on a busy machine).

    ``device`` (a gamepad or SpaceMouse, named in the overlay by ``device_keymap``) is polled
    once per control step beside the keypad. Prints the key help first and the frame rate the
    viewer was given at the end. Returns the session summary (also written to
    ``out_dir/summary.json``). ``observers`` receive every step (the live run explorer).
    """
    require_display()
    import mujoco.viewer

    from sapomdp.robot.sawyer import RobosuiteSawyerArm

    arm = RobosuiteSawyerArm.from_config(config)
    keys = KeyQueue(keymap)
    shown_keymap = keymap if device_keymap is None else device_keymap
    session = TeleopSession(config, arm, out_dir, observers)
    print("sapomdp teleop keys:\n" + shown_keymap.help_text(), flush=True)
    dt = config.model.dt
    frames = 0
    shown_at = time.monotonic()
    try:
        with mujoco.viewer.launch_passive(
            arm.mj_model,
            arm.mj_data,
            key_callback=keys.push_code,
            show_left_ui=False,
            show_right_ui=False,
        ) as viewer:
            with viewer.lock():
                viewer.opt.geomgroup[0] = 0  # hide robosuite's collision geoms (group 0)
            framed_for = (-1, -1)
            next_tick = shown_at = time.monotonic()
            while viewer.is_running() and not session.quit_requested:
                now = time.monotonic()
                if max_seconds is not None and now - shown_at > max_seconds:
                    break
                frame = keys.poll()
                session.apply(frame)
                size = _viewport_size(viewer)
                tick = now >= next_tick
                if not (tick or frame.actions or size != framed_for):
                    time.sleep(min(0.02, max(0.0, next_tick - now)))
                    continue
                with viewer.lock():  # the viewer thread reads model, data, camera and user_scn
                    if size != framed_for:
                        apply_view(viewer.cam, fitted_view(OPERATOR_VIEW, *size))
                        framed_for = size
                    if tick:
                        if device is not None:
                            session.apply(device.poll())
                        session.step()
                    _redraw(viewer, arm, session, shown_keymap)
                viewer.sync()
                frames += 1
                if tick:
                    next_tick += dt
                    if next_tick < time.monotonic() - 1.0:  # far behind (slow machine): resync
                        next_tick = time.monotonic()
    finally:
        shown_s = max(1e-9, time.monotonic() - shown_at)
        summary = session.close()
        arm.close()
        if device is not None:
            device.close()
    print(f"viewer: {frames} frames in {shown_s:.1f} s ({frames / shown_s:.1f} frames/s)")
    return summary
