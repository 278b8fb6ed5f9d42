"""What a teleoperation display shows: one snapshot of the session, as plain values and text.

Both displays — the overlay in the MuJoCo viewer (:mod:`sapomdp.teleop.overlay`) and the live
terminal (:mod:`sapomdp.teleop.live_terminal`) — render a :class:`SessionStatus`, so they say
the same thing in the same words, with the keys of their own key map. Text is ASCII (the MuJoCo
label font has no other glyphs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sapomdp.teleop.keymap import Action, KeyMap
from sapomdp.teleop.session import TeleopSession


@dataclass(frozen=True)
class SessionStatus:
    """A session at one moment.

    Attributes:
        belief: object name → probability that it is the operator's goal.
        entropy_bits: entropy of the goal belief, bits.
        ee_position: end-effector (grip site) position, workspace frame, m.
        mode: ``"assisted"`` (shared autonomy) or ``"direct"`` (operator only).
        episode: episode number, from 1.
        steps: control steps taken in this episode.
        last_input: the last key pressed and what it does (``"none yet"`` before the first),
            or an analog device's command while it is not at rest (m/s).
        event: what happened, and what the operator can do next.
        help_hint: the key that shows the help, e.g. ``"h: help"``.
    """

    belief: dict[str, float]
    entropy_bits: float
    ee_position: tuple[float, float, float]
    mode: str
    episode: int
    steps: int
    last_input: str
    event: str
    help_hint: str


#: How long an answer to a refused request ("grasp ignored: ...") stays on the display, s of
#: control time. Teleop runs its control steps at the real-time pace (Δt each, or slower), so
#: this is at least as long in wall time: long enough to read the line.
REFUSAL_SHOWN_S = 2.0


def _key(keymap: KeyMap, action: Action) -> str:
    keys = keymap.keys_for(action)
    return keys[0] if keys else "?"


def session_status(session: TeleopSession, keymap: KeyMap) -> SessionStatus:
    """The snapshot of ``session``, naming keys as ``keymap`` labels them."""
    belief = session.belief()
    action = session.last_action
    last_input = "none yet" if action is None else f"{action.value} ({_key(keymap, action)})"
    v = session.velocity_mps
    if v is not None and any(v):
        last_input = f"velocity {v[0]:+.3f} {v[1]:+.3f} {v[2]:+.3f} m/s"
    last = session.last_record()
    next_steps = f"{_key(keymap, Action.RESET)}: new episode, {_key(keymap, Action.QUIT)}: quit"
    grasp_key = _key(keymap, Action.GRASP)
    shown_steps = math.ceil(REFUSAL_SHOWN_S / session.model.dt - 1e-9)
    refused = session.steps_since_grasp_ignored(within=shown_steps) is not None
    if session.outcome is not None:
        o = session.outcome
        lift = "" if o.lift_height_m is None else f", lifted {100 * o.lift_height_m:.0f} cm"
        held = "grasped" if o.held else "missed"
        event = f"{held} the {o.object_name}{lift} - {next_steps}"
        if session.ignored_presses:
            event = f"episode over, {session.ignored_presses} keys ignored: {event}"
    elif last is not None and last.grasp is not None:
        event = f"grasping the {last.grasp}: {last.grasp_phase or 'start'}"
    elif last is not None and last.reached is not None:
        event = f"over the {last.reached} - {grasp_key}: grasp it"
    elif refused:
        event = f"grasp ignored: no object within reach - steer closer, then {grasp_key}"
    elif session.steps_in_episode() == 0:
        event = "ready - press a move key to steer"
    elif session.assistance and session.loop.robot_waiting:
        event = "the robot waits for your first input - press a move key to steer"
    else:
        likely = max(belief, key=lambda name: belief[name])
        event = f"moving; most likely goal: {likely} ({belief[likely]:.2f})"
    ee = session.ee_position()
    return SessionStatus(
        belief=belief,
        entropy_bits=session.entropy(),
        ee_position=(float(ee[0]), float(ee[1]), float(ee[2])),
        mode="assisted" if session.assistance else "direct",
        episode=session.episode,
        steps=session.steps_in_episode(),
        last_input=last_input,
        event=event,
        help_hint=f"{_key(keymap, Action.HELP)}: help",
    )


def text_bar(probability: float, width: int = 20, fill: str = "#", empty: str = ".") -> str:
    """``probability`` in [0, 1] as a bar of ``width`` characters."""
    n = round(min(max(probability, 0.0), 1.0) * width)
    return fill * n + empty * (width - n)
