"""The sizes of one bench run: the full run and ``--quick``."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class BenchSettings:
    """Sizes of one bench run. ``quick`` takes 1–2 min (reading the 8.7 MB RockSample(7, 8)
    file is 15–30 s of it).

    Attributes:
        tiger_sims: simulations per Tiger decision (all three planners).
        tiger_sims_python: simulations per decision for the Python reference on Tiger.
        sa_sims: simulations per SAPOMDP decision (numba and pomdp-py).
        sa_sims_python: simulations per decision for the Python reference on the SAPOMDP.
        repeats: timed decisions per planner (median reported).
        episodes: seeded closed-loop episodes per planner for decision quality.
        model_episodes: episodes in the planner's own model per planner (≥ ``episodes``).
        model_horizon: steps of each model episode (γ^horizon of the return is left out).
        decision_s: planning budget per decision for the quality comparison, s.
        cold_compile: also time a compile into a fresh numba cache (a subprocess, ~10 s).
        toolkit_sims: simulations per RockSample(7, 8) and Tag decision (numba and pomdp-py).
        tag_solve_s: HSVI's budget on the sparse Tag model, s.
        rocksample_solve_s: HSVI's budget on the sparse RockSample(7, 8) model, s.
    """

    tiger_sims: int
    tiger_sims_python: int
    sa_sims: int
    sa_sims_python: int
    repeats: int
    episodes: int
    model_episodes: int
    model_horizon: int
    decision_s: float
    cold_compile: bool
    toolkit_sims: int
    tag_solve_s: float
    rocksample_solve_s: float


FULL = BenchSettings(20_000, 5_000, 10_000, 1_000, 5, 8, 16, 20, 0.1, True, 2_000, 30.0, 60.0)
QUICK = BenchSettings(5_000, 1_000, 1_000, 200, 3, 1, 2, 12, 0.1, False, 300, 2.0, 2.0)
