"""``sapomdp bench``: planning speed and decision quality, sapomdp against pomdp-py, in one run.

Measured side by side (see BENCHMARKS.md for a recorded run):

a. POMCP simulations per second on Tiger — sapomdp's compiled (numba) and reference (Python)
   backends and pomdp-py's POMCP, same depth, discount, UCB constant and simulation count;
b. the same on the 3-object shared-autonomy POMDP (pomdp-py planning in our model, wrapped by
   :mod:`sapomdp.experiments.pomdp_py_models`), and simulations inside one 0.1 s decision;
c. decision quality at a fixed 0.1 s per decision: mean discounted return (the SAPOMDP reward
   toward the operator's true goal, γ of the model) and success over seeded closed-loop episodes;
d. goal-belief update time (``GoalBeliefUpdater.update``) for 3, 100 and 10 000 goals;
e. PBVI time to bring Tiger's lower bound within 0.01 of 19.37 (the toolkit's solver);
f. the closed loop's real-time factor (simulated s per wall s) per arm backend available;

plus the kernels' first-call compile time (fresh numba cache, in a subprocess) and their load
time from the cache. Timings are wall-clock medians and depend on what else runs on the machine.
"""

from __future__ import annotations

import dataclasses
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.config import Backend, PlannerBackend, SAConfig, Space, load_config
from sapomdp.autonomy.episode import make_arm, run_episode
from sapomdp.autonomy.geometry import directions, distances
from sapomdp.autonomy.likelihood import ProgressLikelihood
from sapomdp.autonomy.loop import SharedControlLoop, initial_goal_belief, make_likelihood
from sapomdp.autonomy.model import SAState, SharedAutonomyPOMDP
from sapomdp.autonomy.operators import make_operator
from sapomdp.autonomy.planners import ArbitrationMode, make_policy
from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.policy import Policy
from sapomdp.problems.tiger import Tiger
from sapomdp.solvers.pbvi import PBVISolver
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy, SearchBackend

PAPER = Path(__file__).resolve().parents[3] / "configs" / "paper.toml"
TIGER_OPTIMUM = 19.37  #: optimal value of Tiger at the uniform belief (γ = 0.95)
TIGER_DEPTH = 20
TIGER_EXPLORATION = 100.0  #: UCB constant on Tiger (rewards span −100..10)


@dataclass(frozen=True)
class BenchSettings:
    """Sizes of one bench run. ``quick`` finishes in under a minute.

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


FULL = BenchSettings(20_000, 5_000, 10_000, 1_000, 5, 8, 16, 20, 0.1, True)
QUICK = BenchSettings(5_000, 1_000, 1_000, 200, 3, 1, 2, 12, 0.1, False)


# ---------------------------------------------------------------------------------------------
# Models


def sa_setup(config: SAConfig) -> tuple[SharedAutonomyPOMDP, GoalBelief]:
    """The paper's 3-object SAPOMDP and the belief at the start of an episode."""
    model = SharedAutonomyPOMDP.from_config(config)
    belief = GoalBelief.from_prior(
        np.asarray(config.scene.ee_start, dtype=np.float64),
        initial_goal_belief(config),
        config.object_names,
        model.environment.goals,
        config.belief.inconsistency_prior,
    )
    return model, belief


# ---------------------------------------------------------------------------------------------
# (a), (b): simulations per second


def _median_rate(plan: Callable[[], int], repeats: int, warm_up: bool = True) -> float:
    """Median simulations/s over ``repeats`` timed decisions (after one untimed warm-up:
    compiled code loaded, caches filled)."""
    if warm_up:
        plan()
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        sims = plan()
        rates.append(sims / (time.perf_counter() - start))
    return float(statistics.median(rates))


def _sapomdp_rate(
    model: Any, belief: Any, backend: SearchBackend, sims: int, repeats: int, **kw: Any
) -> float:
    planner = POMCPSolver(max_simulations=sims, backend=backend, **kw).solve(model)
    return _median_rate(lambda: int(planner.action_info(belief)[1]["simulations"]), repeats)


