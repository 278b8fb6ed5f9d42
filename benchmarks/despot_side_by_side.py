"""POMCP simulations per CPU second, sapomdp's compiled search against the DESPOT library's
C++ POMCP, interleaved in one run (#26).

Like for like: both search from the problem's start belief to depth 90 with γ = 0.95, build a
fresh tree, and roll out uniformly at random over all actions (the C++ ``--prior UNIFORM``;
sapomdp ``rollout = random``). The C++ POMCP budgets CPU time (its log's ``Time: CPU / Real``),
so on a shared machine both are measured per CPU second of their own process: the C++ as
``# Simulations`` over its logged CPU time of a 0.1 s-CPU search, sapomdp as the simulations of
one decision of the same number of simulations over ``time.process_time()``. Each round runs
the C++ binary, then sapomdp, so load changes hit both; the ratio is taken per round.
Differences that remain: the C++ draws each simulation's root state from 500 particles
(sapomdp from the exact belief), and the models are each library's own (RockSample(7,8) and
Tag with the same layout and dynamics; the C++ RockSample gives −100 for a move off the grid,
sapomdp 0 — the same work per step).

This script runs binaries you built; it does not build them. With the DESPOT library checked out
and built (``make core``, then ``make`` in ``examples/cpp_models/<problem>``)::

    PYTHONPATH=src python benchmarks/despot_side_by_side.py \\
        --despot-examples /path/to/despot/examples/cpp_models --rounds 5

The C++ command of a round is printed with its numbers (the peer's exact command).

``--rollouts default`` pairs each library's own default rollout instead, the C++ POMCP's
``--prior DEFAULT``: on RockSample Silver & Veness's preferred actions from the history, which
sapomdp runs as :class:`~sapomdp.problems.rocksample_preferred.PreferredRockSample` with
``rollout = model`` (the same policy; the C++ replays the history at each step, sapomdp carries
a summary in the state; the C++ tree also starts new nodes from the prior's preferred and legal
actions, sapomdp's does not); on Tiger the C++ default is uniform (the same as ``uniform``); on
Tag the C++'s "tag when the last observation says co-located, else a uniform move" has no
sapomdp counterpart, and sapomdp's ``rollout = model`` there is MDP-greedy
(:class:`~sapomdp.solvers.mdp_rollout.MDPRolloutModel`): not the same policy. Each problem's
line says whether the rollout policy is the same.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.core.belief import CategoricalBelief
from sapomdp.problems.rocksample import rocksample
from sapomdp.problems.rocksample_preferred import PreferredBelief, PreferredRockSample, RockHistory
from sapomdp.problems.tag import N_CELLS, N_STATES, tag
from sapomdp.problems.tiger import Tiger
from sapomdp.solvers.mdp_rollout import MDPRolloutModel
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy, SearchBackend

DEPTH = 90  #: the C++ POMCP's default search depth
CPP_TIME_S = 0.1  #: the C++ search budget per move (CPU seconds)
EXPLORATION = 20.0  #: sapomdp's UCB constant (the C++ POMCP's default c is the model's
#: reward range; it changes the tree's shape, not the cost of a simulation)

#: problem → (C++ binary relative to examples/cpp_models, its extra arguments)
CPP: dict[str, tuple[str, list[str]]] = {
    "rocksample_7_8": ("rock_sample/rock_sample", ["--size", "7", "--number", "8"]),
    "tag": ("tag/tag", []),
    "tiger": ("tiger/tiger", []),
}

_SIMS = re.compile(r"# Simulations = (\d+)")
_CPU = re.compile(r"Time: CPU / Real = ([0-9.eE+-]+) / ([0-9.eE+-]+)")


def cpp_command(examples: Path, problem: str, seed: int, rollout: str) -> list[str]:
    binary, extra = CPP[problem]
    return [
        str(examples / binary), *extra, "--solver", "POMCP", "--prior", rollout,
        "-t", str(CPP_TIME_S), "-d", str(DEPTH), "-s", "1", "--runs", "1", "-r", str(seed),
        "-v", "3",
    ]  # fmt: skip


def cpp_rate(command: list[str]) -> tuple[float, int]:
    """(simulations per CPU second, simulations) of the first search in the C++ log."""
    out = subprocess.run(command, capture_output=True, text=True, timeout=120, check=True)
    log = out.stdout + out.stderr
    sims, cpu = _SIMS.search(log), _CPU.search(log)
    if sims is None or cpu is None:
        raise RuntimeError(f"no search statistics in the output of {' '.join(command)}")
    return int(sims.group(1)) / float(cpu.group(1)), int(sims.group(1))


#: --rollouts → the C++ POMCP's --prior
PRIORS = {"uniform": "UNIFORM", "default": "DEFAULT"}


def _start(problem: str, rollouts: str) -> tuple[Any, Any, RolloutPolicy, bool]:
    """The model, the start belief, sapomdp's rollout policy for ``rollouts`` and whether it
    is the C++ prior's policy."""
    model: Any
    belief: Any
    if problem == "rocksample_7_8":
        model = rocksample(7, 8)
        belief = model.initial_belief()
        if rollouts == "default":  # the C++ RockSamplePOMCPPrior
            belief = PreferredBelief(belief, RockHistory.empty(model.k))
            return PreferredRockSample(model), belief, RolloutPolicy.MODEL, True
    elif problem == "tag":
        model = tag()
        probs = np.zeros(N_STATES)  # robot at cell 0, the opponent anywhere (not tagged)
        probs[:N_CELLS] = 1.0 / N_CELLS
        belief = CategoricalBelief.from_probs(probs)
        if rollouts == "default":  # MDP-greedy; the C++ TagPOMCPPrior is another policy
            return MDPRolloutModel.from_model(model), belief, RolloutPolicy.MODEL, False
    else:  # the C++ Tiger's DEFAULT prior is its UNIFORM one
        model = Tiger()
        belief = CategoricalBelief.from_probs(np.full(2, 0.5))
    return model, belief, RolloutPolicy.RANDOM, True


