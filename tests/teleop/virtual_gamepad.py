"""An SDL virtual game controller in this process (SDL ≥ 2.0.14's ``SDL_JoystickAttachVirtual``
on the SDL that pygame bundles), so the gamepad layer is tested through SDL's real joystick and
game-controller code: set an axis or a button here and SDL reports it as a device would."""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # after the variable that silences its greeting

#: SDL_JOYSTICK_TYPE_GAMECONTROLLER: SDL gives it the standard controller mapping.
_TYPE_GAMECONTROLLER = 1
#: Axes and buttons of SDL's standard layout (leftx … righttrigger; a … dpright).
N_AXES, N_BUTTONS = 6, 15
#: SDL's left and right trigger axes.
_TRIGGER_AXES = (4, 5)


def _sdl() -> ctypes.CDLL:
    """The SDL2 library pygame loaded (the same handle: ``dlopen`` of a loaded library)."""
    libs = Path(pygame.__file__).resolve().parent.parent / "pygame.libs"
    found = sorted(libs.glob("libSDL2-*.so*"))
    assert found, f"no bundled SDL2 in {libs}"
    sdl = ctypes.CDLL(str(found[0]))
    sdl.SDL_JoystickAttachVirtual.restype = ctypes.c_int
    sdl.SDL_JoystickDetachVirtual.argtypes = [ctypes.c_int]
    sdl.SDL_JoystickOpen.restype = ctypes.c_void_p
    sdl.SDL_JoystickOpen.argtypes = [ctypes.c_int]
    sdl.SDL_JoystickClose.argtypes = [ctypes.c_void_p]
    sdl.SDL_JoystickSetVirtualAxis.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int16]
    sdl.SDL_JoystickSetVirtualButton.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint8]
    return sdl


class VirtualGamepad:
    """Attach on creation, :meth:`detach` at the end."""

    def __init__(self) -> None:
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        os.environ.setdefault("SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", "1")
        pygame.display.init()
        pygame.joystick.init()
        self._sdl = _sdl()
        self.index = self._sdl.SDL_JoystickAttachVirtual(_TYPE_GAMECONTROLLER, N_AXES, N_BUTTONS, 0)
        assert self.index >= 0, "SDL_JoystickAttachVirtual failed"
        self._handle = self._sdl.SDL_JoystickOpen(self.index)
        assert self._handle, "SDL_JoystickOpen failed"
        pygame.event.pump()
        for trigger in _TRIGGER_AXES:  # a virtual joystick starts with every axis at 0
            self.trigger(trigger, 0.0)

    def axis(self, number: int, value: float) -> None:
        """Set SDL axis ``number`` to ``value`` (−1…1 for sticks, 0…1 for triggers)."""
        raw = max(-32768, min(32767, round(value * 32767)))
        assert self._sdl.SDL_JoystickSetVirtualAxis(self._handle, number, raw) == 0

    def trigger(self, number: int, value: float) -> None:
        """Set trigger axis ``number`` to ``value`` (0…1 as SDL's controller API reports it: the
        joystick axis runs −1…1 and SDL maps it onto 0…1)."""
        self.axis(number, 2.0 * value - 1.0)

    def button(self, number: int, down: bool) -> None:
        assert self._sdl.SDL_JoystickSetVirtualButton(self._handle, number, int(down)) == 0

    def press(self, number: int) -> None:
        """Press and release SDL button ``number`` (both edges reach SDL's event queue)."""
        self.button(number, True)
        pygame.event.pump()
        self.button(number, False)

    def detach(self) -> None:
        self._sdl.SDL_JoystickClose(self._handle)
        self._sdl.SDL_JoystickDetachVirtual(self.index)
        pygame.event.pump()
