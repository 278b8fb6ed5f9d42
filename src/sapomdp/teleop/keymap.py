"""Keyboard bindings for teleoperation, and the help text generated from them.

The MuJoCo viewer keeps its own shortcuts while a ``key_callback`` is installed (every letter
toggles a visualisation or rendering flag, ``0``–``5`` toggle geom groups, Space pauses,
Backspace resets, arrows step, ``[``/``]`` switch cameras, ``-``/``=`` change speed, F1–F7 open
panels, Tab hides the UI, Esc frees the camera). :data:`VIEWER_KEYMAP` therefore uses the
numeric keypad, which the viewer does not bind. :data:`TERMINAL_KEYMAP` is for the raw-tty
reader, where letters are free.

Directions are in the workspace frame: +x away from the robot over the table, +y to the
robot's left, +z up.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from enum import StrEnum

from sapomdp.config import TerminalKeys


class Action(StrEnum):
    """What a key does."""

    MOVE_POS_X = "+x"
    MOVE_NEG_X = "-x"
    MOVE_POS_Y = "+y"
    MOVE_NEG_Y = "-y"
    MOVE_POS_Z = "+z"
    MOVE_NEG_Z = "-z"
    GRASP = "grasp"
    RESET = "reset"
    TOGGLE_ASSISTANCE = "assistance"
    HELP = "help"
    QUIT = "quit"

    @property
    def is_move(self) -> bool:
        return self.value[0] in "+-"


#: What each action does, for the help text.
DESCRIPTIONS: dict[Action, str] = {
    Action.MOVE_POS_X: "move +x (away from the robot)",
    Action.MOVE_NEG_X: "move -x (toward the robot)",
    Action.MOVE_POS_Y: "move +y (robot's left)",
    Action.MOVE_NEG_Y: "move -y (robot's right)",
    Action.MOVE_POS_Z: "move +z (up; 3d only)",
    Action.MOVE_NEG_Z: "move -z (down; 3d only)",
    Action.GRASP: "grasp the object within reach",
    Action.RESET: "reset arm and belief (starts a new episode)",
    Action.TOGGLE_ASSISTANCE: "toggle assistance (shared autonomy / direct teleop)",
    Action.HELP: "show / hide this help",
    Action.QUIT: "quit and write summary.json",
}


@dataclass(frozen=True)
class KeyBinding:
    """One key: ``code`` is what the input source reports (a GLFW key code for the viewer, a
    character for the terminal); ``label`` is how the help text names it."""

    code: int | str
    label: str
    action: Action


@dataclass(frozen=True)
class KeyMap:
    """An ordered set of bindings; each code maps to one action."""

    bindings: tuple[KeyBinding, ...]

    def __post_init__(self) -> None:
        codes = [b.code for b in self.bindings]
        dupes = sorted({str(c) for c in codes if codes.count(c) > 1})
        if dupes:
            raise ValueError(f"key codes bound twice: {', '.join(dupes)}")

    def action_for(self, code: int | str) -> Action | None:
        """The action bound to ``code``, or ``None``."""
        for b in self.bindings:
            if b.code == code:
                return b.action
        return None

    def codes(self) -> set[int | str]:
        return {b.code for b in self.bindings}

    def keys_for(self, action: Action) -> list[str]:
        return [b.label for b in self.bindings if b.action is action]

    def help_lines(self, actions: Iterable[Action] = tuple(Action)) -> list[str]:
        """``"<keys>  <what it does>"`` per action that has a key, in :class:`Action` order."""
        rows = [
            (" / ".join(self.keys_for(a)), DESCRIPTIONS[a]) for a in actions if self.keys_for(a)
        ]
        width = max((len(k) for k, _ in rows), default=0)
        return [f"{k:<{width}}  {d}" for k, d in rows]

    def help_text(self) -> str:
        return "\n".join(self.help_lines())

    def markdown_table(self, heading: str = "key") -> str:
        """The bindings as a Markdown table (for the README); ``-`` marks an unbound action."""
        lines = [f"| {heading} | action |", "|---|---|"]
        lines += [f"| {' / '.join(self.keys_for(a)) or '-'} | {DESCRIPTIONS[a]} |" for a in Action]
        return "\n".join(lines)


# GLFW key codes of the numeric keypad (glfw3.h: GLFW_KEY_KP_0 = 320 ... GLFW_KEY_KP_ENTER = 335).
GLFW_KEY_KP_0 = 320
GLFW_KEY_KP_DECIMAL = 330
GLFW_KEY_KP_DIVIDE = 331
GLFW_KEY_KP_MULTIPLY = 332
GLFW_KEY_KP_SUBTRACT = 333
GLFW_KEY_KP_ADD = 334
GLFW_KEY_KP_ENTER = 335


def _kp(digit: int) -> int:
    return GLFW_KEY_KP_0 + digit


#: Viewer bindings (numeric keypad; see the module docstring for why).
VIEWER_KEYMAP = KeyMap(
    (
        KeyBinding(_kp(8), "Keypad 8", Action.MOVE_POS_X),
        KeyBinding(_kp(2), "Keypad 2", Action.MOVE_NEG_X),
        KeyBinding(_kp(4), "Keypad 4", Action.MOVE_POS_Y),
        KeyBinding(_kp(6), "Keypad 6", Action.MOVE_NEG_Y),
        KeyBinding(_kp(9), "Keypad 9", Action.MOVE_POS_Z),
        KeyBinding(_kp(3), "Keypad 3", Action.MOVE_NEG_Z),
        KeyBinding(GLFW_KEY_KP_ENTER, "Keypad Enter", Action.GRASP),
        KeyBinding(_kp(0), "Keypad 0", Action.TOGGLE_ASSISTANCE),
        KeyBinding(GLFW_KEY_KP_DECIMAL, "Keypad .", Action.RESET),
        KeyBinding(GLFW_KEY_KP_DIVIDE, "Keypad /", Action.HELP),
        KeyBinding(GLFW_KEY_KP_SUBTRACT, "Keypad -", Action.QUIT),
    )
)

#: The terminal key of each action: :class:`~sapomdp.config.TerminalKeys` field names.
_TERMINAL_FIELDS: dict[str, Action] = {
    "plus_x": Action.MOVE_POS_X,
    "minus_x": Action.MOVE_NEG_X,
    "plus_y": Action.MOVE_POS_Y,
    "minus_y": Action.MOVE_NEG_Y,
    "plus_z": Action.MOVE_POS_Z,
    "minus_z": Action.MOVE_NEG_Z,
    "grasp": Action.GRASP,
    "assistance": Action.TOGGLE_ASSISTANCE,
    "reset": Action.RESET,
    "help": Action.HELP,
    "quit": Action.QUIT,
}


def terminal_keymap(keys: TerminalKeys) -> KeyMap:
    """The raw-tty bindings of ``keys`` (the config's ``[teleop.terminal_keys]``; characters as
    read, Space labelled ``Space``)."""
    bindings = []
    for name, action in _TERMINAL_FIELDS.items():
        key = getattr(keys, name)
        bindings.append(KeyBinding(key, "Space" if key == " " else key, action))
    return KeyMap(tuple(bindings))


#: Terminal bindings with the default keys.
TERMINAL_KEYMAP = terminal_keymap(TerminalKeys())

#: GLFW codes the MuJoCo viewer binds itself (letters, digits, punctuation, editing and
#: function keys); the viewer keymap must avoid all of them.
VIEWER_RESERVED_CODES: frozenset[int] = frozenset(
    [ord(c) for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 `-=[]\\;',./"]
    + list(range(256, 270))  # Escape, Enter, Tab, Backspace, Insert, Delete, arrows, PgUp/Dn, ...
    + list(range(290, 315))  # F1..F25
)
