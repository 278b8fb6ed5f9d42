from __future__ import annotations

from typing import Any

from sapomdp.benchmarks.speed.markdown import markdown


def _quality(offset: float) -> dict[str, float]:
    return {
        "model_return": 0.111 + offset,
        "model_return_se": 0.011,
        "return": 0.222 + offset,
        "return_se": 0.022,
        "success": 0.5,
        "success_se": 0.1,
        "steps": 42.5 + offset,
        "steps_se": 1.0,
    }


def _result(**changes: Any) -> dict[str, Any]:
    r: dict[str, Any] = {
        "tiger_sims_per_s": 150_000.0,
        "tiger_sims_per_s_python": 5_000.0,
        "tiger_sims_per_s_pomdp_py": 3_000.0,
        "sapomdp_sims_per_s": 200_000.0,
        "sapomdp_sims_per_s_python": 800.0,
        "sapomdp_sims_per_s_pomdp_py": 400.0,
        "sapomdp_depth": 20,
        "sims_per_decision_100ms": 9_876.0,
        "rocksample_sims_per_s": 60_000.0,
        "rocksample_sims_per_s_pomdp_py": 1_000.0,
        "rocksample_sims_per_s_pomdp_py_cython": 10_000.0,
        "rocksample_sims_per_decision_100ms": 5_432.0,
        "tag_sims_per_s": 100_000.0,
        "tag_sims_per_s_pomdp_py": 500.0,
        "tag_sims_per_decision_100ms": 8_765.0,
        "toolkit_depth": 90,
        "sparse": {
            "tag": {
                "states": 870,
                "read_s": 0.5,
                "table_bytes": 2e6,
                "budget_s": 30.0,
                "lower": -6.5,
                "upper": -5.1,
            },
        },
        "quality": {
            "numba": _quality(0.0),
            "python": _quality(0.3),
            "pomdp_py": _quality(0.6),
            "numba_minus_python": {
                "model_return": -0.3,
                "model_return_se": 0.004,
                "return": -0.3,
                "return_se": 0.005,
            },
        },
        "belief_update_3_ms": 0.031,
        "belief_update_100_ms": 0.047,
        "belief_update_10000_ms": 0.449,
        "pbvi_tiger": {
            "status": "ok",
            "time_to_0.01_s": 0.081,
            "iterations_to_0.01": 190,
            "final_lower": 19.3714,
            "final_upper": 19.38,
            "solve_s": 0.1,
        },
        "real_time_factor": {
            "kinematic": {"rtf": 14.5, "steps": 59, "success": True, "planning_ms_mean": 6.8}
        },
        "compile": {"first_call_s": 9.87, "cached_s": 1.72},
        "machine": {
            "nproc": 2,
            "cpu": "Test CPU",
            "python": "3.11.7",
            "numpy": "1.26.4",
            "numba": "0.68.1",
            "pomdp_py": "1.3.5.1",
            "load_average_1min": 2.4,
        },
        "bench_wall_s": 46.0,
    }
    r.update(changes)
    return r


def test_the_tables_hold_the_numbers_given() -> None:
    text = markdown(_result())
    for cell in (
        "| Tiger POMCP, simulations/s | 150,000 | 5,000 | 3,000 | 50× | 30× |",
        "| 3-object SAPOMDP POMCP, simulations/s | 200,000 | 800 | 400 | 500× | 250× |",
        "0.111 ± 0.011 | 0.411 ± 0.011 | 0.711 ± 0.011",
        "0.222 ± 0.022 | 0.522 ± 0.022 | 0.822 ± 0.022",
        "| 50% | 50% | 50% |",
        "| 42.5 | 42.8 | 43.1 |",
        "return in the model -0.300 ± 0.004, closed-loop return -0.300 ± 0.005",
        "| 9,876 |",
        "| SAPOMDP search depth, steps | 20 |",
        "| RockSample(7,8) POMCP, simulations/s | 60,000 | – | 1,000 | 60× | – |",
        "| Tag POMCP, simulations/s | 100,000 | – | 500 | 200× | – |",
        "Cython build, simulations/s | 60,000 | – | 10,000 | 6× | – |",
        "(numba, depth 90, random rollouts) | 5,432 |",
        "| tag: read 870 states, s / tables, MB / HSVI bounds after 30 s | 0.50 / 2.0 / "
        "[-6.500, -5.100] |",
        "| belief update, 10,000 goals, ms | 0.449 |",
        "| 0.081 (190 backup sweeps; final 19.3714) |",
        "| closed-loop real-time factor, kinematic arm | 14.5× (59 steps, planning 6.8 ms/step) |",
        "| kernels: first call, fresh numba cache, s | 9.87 |",
        "| kernels: first call, from the numba cache, s | 1.72 |",
        "Machine: 2 CPUs, Test CPU; Python 3.11.7, numpy 1.26.4, numba 0.68.1, pomdp-py 1.3.5.1",
        "load average at the end 2.40. Bench wall time 46 s.",
    ):
        assert cell in text, cell


def test_missing_results_are_said_so() -> None:
    pbvi = {**_result()["pbvi_tiger"], "status": "not within 0.01"}
    text = markdown(
        _result(
            pbvi_tiger=pbvi,
            compile={"first_call_s": None, "cached_s": 1.5},
            tiger_sims_per_s_pomdp_py=0.0,
        )
    )
    assert "| PBVI: Tiger within 0.01 of 19.37 | not within 0.01 |" in text
    assert "fresh numba cache" not in text
    assert "| 150,000 | 5,000 | 0 | – | 30× |" in text