def tiger_rates(s: BenchSettings) -> dict[str, float]:
    import pomdp_py
    from pomdp_py.problems.tiger.tiger_problem import TigerProblem

    kw: dict[str, Any] = {
        "max_depth": TIGER_DEPTH,
        "horizon_epsilon": 0.0,
        "exploration_constant": TIGER_EXPLORATION,
        "rollout": RolloutPolicy.RANDOM,
    }
    tiger, uniform = Tiger(), CategoricalBelief.uniform(2)
    out = {
        "numba": _sapomdp_rate(tiger, uniform, SearchBackend.NUMBA, s.tiger_sims, s.repeats, **kw),
        "python": _sapomdp_rate(
            tiger, uniform, SearchBackend.PYTHON, s.tiger_sims_python, s.repeats, **kw
        ),
    }
    problem = TigerProblem.create("tiger-left", 0.5, 0.15)
    problem.agent.set_belief(
        pomdp_py.Particles.from_histogram(problem.agent.belief, num_particles=1000), prior=True
    )
    planner = pomdp_py.POMCP(
        max_depth=TIGER_DEPTH,
        discount_factor=0.95,
        num_sims=s.tiger_sims,
        exploration_const=TIGER_EXPLORATION,
        rollout_policy=problem.agent.policy_model,
        show_progress=False,
    )

    def plan() -> int:
        problem.agent.tree = None
        planner.plan(problem.agent)
        return int(planner.last_num_sims)

    out["pomdp_py"] = _median_rate(plan, s.repeats, warm_up=False)
    return out


def sa_rates(s: BenchSettings, config: SAConfig) -> dict[str, float]:
    from sapomdp.experiments.pomdp_py_models import PomdpPyPOMCPPolicy

    model, belief = sa_setup(config)
    p = config.planner
    depth = POMCPSolver(max_depth=p.max_depth).effective_depth(model.discount)
    kw: dict[str, Any] = {"max_depth": p.max_depth, "exploration_constant": p.exploration_constant}
    out = {
        "numba": _sapomdp_rate(model, belief, SearchBackend.NUMBA, s.sa_sims, s.repeats, **kw),
        "python": _sapomdp_rate(
            model, belief, SearchBackend.PYTHON, s.sa_sims_python, s.repeats, **kw
        ),
    }
    reference = PomdpPyPOMCPPolicy(
        model, max_depth=depth, exploration_constant=p.exploration_constant, num_sims=s.sa_sims
    )
    out["pomdp_py"] = _median_rate(
        lambda: reference.action_info(belief)[1]["simulations"], 1, warm_up=False
    )
    timed = POMCPSolver(
        max_simulations=10**9, max_time_s=0.1, backend=SearchBackend.NUMBA, **kw
    ).solve(model)
    counts = [timed.action_info(belief)[1]["simulations"] for _ in range(s.repeats + 1)][1:]
    out["sims_per_decision_100ms"] = float(statistics.median(counts))
    out["depth"] = float(depth)
    return out


# ---------------------------------------------------------------------------------------------
# (c): decision quality at a fixed time per decision


def _step_reward(
    model: SharedAutonomyPOMDP, before: np.ndarray, after: np.ndarray, goal: int
) -> float:
    """The SAPOMDP reward of a realised step toward the operator's true goal ``goal``."""
    g = model.environment.goals[goal]
    r = model.rewards
    reward = r.progress_reward * float(distances(before, g) - distances(after, g)) - r.step_cost
    hit = model.reached(after)
    if hit is not None:
        reward += r.goal_reward if hit == goal else -r.wrong_goal_penalty
    return reward


PolicyFactory = Callable[
    [SAConfig, SharedAutonomyPOMDP, int], tuple[Policy[GoalBelief], ArbitrationMode]
]


