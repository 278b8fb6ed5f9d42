"""The bench's results (the object :func:`~sapomdp.benchmarks.speed.run.run_bench` returns) as
Markdown tables."""

from __future__ import annotations

from typing import Any


def _ratio(a: float, b: float) -> str:
    return f"{a / b:.0f}×" if b > 0 else "–"


def markdown(r: dict[str, Any]) -> str:
    """The results ``r`` of :func:`~sapomdp.benchmarks.speed.run.run_bench` as Markdown tables."""
    q = r["quality"]
    lines = [
        "| measurement | sapomdp numba | sapomdp python | pomdp-py | numba / pomdp-py "
        "| numba / python |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for label, key in (("Tiger POMCP, simulations/s", "tiger"), ("3-object SAPOMDP POMCP, "
                       "simulations/s", "sapomdp")):  # fmt: skip
        nb, py, pp = (r[f"{key}_sims_per_s{s}"] for s in ("", "_python", "_pomdp_py"))
        lines.append(
            f"| {label} | {nb:,.0f} | {py:,.0f} | {pp:,.0f} | {_ratio(nb, pp)} | {_ratio(nb, py)} |"
        )
    for label, key in (("RockSample(7,8) POMCP, simulations/s", "rocksample"),
                       ("Tag POMCP, simulations/s", "tag")):  # fmt: skip
        nb, pp = r[f"{key}_sims_per_s"], r[f"{key}_sims_per_s_pomdp_py"]
        lines.append(f"| {label} | {nb:,.0f} | – | {pp:,.0f} | {_ratio(nb, pp)} | – |")
    cy = r["rocksample_sims_per_s_pomdp_py_cython"]
    lines.append(
        f"| RockSample(7,8) POMCP vs pomdp-py's Cython build, simulations/s | "
        f"{r['rocksample_sims_per_s']:,.0f} | – | {cy:,.0f} | "
        f"{_ratio(r['rocksample_sims_per_s'], cy)} | – |"
    )
    for label, key, fmt in (
        ("discounted return in the model @ 0.1 s/decision (± s.e.)", "model_return", "{:.3f}"),
        ("closed-loop discounted return @ 0.1 s/decision (± s.e.)", "return", "{:.3f}"),
        ("closed-loop success rate @ 0.1 s/decision", "success", "{:.0%}"),
        ("closed-loop steps to the grasp @ 0.1 s/decision", "steps", "{:.1f}"),
    ):
        cells = " | ".join(
            fmt.format(q[n][key]) + (f" ± {q[n][key + '_se']:.3f}" if "return" in key else "")
            for n in ("numba", "python", "pomdp_py")
        )
        lines.append(f"| {label} | {cells} | | |")
    d = q["numba_minus_python"]
    lines += [
        "",
        f"Paired over the same seeds, numba − python: return in the model "
        f"{d['model_return']:+.3f} ± {d['model_return_se']:.3f}, closed-loop return "
        f"{d['return']:+.3f} ± {d['return_se']:.3f} (± standard error).",
    ]
    lines += [
        "",
        "| measurement | value |",
        "|---|---:|",
        f"| SAPOMDP simulations in one 0.1 s decision (numba) | "
        f"{r['sims_per_decision_100ms']:,.0f} |",
        f"| SAPOMDP search depth, steps | {r['sapomdp_depth']} |",
        f"| RockSample(7,8) simulations in one 0.1 s decision (numba, depth "
        f"{r['toolkit_depth']}, random rollouts) | "
        f"{r['rocksample_sims_per_decision_100ms']:,.0f} |",
        f"| Tag simulations in one 0.1 s decision (numba, depth {r['toolkit_depth']}, random "
        f"rollouts) | {r['tag_sims_per_decision_100ms']:,.0f} |",
    ]
    for name, t in r["sparse"].items():
        lines.append(
            f"| {name}: read {t['states']:,} states, s / tables, MB / HSVI bounds after "
            f"{t['budget_s']:g} s | {t['read_s']:.2f} / {t['table_bytes'] / 1e6:.1f} / "
            f"[{t['lower']:.3f}, {t['upper']:.3f}] |"
        )
    for n in (3, 100, 10_000):
        lines.append(f"| belief update, {n:,} goals, ms | {r[f'belief_update_{n}_ms']:.3f} |")
    pbvi = r["pbvi_tiger"]
    if pbvi["status"] == "ok":
        lines.append(
            f"| PBVI: Tiger within 0.01 of 19.37, s | {pbvi['time_to_0.01_s']:.3f} "
            f"({pbvi['iterations_to_0.01']} backup sweeps; final {pbvi['final_lower']:.4f}) |"
        )
    else:
        lines.append(f"| PBVI: Tiger within 0.01 of 19.37 | {pbvi['status']} |")
    for backend, v in r["real_time_factor"].items():
        lines.append(
            f"| closed-loop real-time factor, {backend} arm | {v['rtf']:.1f}× "
            f"({v['steps']} steps, planning {v['planning_ms_mean']:.1f} ms/step) |"
        )
    c = r["compile"]
    if c["first_call_s"] is not None:
        lines.append(f"| kernels: first call, fresh numba cache, s | {c['first_call_s']:.2f} |")
    lines.append(f"| kernels: first call, from the numba cache, s | {c['cached_s']:.2f} |")
    m = r["machine"]
    lines += [
        "",
        f"Machine: {m['nproc']} CPUs, {m['cpu']}; Python {m['python']}, numpy {m['numpy']}, "
        f"numba {m['numba']}, pomdp-py {m['pomdp_py']}; 1-min load average at the end "
        f"{m['load_average_1min']:.2f}. Bench wall time {r['bench_wall_s']:.0f} s.",
    ]
    return "\n".join(lines)
