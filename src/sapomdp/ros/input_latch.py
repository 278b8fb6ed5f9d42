"""The operator's latest Twist, held for the control loop until it times out, and the grasp
request, held until the loop takes it."""

from __future__ import annotations

import math
import threading

from sapomdp.ros.bridge import MalformedTwist, TwistMapping, TwistValue, twist_to_input


class InputLatch:
    """The latest valid operator input and when it arrived (thread-safe; monotonic s)."""

    def __init__(self, mapping: TwistMapping, timeout_s: float) -> None:
        self.mapping = mapping
        self.timeout_s = timeout_s
        self._lock = threading.Lock()
        self._value = 0
        self._stamp = -math.inf
        self._grasp_requested = False
        self.accepted = 0
        self.dropped = 0

    def offer(self, twist: TwistValue, now_s: float) -> int:
        """Map and store a Twist; return the input index. Raises MalformedTwist (counted)."""
        try:
            value = twist_to_input(twist, self.mapping)
        except MalformedTwist:
            with self._lock:
                self.dropped += 1
            raise
        with self._lock:
            self._value, self._stamp = value, now_s
            self.accepted += 1
        return value

    def current(self, now_s: float) -> int:
        """The input to use at ``now_s``: the latest one unless it is older than the timeout."""
        with self._lock:
            return self._value if now_s - self._stamp <= self.timeout_s else 0

    def request_grasp(self) -> None:
        """The operator asked for the grasp (kept until :meth:`take_grasp_request`)."""
        with self._lock:
            self._grasp_requested = True

    def take_grasp_request(self) -> bool:
        """Whether a grasp was requested since the last call (the request is then used up)."""
        with self._lock:
            requested, self._grasp_requested = self._grasp_requested, False
        return requested
