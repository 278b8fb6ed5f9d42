"""Decision quality at a fixed planning time per decision: numba, Python and pomdp-py POMCP on
the same seeds, closed loop and in the planner's own model, with paired differences."""

from __future__ import annotations

import numpy as np

from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.planners import PolicyFactory, make_policy
from sapomdp.benchmarks.speed.closed_loop import closed_loop_episode
from sapomdp.benchmarks.speed.model_episode import model_episode
from sapomdp.benchmarks.speed.paper import with_overrides
from sapomdp.benchmarks.speed.policy_factory import pomdp_py_factory
from sapomdp.benchmarks.speed.settings import BenchSettings
from sapomdp.experiments.stats import mean_standard_error


def decision_quality(s: BenchSettings, config: SAConfig) -> dict[str, dict[str, float]]:
    """Per planner (``numba``, ``python``, ``pomdp_py``): mean and standard error (``*_se``)
    of the closed-loop discounted ``return``, ``success`` and ``steps`` with the simulated
    operator (kinematic arm, ``s.episodes`` seeds), and of the discounted ``model_return`` in
    the planner's own model (``s.model_episodes`` seeds), all at ``s.decision_s`` s per
    decision; under ``numba_minus_python``, the paired differences of both returns over the
    same seeds."""
    timed = [
        f"planner.budget_seconds={s.decision_s}",
        "planner.budget_simulations=1000000000",
        "episode.backend=kinematic",
    ]
    factories: dict[str, tuple[PolicyFactory, list[str]]] = {
        "numba": (make_policy, [*timed, "planner.backend=numba"]),
        "python": (make_policy, [*timed, "planner.backend=python"]),
        "pomdp_py": (pomdp_py_factory(s.decision_s), timed),
    }
    out: dict[str, dict[str, float]] = {}
    per_run: dict[str, dict[str, list[float]]] = {}
    for name, (factory, overrides) in factories.items():
        cfg = with_overrides(config, overrides)
        runs = [
            closed_loop_episode(
                with_overrides(config, [*overrides, f"episode.seed={seed}"]), factory
            )
            for seed in range(s.episodes)
        ]
        runs = [
            {**r, **model_episode(cfg, factory, seed, s.model_horizon)}
            for seed, r in enumerate(runs)
        ]
        out[name] = {}
        for key in runs[0]:
            mean, se = mean_standard_error([r[key] for r in runs])
            out[name][key], out[name][f"{key}_se"] = mean, se
        more = [
            model_episode(cfg, factory, seed, s.model_horizon)["model_return"]
            for seed in range(s.episodes, s.model_episodes)
        ]
        model_returns = [r["model_return"] for r in runs] + more
        out[name]["model_return"], out[name]["model_return_se"] = mean_standard_error(model_returns)
        per_run[name] = {"model_return": model_returns, "return": [r["return"] for r in runs]}
    # Same seeds for every planner (common random numbers): paired differences are sharper.
    out["numba_minus_python"] = {}
    for key in ("model_return", "return"):
        diff = np.subtract(per_run["numba"][key], per_run["python"][key])
        mean, se = mean_standard_error(diff.tolist())
        out["numba_minus_python"][key], out["numba_minus_python"][f"{key}_se"] = mean, se
    return out
