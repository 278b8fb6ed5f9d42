"""``sapomdp teleop``: drive the simulated Sawyer from the MuJoCo viewer with shared autonomy.

The passive viewer (``mujoco.viewer.launch_passive``) shows the robosuite scene; its key
callback pushes presses onto a queue; this thread runs one control step per ``dt`` (real time),
tints each object by its belief (grey → green), and draws the belief per object (a label above
each object), the entropy, the mode and (on request) the help generated from the key map as
labels in the viewer's ``user_scn`` — all under ``viewer.lock()``. (``viewer.set_texts`` is not
used: it blocks on the viewer's mutex while holding the GIL, and deadlocks against the key
callback, which the viewer thread calls with that mutex held.)
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sapomdp.autonomy.config import SAConfig
from sapomdp.errors import UserError
from sapomdp.robot.video import belief_tints
from sapomdp.teleop.keymap import VIEWER_KEYMAP, Action, KeyMap
from sapomdp.teleop.session import PressQueue, TeleopSession

if TYPE_CHECKING:
    from sapomdp.robot.sawyer import RobosuiteSawyerArm


def require_display() -> None:
    """Raise :class:`UserError` (one line, exit status 2) when there is no X display."""
    if not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        raise UserError(
            "no display: DISPLAY is not set; run on a desktop, under `xvfb-run`, "
            "or use `sapomdp demo --backend robosuite` for a headless video"
        )


def _add_label(scn: Any, pos_world: Any, text: str) -> None:
    import mujoco

    if scn.ngeom >= scn.maxgeom:
        return
    geom = scn.geoms[scn.ngeom]
    mujoco.mjv_initGeom(
        geom,
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=np.array([0.004, 0.0, 0.0]),
        pos=np.asarray(pos_world, dtype=np.float64),
        mat=np.eye(3).flatten(),
        rgba=np.array([1.0, 1.0, 1.0, 0.6], dtype=np.float32),
    )
    geom.label = text[:99]
    scn.ngeom += 1


def _draw_labels(scn: Any, arm: RobosuiteSawyerArm, session: TeleopSession, keymap: KeyMap) -> None:
    """Belief per object (above each object), entropy and mode, and the help, as 3-D labels in
    the viewer's ``user_scn`` (call under ``viewer.lock()``)."""
    scn.ngeom = 0
    belief = session.belief()
    for name, p in belief.items():
        above = arm.objects_ws[name] + np.array([0.0, 0.0, 0.12])
        _add_label(scn, arm.frame.to_world(above), f"{name}  {p:.2f}")
    info = f"H(b) = {session.entropy():.2f} bits   " + "   ".join(session.status_lines())
    _add_label(scn, arm.frame.to_world((0.55, -0.35, 1.25)), info)
    if session.show_help:
        for i, line in enumerate(keymap.help_lines()):
            _add_label(scn, arm.frame.to_world((0.55, -0.35, 1.20 - 0.035 * i)), line)
    else:
        _add_label(
            scn, arm.frame.to_world((0.55, -0.35, 1.20)), f"{keymap.keys_for(Action.HELP)[0]}: help"
        )


def run_viewer_teleop(
    config: SAConfig,
    out_dir: Path,
    keymap: KeyMap = VIEWER_KEYMAP,
    max_seconds: float | None = None,
    hold_steps: int = 3,
) -> dict[str, object]:
    """Run a session until quit, the window closes, or ``max_seconds`` (wall clock) pass.

    Returns the session summary (also written to ``out_dir/summary.json``).
    """
    require_display()
    import mujoco
    import mujoco.viewer

    from sapomdp.robot.sawyer import RobosuiteSawyerArm

    arm = RobosuiteSawyerArm.from_config(config)
    presses = PressQueue()

    def on_key(code: int) -> None:
        action = keymap.action_for(code)
        if action is not None:
            presses.push(action)

    session = TeleopSession(config, arm, out_dir, hold_steps=hold_steps)
    print("sapomdp teleop keys:\n" + keymap.help_text(), flush=True)
    start = time.monotonic()
    try:
        with mujoco.viewer.launch_passive(
            arm.mj_model, arm.mj_data, key_callback=on_key, show_left_ui=False, show_right_ui=False
        ) as viewer:
            with viewer.lock():
                viewer.opt.geomgroup[0] = 0  # hide robosuite's collision geoms (group 0)
            next_tick = time.monotonic()
            while viewer.is_running() and not session.quit_requested:
                if max_seconds is not None and time.monotonic() - start > max_seconds:
                    break
                for action in presses.drain():
                    session.handle(action)
                with viewer.lock():  # the viewer thread reads model, data and user_scn
                    record = session.step()
                    belief = session.belief()
                    arm.set_tints(belief_tints(belief))
                    _draw_labels(viewer.user_scn, arm, session, keymap)
                viewer.sync()
                if record is None:  # reached: idle until reset/quit
                    time.sleep(config.model.dt)
                next_tick += config.model.dt
                time.sleep(max(0.0, next_tick - time.monotonic()))
                if next_tick < time.monotonic() - 1.0:  # far behind (slow machine): resync
                    next_tick = time.monotonic()
    finally:
        summary = session.close()
        arm.close()
    return summary