def closed_loop_episode(config: SAConfig, factory: PolicyFactory) -> dict[str, float]:
    """One episode as :func:`~sapomdp.autonomy.episode.run_episode` runs it (same seeds), with
    the policy from ``factory``; returns the discounted return, success and steps."""
    seeds = np.random.SeedSequence(config.episode.seed).spawn(2)
    operator_rng = np.random.default_rng(seeds[0])
    planner_seed = int(seeds[1].generate_state(1)[0])
    model = SharedAutonomyPOMDP.from_config(config)
    policy, arbitration = factory(config, model, planner_seed)
    operator = make_operator(config)
    arm = make_arm(config)
    total, discount, steps, reached = 0.0, 1.0, 0, None
    try:
        loop = SharedControlLoop(config, model, arm, policy, arbitration)
        for t in range(config.episode.max_steps):
            before = loop.ee_position
            goal = operator.goal_at(t)
            record = loop.step(operator.act(t, before, operator_rng), true_goal=goal)
            total += discount * _step_reward(model, before, np.asarray(record.ee_position), goal)
            discount *= model.discount
            steps, reached = t + 1, record.reached
            if reached is not None:
                break
    finally:
        arm.close()
    success = reached == config.object_names[operator.goal_at(steps)]
    return {"return": total, "success": float(success), "steps": float(steps)}


def _pomdp_py_factory(decision_s: float) -> PolicyFactory:
    from sapomdp.experiments.pomdp_py_models import PomdpPyPOMCPPolicy

    def make(
        config: SAConfig, model: SharedAutonomyPOMDP, seed: int
    ) -> tuple[Policy[GoalBelief], ArbitrationMode]:
        p = config.planner
        depth = POMCPSolver(max_depth=p.max_depth).effective_depth(model.discount)
        policy = PomdpPyPOMCPPolicy(
            model,
            max_depth=depth,
            exploration_constant=p.exploration_constant,
            planning_time=decision_s,
            seed=seed % 2**32,
        )
        return policy, ArbitrationMode.FIXED

    return make


def model_episode(
    config: SAConfig, factory: PolicyFactory, seed: int, horizon: int
) -> dict[str, float]:
    """One episode *in the planner's own model*: the goal drawn from the prior, the operator's
    keys and the arm's motion sampled by :meth:`SharedAutonomyPOMDP.step`, the exact belief
    updated from them. Returns the discounted return over at most ``horizon`` steps — the
    quantity POMCP maximises (γ^horizon makes the rest negligible)."""
    model = SharedAutonomyPOMDP.from_config(config)
    policy, _ = factory(config, model, seed)
    env = np.random.default_rng(np.random.SeedSequence([seed, 1]))
    prior = initial_goal_belief(config)
    state = SAState(np.asarray(config.scene.ee_start, dtype=np.float64), prior.sample(env))
    belief = GoalBelief.from_prior(
        state.ee, prior, config.object_names, model.environment.goals,
        config.belief.inconsistency_prior,
    )  # fmt: skip
    updater = GoalBeliefUpdater(
        make_likelihood(config, model),
        config.model.goal_switch_probability,
        n_keys=model.n_observations - 1,
    )
    total, discount = 0.0, 1.0
    for _ in range(horizon):
        step = model.step(state, policy.action(belief), env)
        total += discount * step.reward
        discount *= model.discount
        if step.terminal:
            break
        belief = updater.update(belief, step.next_state.ee, step.observation)
        state = step.next_state
    return {"model_return": total}


def _mean_se(values: Sequence[float]) -> tuple[float, float]:
    mean = float(np.mean(values))
    se = float(np.std(values, ddof=1) / np.sqrt(len(values))) if len(values) > 1 else 0.0
    return mean, se


