"""The operator's latest Twist command, held for the control loop until it times out, and the
grasp request, held until the loop takes it."""

from __future__ import annotations

import math
import threading

from sapomdp.ros.bridge import (
    NO_COMMAND,
    MalformedTwist,
    TwistMapping,
    TwistValue,
    Vec3,
    twist_to_velocity,
)


class InputLatch:
    """The latest valid operator command (m/s) and when it arrived (thread-safe; monotonic s)."""

    def __init__(self, mapping: TwistMapping, timeout_s: float) -> None:
        self.mapping = mapping
        self.timeout_s = timeout_s
        self._lock = threading.Lock()
        self._value: Vec3 = NO_COMMAND
        self._stamp = -math.inf
        self._grasp_requested = False
        self.accepted = 0
        self.dropped = 0

    def offer(self, twist: TwistValue, now_s: float) -> Vec3:
        """Map and store a Twist; return its command (m/s). Raises MalformedTwist (counted)."""
        try:
            value = twist_to_velocity(twist, self.mapping)
        except MalformedTwist:
            with self._lock:
                self.dropped += 1
            raise
        with self._lock:
            self._value, self._stamp = value, now_s
            self.accepted += 1
        return value

    def current(self, now_s: float) -> Vec3:
        """The command to use at ``now_s`` (m/s): the latest one unless it is older than the
        timeout, then :data:`~sapomdp.ros.bridge.NO_COMMAND`."""
        with self._lock:
            return self._value if now_s - self._stamp <= self.timeout_s else NO_COMMAND

    def request_grasp(self) -> None:
        """The operator asked for the grasp (kept until :meth:`take_grasp_request`)."""
        with self._lock:
            self._grasp_requested = True

    def take_grasp_request(self) -> bool:
        """Whether a grasp was requested since the last call (the request is then used up)."""
        with self._lock:
            requested, self._grasp_requested = self._grasp_requested, False
        return requested
