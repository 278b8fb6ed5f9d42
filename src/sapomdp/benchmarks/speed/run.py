"""One bench run: every measurement in turn, timed, in the JSON object ``--json`` writes."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from typing import Any

from sapomdp.autonomy.config import PlannerBackend, load_config
from sapomdp.benchmarks.speed.belief_update import belief_update_ms
from sapomdp.benchmarks.speed.compile_timer import compile_times
from sapomdp.benchmarks.speed.decision_quality import decision_quality
from sapomdp.benchmarks.speed.machine import machine
from sapomdp.benchmarks.speed.paper import PAPER
from sapomdp.benchmarks.speed.pbvi import pbvi_tiger
from sapomdp.benchmarks.speed.real_time_factor import real_time_factors
from sapomdp.benchmarks.speed.settings import FULL, QUICK
from sapomdp.benchmarks.speed.simulation_rates import sa_rates, tiger_rates
from sapomdp.benchmarks.speed.sparse_models import sparse_timings
from sapomdp.benchmarks.speed.toolkit_rates import DEPTH as TOOLKIT_DEPTH
from sapomdp.benchmarks.speed.toolkit_rates import rocksample_rates, tag_rates


def run_bench(quick: bool, progress: Callable[[str], None] = print) -> dict[str, Any]:
    """Every measurement; returns the JSON object ``--json`` writes."""
    s = QUICK if quick else FULL
    config = load_config(PAPER)
    if config.planner.backend is not PlannerBackend.NUMBA:
        raise ValueError(f"{PAPER} must select planner.backend = numba")
    start = time.perf_counter()
    result: dict[str, Any] = {"quick": quick, "settings": dataclasses.asdict(s)}
    result["machine"] = machine()
    sections: dict[str, float] = {}

    def timed(name: str, fn: Callable[[], Any]) -> Any:
        progress(f"{name} ...")
        begin = time.perf_counter()
        value = fn()
        sections[name] = time.perf_counter() - begin
        return value

    result["compile"] = timed("compile time", lambda: compile_times(s.cold_compile))
    tiger = timed("Tiger simulations/s", lambda: tiger_rates(s))
    sa = timed("SAPOMDP simulations/s", lambda: sa_rates(s, config))
    rock = timed("RockSample(7,8) simulations/s", lambda: rocksample_rates(s))
    tag = timed("Tag simulations/s", lambda: tag_rates(s))
    sparse = timed("sparse models: read and HSVI", lambda: sparse_timings(s))
    quality = timed("decision quality", lambda: decision_quality(s, config))
    belief = timed(
        "belief updates",
        lambda: {n: belief_update_ms(n, 50 if n < 10_000 else 30) for n in (3, 100, 10_000)},
    )
    pbvi = timed("PBVI on Tiger", pbvi_tiger)
    rtf = timed("closed-loop real-time factor", lambda: real_time_factors(config))
    result["section_wall_s"] = sections
    result.update(
        {
            "tiger_sims_per_s": tiger["numba"],
            "tiger_sims_per_s_python": tiger["python"],
            "tiger_sims_per_s_pomdp_py": tiger["pomdp_py"],
            "sapomdp_sims_per_s": sa["numba"],
            "sapomdp_sims_per_s_python": sa["python"],
            "sapomdp_sims_per_s_pomdp_py": sa["pomdp_py"],
            "sapomdp_depth": int(sa["depth"]),
            "sims_per_decision_100ms": sa["sims_per_decision_100ms"],
            "rocksample_sims_per_s": rock["numba"],
            "rocksample_sims_per_s_pomdp_py": rock["pomdp_py"],
            "rocksample_sims_per_s_pomdp_py_cython": rock["pomdp_py_cython"],
            "rocksample_sims_per_decision_100ms": rock["sims_per_decision_100ms"],
            "tag_sims_per_s": tag["numba"],
            "tag_sims_per_s_pomdp_py": tag["pomdp_py"],
            "tag_sims_per_decision_100ms": tag["sims_per_decision_100ms"],
            "toolkit_depth": TOOLKIT_DEPTH,
            "sparse": sparse,
            "quality": quality,
            "belief_update_3_ms": belief[3],
            "belief_update_100_ms": belief[100],
            "belief_update_10000_ms": belief[10_000],
            "pbvi_tiger": pbvi,
            "real_time_factor": rtf,
            "bench_wall_s": time.perf_counter() - start,
        }
    )
    return result