def sapomdp_rate(model: Any, belief: Any, rollout: RolloutPolicy) -> Callable[[int], float]:
    """A function returning simulations per CPU second of one decision of ``n`` simulations
    (the C++ search's count in the same round: the same tree size)."""

    def measure(n: int) -> float:
        planner = POMCPSolver(
            max_simulations=n, max_depth=DEPTH, horizon_epsilon=0.0,
            exploration_constant=EXPLORATION, rollout=rollout, backend=SearchBackend.NUMBA,
        ).solve(model)  # fmt: skip
        planner.action_info(belief)  # compile / load the kernel, size the tree
        start = time.process_time()
        done = planner.action_info(belief)[1]["simulations"]
        return float(done) / (time.process_time() - start)

    return measure


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--despot-examples", type=Path, required=True)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--problems", nargs="+", default=list(CPP), choices=list(CPP))
    parser.add_argument("--rollouts", choices=list(PRIORS), default="uniform")
    args = parser.parse_args()
    for problem in args.problems:
        binary = args.despot_examples / CPP[problem][0]
        if not os.access(binary, os.X_OK):
            sys.exit(f"no DESPOT binary at {binary}; build examples/cpp_models first")
    print(f"load before: {os.getloadavg()}")
    for problem in args.problems:
        prior = PRIORS[args.rollouts]
        model, belief, rollout, same = _start(problem, args.rollouts)
        ours = sapomdp_rate(model, belief, rollout)
        cpp, mine, ratios = [], [], []
        for seed in range(1, args.rounds + 1):
            command = cpp_command(args.despot_examples, problem, seed, prior)
            c, n = cpp_rate(command)
            m = ours(n)
            cpp.append(c)
            mine.append(m)
            ratios.append(m / c)
            print(f"{problem} round {seed}: C++ {c:,.0f}/s ({n} sims), sapomdp {m:,.0f}/s, "
                  f"ratio {m / c:.2f}  load {os.getloadavg()[0]:.2f}")  # fmt: skip
        spread = f"[{min(ratios):.2f}, {max(ratios):.2f}]"
        print(f"{problem}: median C++ {statistics.median(cpp):,.0f}, sapomdp "
              f"{statistics.median(mine):,.0f} simulations per CPU s; ratio median "
              f"{statistics.median(ratios):.2f} {spread}")  # fmt: skip
        print(f"  C++ command: {' '.join(command)}")
        print(f"  sapomdp rollout = {rollout.value} on {type(model).__name__}; the C++ prior's "
              f"policy: {'yes' if same else 'no'}")  # fmt: skip
    print(f"load after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
