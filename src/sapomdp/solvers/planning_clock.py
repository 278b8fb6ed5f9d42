"""What a solver's time budget counts: wall-clock or this process's CPU seconds."""

from __future__ import annotations

import time
from collections.abc import Callable
from enum import StrEnum


class PlanningClock(StrEnum):
    """What ``max_time_s`` counts."""

    WALL = "wall"  #: wall-clock seconds (``time.perf_counter``)
    #: CPU seconds of this process (``time.process_time``), as the DESPOT library counts its
    #: search time: on a shared machine the same work as its ``-t`` budget
    CPU = "cpu"

    def reader(self) -> Callable[[], float]:
        """The function that reads this clock, in seconds."""
        return time.perf_counter if self is PlanningClock.WALL else time.process_time
