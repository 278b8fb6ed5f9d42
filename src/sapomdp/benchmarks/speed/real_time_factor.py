"""The closed loop's real-time factor (simulated s per wall s) per arm backend."""

from __future__ import annotations

from typing import Any

from sapomdp.assembly import make_arm, run_config
from sapomdp.autonomy.config import ArmKind, SAConfig
from sapomdp.benchmarks.speed.paper import with_overrides


def real_time_factors(config: SAConfig) -> dict[str, dict[str, Any]]:
    """Simulated seconds per wall second of the paper's episode's control steps, per arm.

    The arm is built and the episode run once before the measured run (robosuite start-up,
    numba kernel loading), so the figure is the closed loop's: operator, arbitration, OSC and
    physics, belief update, planning and recording. Per backend: ``rtf``, ``steps``,
    ``success`` and ``planning_ms_mean`` (ms per step) of the measured run.
    """
    out: dict[str, dict[str, Any]] = {}
    for backend in ArmKind:
        cfg = with_overrides(config, [f"episode.backend={backend.value}"])
        arm = make_arm(cfg)
        try:
            run_config(cfg, arm=arm)
            summary = run_config(cfg, arm=arm).summary
        finally:
            arm.close()
        out[backend.value] = {
            "rtf": summary.real_time_factor,
            "steps": summary.steps,
            "success": summary.success,
            "planning_ms_mean": summary.planning_ms_mean,
        }
    return out
