from __future__ import annotations

import json
from pathlib import Path

import pytest

from sapomdp.benchmarks.speed.paper import PAPER
from sapomdp.benchmarks.speed.settings import QUICK
from sapomdp.cli import main
from sapomdp.config import ArmKind, load

PAPER_CONFIG = load(PAPER)

KEYS = {
    "quick",
    "settings",
    "machine",
    "compile",
    "section_wall_s",
    "tiger_sims_per_s",
    "tiger_sims_per_s_python",
    "tiger_sims_per_s_pomdp_py",
    "sapomdp_sims_per_s",
    "sapomdp_sims_per_s_python",
    "sapomdp_sims_per_s_pomdp_py",
    "sapomdp_depth",
    "sims_per_decision_100ms",
    "rocksample_sims_per_s",
    "rocksample_sims_per_s_pomdp_py",
    "rocksample_sims_per_s_pomdp_py_cython",
    "rocksample_sims_per_decision_100ms",
    "tag_sims_per_s",
    "tag_sims_per_s_pomdp_py",
    "tag_sims_per_decision_100ms",
    "toolkit_depth",
    "sparse",
    "quality",
    "belief_update_3_ms",
    "belief_update_100_ms",
    "belief_update_10000_ms",
    "pbvi_tiger",
    "real_time_factor",
    "bench_wall_s",
}


# every measurement at --quick sizes, the robosuite arm included (~2 min); the real-time factor
# is checked here only, its two Sawyer episodes being the slowest part of the bench
@pytest.mark.slow
def test_bench_quick_writes_every_measurement(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert set(r) == KEYS
    assert r["quick"] is True and r["settings"]["sa_sims"] == QUICK.sa_sims
    assert list(r["section_wall_s"]) == [
        "compile time",
        "Tiger simulations/s",
        "SAPOMDP simulations/s",
        "RockSample(7,8) simulations/s",
        "Tag simulations/s",
        "sparse models: read and HSVI",
        "decision quality",
        "belief updates",
        "PBVI on Tiger",
        "closed-loop real-time factor",
    ]
    assert r["bench_wall_s"] >= sum(r["section_wall_s"].values())
    assert set(r["real_time_factor"]) == {b.value for b in ArmKind}
    for arm in r["real_time_factor"].values():
        assert set(arm) == {"rtf", "steps", "success", "planning_ms_mean"}
        assert arm["rtf"] > 0 and arm["planning_ms_mean"] > 0
        assert 1 <= arm["steps"] <= PAPER_CONFIG.episode.max_steps
    text = capsys.readouterr().out
    assert f"| SAPOMDP search depth, steps | {r['sapomdp_depth']} |" in text
    assert f"{r['tiger_sims_per_s']:,.0f}" in text
