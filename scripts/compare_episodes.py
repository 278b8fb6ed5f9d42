"""Prove a refactoring changed no behaviour: run the same fixed-seed episodes on two source
trees and compare every episode file byte for byte.

    python scripts/compare_episodes.py --before /work/main/src --after src --out /tmp/cmp
    python scripts/compare_episodes.py --before-ref main --after src --out /tmp/cmp
    python scripts/compare_episodes.py ... --sawyer     # also a short MuJoCo Sawyer run

Each tree runs in its own interpreter (``PYTHONPATH=<tree>``) with ``--run-cases``: every case
below writes a run directory (``sapomdp demo``'s ``episode.jsonl`` via
:func:`sapomdp.assembly.run_config`; a scripted :class:`~sapomdp.teleop.session.TeleopSession`
with keys, a stick, the assistance toggle and a reset; the Gymnasium environment's steps; the
bench's closed-loop and in-model episodes). Compared: ``episode.jsonl``, ``config.json`` and
the environment's and bench's records; not ``summary.json`` / ``timings.jsonl`` (wall clock).
Exit status 0 when every file is byte-identical, 1 otherwise (the differing files listed).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

KINEMATIC = 'episode.backend="kinematic"'

#: (name, scenario, overrides) of the demo runs: every planner of the loop, both arbitration
#: starts, the three silence models, both likelihoods, 2D and 3D, several operators and seeds.
DEMO_CASES: list[tuple[str, str, list[str]]] = [
    (
        f"{planner}-seed{seed}",
        "paper",
        [KINEMATIC, f'planner.kind="{planner}"', f"episode.seed={seed}"],
    )
    for planner in ("teleop", "blend", "hindsight", "pomcp")
    for seed in (0, 1)
] + [
    (
        "pomcp-python",
        "paper",
        [
            KINEMATIC,
            'planner.backend="python"',
            "planner.budget_simulations=200",
            "episode.max_steps=40",
        ],
    ),
    ("pomcp-random-rollout", "paper", [KINEMATIC, 'planner.rollout="random"', "episode.seed=3"]),
    (
        "pbvi-2d",
        "paper-2d",
        [
            KINEMATIC,
            'planner.kind="pbvi"',
            "planner.pbvi_beliefs=8",
            "planner.pbvi_time_s=600",
            "planner.pbvi_resolution=0.04",
        ],
    ),
    ("pomcp-2d", "paper-2d", [KINEMATIC]),
    ("blend-2d", "paper-2d", [KINEMATIC, 'planner.kind="blend"']),
    ("pomcp-clutter", "clutter", [KINEMATIC]),
    ("hindsight-ambiguous", "ambiguous", [KINEMATIC, 'planner.kind="hindsight"']),
    ("pomcp-first-input", "paper", [KINEMATIC, 'arbitration.assist_from="first_input"']),
    (
        "hindsight-first-input-silent",
        "paper",
        [
            KINEMATIC,
            'planner.kind="hindsight"',
            'arbitration.assist_from="first_input"',
            'operator.kind="silent"',
            "episode.max_steps=30",
        ],
    ),
    (
        "blend-first-input",
        "paper",
        [KINEMATIC, 'planner.kind="blend"', 'arbitration.assist_from="first_input"'],
    ),
    ("pomcp-silent", "paper", [KINEMATIC, 'operator.kind="silent"', "episode.max_steps=80"]),
    ("pomcp-weight", "paper", [KINEMATIC, "arbitration.weight=0.6", 'operator.kind="rational"']),
    ("pomcp-seed-likelihood", "paper", [KINEMATIC, 'belief.likelihood="seed"']),
    (
        "hindsight-seed-likelihood",
        "paper",
        [
            KINEMATIC,
            'planner.kind="hindsight"',
            'belief.likelihood="seed"',
            'operator.kind="inconsistent"',
        ],
    ),
    ("pomcp-inconsistent", "inconsistent", [KINEMATIC]),
    (
        "pomcp-reactive",
        "paper",
        [KINEMATIC, 'belief.silence="reactive"', 'operator.kind="reactive"'],
    ),
    (
        "hindsight-reactive",
        "paper",
        [
            KINEMATIC,
            'planner.kind="hindsight"',
            'belief.silence="reactive"',
            'operator.kind="corrective"',
        ],
    ),
    (
        "pomcp-adaptive",
        "paper",
        [KINEMATIC, 'belief.silence="adaptive"', 'operator.kind="reactive"'],
    ),
    ("pomcp-adaptive-switching", "paper", [KINEMATIC, 'belief.silence="adaptive"']),
    (
        "blend-adaptive",
        "paper",
        [
            KINEMATIC,
            'planner.kind="blend"',
            'belief.silence="adaptive"',
            'operator.kind="corrective"',
        ],
    ),
    (
        "pomcp-adaptive-first-input",
        "paper",
        [
            KINEMATIC,
            'belief.silence="adaptive"',
            'arbitration.assist_from="first_input"',
            'operator.kind="reactive"',
        ],
    ),
    (
        "pbvi-2d-reactive",
        "paper-2d",
        [
            KINEMATIC,
            'planner.kind="pbvi"',
            'belief.silence="reactive"',
            'operator.kind="reactive"',
            "planner.pbvi_beliefs=8",
            "planner.pbvi_time_s=600",
            "planner.pbvi_resolution=0.04",
        ],
    ),
]

SAWYER_CASES: list[tuple[str, str, list[str]]] = [
    ("sawyer-pomcp", "paper", ['episode.backend="robosuite"', "episode.max_steps=120"]),
]

#: (planner overrides) of the scripted teleop sessions.
TELEOP_CASES: list[tuple[str, list[str]]] = [
    ("teleop-session-pomcp", [KINEMATIC]),
    ("teleop-session-blend", [KINEMATIC, 'planner.kind="blend"']),
    (
        "teleop-session-first-input",
        [KINEMATIC, 'arbitration.assist_from="first_input"', 'belief.silence="adaptive"'],
    ),
    ("teleop-session-seed", [KINEMATIC, 'belief.likelihood="seed"', 'belief.silence="reactive"']),
]


def _scenario(name: str, overrides: list[str]) -> Any:
    from sapomdp.experiments.scenarios import load_scenario

    return load_scenario(name, overrides)


def _run_demo(out: Path, scenario: str, overrides: list[str]) -> None:
    from sapomdp.assembly import run_config

    run_config(_scenario(scenario, overrides), out)


def _script() -> list[Any]:
    """A person's session: keys held and tapped, a stick, the assistance toggled off and on,
    a grasp request out of reach, a reset and a second episode."""
    from sapomdp.teleop.devices import InputFrame
    from sapomdp.teleop.keymap import Action

    idle = InputFrame()
    frames: list[Any] = [idle] * 3
    frames += [InputFrame((Action.MOVE_POS_X,))] + [idle] * 4
    frames += [InputFrame((Action.MOVE_POS_Y,)), idle, InputFrame((Action.MOVE_POS_Y,))]
    frames += [InputFrame((Action.GRASP,))] + [idle] * 2
    frames += [InputFrame((Action.TOGGLE_ASSISTANCE,)), InputFrame((Action.MOVE_NEG_Z,))]
    frames += [idle] * 3 + [InputFrame((Action.TOGGLE_ASSISTANCE,))]
    frames += [InputFrame((), (0.05, 0.08, -0.02))] + [idle] * 6
    frames += [InputFrame((), (0.0, 0.0, 0.0)), idle, InputFrame((), (0.2, -0.1, 0.0))]
    frames += [idle] * 30 + [InputFrame((Action.RESET,))]
    frames += [InputFrame((Action.MOVE_NEG_Y,))] + [idle] * 40
    return frames


def _run_teleop(out: Path, overrides: list[str]) -> None:
    from sapomdp.assembly import make_arm
    from sapomdp.teleop.session import TeleopSession

    config = _scenario("paper", overrides)
    arm = make_arm(config)
    try:
        session = TeleopSession(config, arm, out)
        try:
            for frame in _script():
                session.apply(frame)
                session.step()
        finally:
            session.close()
    finally:
        arm.close()


def _run_env(out: Path) -> None:
    """The Gymnasium environment, discrete and continuous, with a fixed action sequence."""
    import numpy as np

    from sapomdp.envs.shared_autonomy import SharedAutonomyEnv

    lines = []
    for action_kind in ("discrete", "continuous"):
        env = SharedAutonomyEnv(scenario="paper", action=action_kind, observe_belief=True)
        rng = np.random.default_rng(7)
        for episode in range(2):
            obs, info = env.reset(seed=episode)
            for _ in range(40):
                if action_kind == "continuous":
                    action: Any = rng.uniform(-1, 1, size=4)
                    action[3] = -1.0  # no grasp: the episode runs its 40 steps
                else:
                    action = int(rng.integers(0, env.model.n_actions - 1))
                obs, reward, terminated, truncated, info = env.step(action)
                lines.append(
                    {
                        "kind": action_kind,
                        "ee": obs["ee_position"].tolist(),
                        "belief": obs["belief"].tolist(),
                        "input": int(obs["operator_input"]),
                        "reward": reward,
                        "info": {
                            k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in info.items()
                        },
                    }
                )
                if terminated or truncated:
                    break
        env.close()
    (out / "env.jsonl").write_text(
        "".join(json.dumps(line, sort_keys=True) + "\n" for line in lines)
    )


#: the bench's configurations (decision quality)
BENCH_CASES: list[tuple[str, list[str]]] = [
    ("default", [KINEMATIC]),
    ("hindsight", [KINEMATIC, 'planner.kind="hindsight"']),
    ("adaptive", [KINEMATIC, 'belief.silence="adaptive"', 'operator.kind="reactive"']),
    ("seed-likelihood", [KINEMATIC, 'belief.likelihood="seed"']),
]


def _run_bench_closed_loop(out: Path) -> None:
    """The bench's closed-loop episodes (the loop, the simulated operator)."""
    from sapomdp.autonomy.planners import make_policy
    from sapomdp.benchmarks.speed.closed_loop import closed_loop_episode

    results = {
        name: closed_loop_episode(_scenario("paper", overrides), make_policy)
        for name, overrides in BENCH_CASES
    }
    (out / "bench.json").write_text(json.dumps(results, sort_keys=True, indent=1) + "\n")