def decision_quality(s: BenchSettings, config: SAConfig) -> dict[str, dict[str, float]]:
    """Per planner: mean (and standard error) of the closed-loop discounted return, success and
    steps with the simulated operator (kinematic arm), and of the discounted return in the
    planner's own model, all at ``decision_s`` seconds per decision."""
    timed = [
        f"planner.budget_seconds={s.decision_s}",
        "planner.budget_simulations=1000000000",
        "episode.backend=kinematic",
    ]
    factories: dict[str, tuple[PolicyFactory, list[str]]] = {
        "numba": (make_policy, [*timed, "planner.backend=numba"]),
        "python": (make_policy, [*timed, "planner.backend=python"]),
        "pomdp_py": (_pomdp_py_factory(s.decision_s), timed),
    }
    out: dict[str, dict[str, float]] = {}
    per_run: dict[str, dict[str, list[float]]] = {}
    for name, (factory, overrides) in factories.items():
        cfg = _with(config, overrides)
        runs = [
            closed_loop_episode(_with(config, [*overrides, f"episode.seed={seed}"]), factory)
            for seed in range(s.episodes)
        ]
        runs = [
            {**r, **model_episode(cfg, factory, seed, s.model_horizon)}
            for seed, r in enumerate(runs)
        ]
        out[name] = {}
        for key in runs[0]:
            mean, se = _mean_se([r[key] for r in runs])
            out[name][key], out[name][f"{key}_se"] = mean, se
        more = [
            model_episode(cfg, factory, seed, s.model_horizon)["model_return"]
            for seed in range(s.episodes, s.model_episodes)
        ]
        model_returns = [r["model_return"] for r in runs] + more
        out[name]["model_return"], out[name]["model_return_se"] = _mean_se(model_returns)
        per_run[name] = {"model_return": model_returns, "return": [r["return"] for r in runs]}
    # Same seeds for every planner (common random numbers): paired differences are sharper.
    out["numba_minus_python"] = {}
    for key in ("model_return", "return"):
        diff = np.subtract(per_run["numba"][key], per_run["python"][key])
        mean, se = _mean_se(diff.tolist())
        out["numba_minus_python"][key], out["numba_minus_python"][f"{key}_se"] = mean, se
    return out


def _with(config: SAConfig, overrides: Sequence[str]) -> SAConfig:
    """``config`` (read from ``configs/paper.toml``) with ``section.key=value`` overrides."""
    if config != load_config(PAPER):
        raise ValueError("the bench varies the paper configuration only")
    return load_config(PAPER, overrides)


# ---------------------------------------------------------------------------------------------
# (d): belief update time


def belief_update_ms(n_goals: int, repeats: int) -> float:
    """Median wall time of one ``GoalBeliefUpdater.update`` with ``n_goals`` goals, ms."""
    rng = np.random.default_rng(n_goals)
    dirs = directions(Space.THREE_D)
    goals = rng.uniform([0.3, -0.5, 0.8], [0.9, 0.5, 0.9], (n_goals, 3))
    names = tuple(f"goal{i}" for i in range(n_goals))
    belief = GoalBelief.from_prior(
        np.array([0.5, 0.0, 1.0]), CategoricalBelief.uniform(n_goals), names, goals, 0.1
    )
    updater = GoalBeliefUpdater(ProgressLikelihood(0.01, 0.01, dirs), 0.001, len(dirs) - 1)
    times = []
    for i in range(repeats + 3):
        key = 1 + i % (len(dirs) - 1)
        after = belief.ee + 0.01 * dirs[key]
        start = time.perf_counter()
        belief = updater.update(belief, after, key)
        times.append(time.perf_counter() - start)
    return 1000.0 * float(statistics.median(times[3:]))


# ---------------------------------------------------------------------------------------------
# (e): point-based solver time on Tiger


