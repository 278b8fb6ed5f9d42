"""Small fast protocols for the user-study tests (kinematic arm, small POMCP budget)."""

from __future__ import annotations

from pathlib import Path


def conditions(*planners: str) -> str:
    """``[[conditions]]`` tables, one per planner, each named after its planner."""
    return "".join(
        f'[[conditions]]\nname = "{p}"\n[conditions.set]\n"planner.kind" = "{p}"\n'
        for p in planners
    )


#: Three conditions on the paper scenario, 2 measured + 1 practice trial each: ~0.3 s a trial.
SMALL = """
description = "a small test study"
scenarios = ["paper"]
trials_per_condition = 2
practice_trials = 1
seed = 5
[set]
"planner.budget_simulations" = 40
"episode.max_steps" = 150
""" + conditions("teleop", "blend", "pomcp")


def write_protocol(directory: Path, text: str = SMALL, name: str = "study.toml") -> Path:
    path = directory / name
    path.write_text(text, encoding="utf-8")
    return path