def _run_bench_model_episode(out: Path) -> None:
    """The bench's episodes in the planner's own model (with the bench's belief filter)."""
    from sapomdp.autonomy.planners import make_policy
    from sapomdp.benchmarks.speed.model_episode import model_episode

    results = {
        name: model_episode(_scenario("paper", overrides), make_policy, 5, 60)
        for name, overrides in BENCH_CASES
    }
    (out / "bench.json").write_text(json.dumps(results, sort_keys=True, indent=1) + "\n")


def run_cases(root: Path, sawyer: bool) -> None:
    """Every case into ``root/<case>`` (this interpreter's ``sapomdp``)."""
    import sapomdp

    print(f"sapomdp from {sapomdp.__file__}", flush=True)
    cases: list[tuple[str, Any]] = [
        (name, lambda out, s=scenario, o=overrides: _run_demo(out, s, o))
        for name, scenario, overrides in DEMO_CASES + (SAWYER_CASES if sawyer else [])
    ]
    cases += [
        (name, lambda out, o=overrides: _run_teleop(out, o)) for name, overrides in TELEOP_CASES
    ]
    cases += [
        ("gymnasium", _run_env),
        ("bench-closed-loop", _run_bench_closed_loop),
        ("bench-model-episode", _run_bench_model_episode),
    ]
    for name, run in cases:
        out = root / name
        out.mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        run(out)
        print(f"{name}: {time.perf_counter() - start:.1f} s", flush=True)