def pbvi_tiger() -> dict[str, Any]:
    """Seconds until PBVI's lower bound at the uniform belief is within 0.01 of 19.37."""
    model = Tiger().to_tabular()
    start = time.perf_counter()
    policy = PBVISolver(max_time_s=60.0, target_gap=1e-3).solve(model)
    wall = time.perf_counter() - start
    stats = policy.stats
    if stats is None:
        raise RuntimeError("PBVISolver returned a policy without solve statistics")
    within = [p for p in stats.trace if abs(p.lower - TIGER_OPTIMUM) <= 0.01]
    return {
        "status": "ok" if within else "not within 0.01",
        "time_to_0.01_s": within[0].time_s if within else None,
        "iterations_to_0.01": within[0].iterations if within else None,
        "final_lower": stats.lower,
        "final_upper": stats.upper,
        "solve_s": wall,
    }


# ---------------------------------------------------------------------------------------------
# (f): closed-loop real-time factor


def real_time_factors(config: SAConfig) -> dict[str, dict[str, Any]]:
    """Simulated seconds per wall second of the paper's episode's control steps, per arm.

    The arm is built and the episode run once before the measured run (robosuite start-up,
    numba kernel loading), so the figure is the closed loop's: operator, arbitration, OSC and
    physics, belief update, planning and recording.
    """
    out: dict[str, dict[str, Any]] = {}
    for backend in Backend:
        cfg = _with(config, [f"episode.backend={backend.value}"])
        arm = make_arm(cfg)
        try:
            run_episode(cfg, arm=arm)
            summary = run_episode(cfg, arm=arm).summary
        finally:
            arm.close()
        out[backend.value] = {
            "rtf": summary["real_time_factor"],
            "steps": summary["steps"],
            "success": summary["success"],
            "planning_ms_mean": summary["planning_ms_mean"],
        }
    return out


# ---------------------------------------------------------------------------------------------
# Compile time


_WARM_UP = """
import time
start = time.perf_counter()
import numpy as np
from sapomdp.solvers import pomcp_numba
from sapomdp.autonomy.likelihood import key_log_probs
pomcp_numba.warm_up()
key_log_probs(np.zeros(3), np.ones((2, 3)), np.eye(3), 0.01, 0.01)
print(time.perf_counter() - start)
"""


def _time_warm_up(env: dict[str, str]) -> float:
    done = subprocess.run(
        [sys.executable, "-c", _WARM_UP], env=env, check=True, capture_output=True, text=True
    )
    return float(done.stdout.strip().splitlines()[-1])


def compile_times(cold: bool) -> dict[str, float | None]:
    """Seconds to import and run every kernel once in a new process: into an empty numba cache
    (``cold``: the first run on a machine) and from the cache (``cold``: the one just filled;
    else numba's usual cache, which this process has already filled)."""
    if not cold:
        return {"first_call_s": None, "cached_s": _time_warm_up(dict(os.environ))}
    with tempfile.TemporaryDirectory(prefix="sapomdp-numba-") as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        first = _time_warm_up(env)
        return {"first_call_s": first, "cached_s": _time_warm_up(env)}


# ---------------------------------------------------------------------------------------------
# The run


def machine() -> dict[str, Any]:
    import numba

    model = "unknown"
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    return {
        "nproc": os.cpu_count(),
        "cpu": model,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "pomdp_py": _version("pomdp-py"),
        "load_average_1min": load,
    }


def _version(dist: str) -> str:
    from importlib.metadata import version

    return version(dist)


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


def _ratio(a: float, b: float) -> str:
    return f"{a / b:.0f}×" if b > 0 else "–"


def markdown(r: dict[str, Any]) -> str:
    """The results as Markdown tables."""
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
    for label, key, fmt in (
        ("discounted return in the model @ 0.1 s/decision (± s.e.)", "model_return", "{:.3f}"),
        ("closed-loop discounted return @ 0.1 s/decision (± s.e.)", "return", "{:.3f}"),
        ("closed-loop success rate @ 0.1 s/decision", "success", "{:.0%}"),
        ("closed-loop steps to reach @ 0.1 s/decision", "steps", "{:.1f}"),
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
    ]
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