COMPARED = ("episode.jsonl", "config.json", "env.jsonl", "bench.json")


def compare(before: Path, after: Path) -> list[str]:
    """The compared files that differ or exist on one side only."""
    problems = []
    for case in sorted(p.name for p in before.iterdir() if p.is_dir()):
        for name in COMPARED:
            a, b = before / case / name, after / case / name
            if not a.exists() and not b.exists():
                continue
            if not a.exists() or not b.exists():
                problems.append(f"{case}/{name}: only in {'after' if b.exists() else 'before'}")
            elif a.read_bytes() != b.read_bytes():
                problems.append(f"{case}/{name}: differs")
    return problems


def _extract(ref: str, where: Path) -> Path:
    """``git archive`` of ``ref``'s ``src/`` into ``where``; returns the ``src`` directory."""
    where.mkdir(parents=True, exist_ok=True)
    archive = subprocess.run(["git", "archive", ref, "src"], check=True, capture_output=True)
    subprocess.run(["tar", "-x", "-C", str(where)], input=archive.stdout, check=True)
    return where / "src"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--before", type=Path, help="the src/ directory of the old tree")
    parser.add_argument(
        "--before-ref", help="instead of --before: this git commit's src/ (extracted into --out)"
    )
    parser.add_argument("--after", type=Path, help="the src/ directory of the new tree")
    parser.add_argument("--out", type=Path, required=True, help="where the run directories go")
    parser.add_argument("--sawyer", action="store_true", help="also a short MuJoCo Sawyer run")
    parser.add_argument("--run-cases", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--compare-only", action="store_true", help="compare existing --out")
    args = parser.parse_args()
    if args.run_cases:
        run_cases(args.out, args.sawyer)
        return 0
    if args.before_ref is not None:
        args.before = _extract(args.before_ref, args.out / "before-src")
    if not args.compare_only:
        if args.before is None or args.after is None:
            parser.error("--before and --after are needed (or --compare-only)")
        for side, src in (("before", args.before), ("after", args.after)):
            env = {**os.environ, "PYTHONPATH": str(src.resolve())}
            command = [sys.executable, __file__, "--run-cases", "--out", str(args.out / side)]
            subprocess.run(command + (["--sawyer"] if args.sawyer else []), env=env, check=True)
    problems = compare(args.out / "before", args.out / "after")
    n_cases = sum(1 for p in (args.out / "before").iterdir() if p.is_dir())
    for problem in problems:
        print(problem)
    print(f"{n_cases} cases: {'all byte-identical' if not problems else f'{len(problems)} differ'}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
