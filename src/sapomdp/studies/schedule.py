"""A participant's trials, in the order they are run, each with its seed and target.

For each condition in the participant's counterbalanced order: first the condition's
``practice_trials`` (scenarios in turn), then its measured trials, scenario by scenario,
``trials_per_condition`` each. Practice trials are recorded like the others and left out of
the analysis.

Seeds: trial ``k`` of a condition (measured trials ``k = s · trials_per_condition + r`` for
scenario ``s`` and repetition ``r``, practice trials after them) runs with
``episode.seed = seed + SEED_STRIDE · participant_index + k``: every condition of a participant
gets the same seeds (paired comparisons see the same random streams), participants get
different ones. Targets cycle through the protocol's ``targets`` by repetition (default: the
scenario's ``operator.goal``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sapomdp.autonomy.config import SAConfig, config_from_mapping
from sapomdp.errors import UserError
from sapomdp.experiments.scenarios import apply_overrides
from sapomdp.studies.protocol import MAX_TRIALS_PER_PARTICIPANT, StudyProtocol

#: Seeds of consecutive participant indices are this far apart (≥ trials per condition).
SEED_STRIDE = MAX_TRIALS_PER_PARTICIPANT


@dataclass(frozen=True)
class TrialSpec:
    """One trial of one participant. ``number`` counts from 1 in running order; ``name`` is
    its directory under the participant's (``03-blend-paper-1``, ``01-blend-paper-practice1``)."""

    number: int
    condition: str
    scenario: str
    repetition: int
    practice: bool
    seed: int
    target: str
    name: str


def scenario_label(scenario: str) -> str:
    """A scenario name or path as it appears in directory names and reports (the stem)."""
    return Path(scenario).stem


def participant_trials(
    protocol: StudyProtocol, order: tuple[str, ...], index: int
) -> tuple[TrialSpec, ...]:
    """The trials of the participant with ``index`` who meets the conditions in ``order``."""
    out: list[TrialSpec] = []
    n_scen, reps = len(protocol.scenarios), protocol.trials_per_condition

    def target(condition: str, scenario: str, repetition: int) -> str:
        if protocol.targets:
            return protocol.targets[repetition % len(protocol.targets)]
        return protocol.condition(condition).configs[scenario].operator.goal

    for condition in order:
        plan: list[tuple[str, int, bool, int]] = []
        for j in range(protocol.practice_trials):
            plan.append((protocol.scenarios[j % n_scen], j, True, n_scen * reps + j))
        for s, scenario in enumerate(protocol.scenarios):
            for r in range(reps):
                plan.append((scenario, r, False, s * reps + r))
        for scenario, r, practice, k in plan:
            number = len(out) + 1
            label = scenario_label(scenario)
            name = f"{number:02d}-{condition}-{label}-" + (
                f"practice{r + 1}" if practice else f"{r + 1}"
            )
            out.append(
                TrialSpec(
                    number=number,
                    condition=condition,
                    scenario=scenario,
                    repetition=r + 1,
                    practice=practice,
                    seed=protocol.seed + SEED_STRIDE * index + k,
                    target=target(condition, scenario, r),
                    name=name,
                )
            )
    return tuple(out)


def trial_config(
    protocol: StudyProtocol, trial: TrialSpec, overrides: dict[str, Any] | None = None
) -> SAConfig:
    """The validated config of ``trial``: its condition and scenario, its seed and target
    (``operator.goal``), then ``overrides`` (e.g. the simulated operator, the Sawyer arm)."""
    tables = protocol.condition(trial.condition).tables[trial.scenario]
    own: dict[str, Any] = {"operator.goal": trial.target, **(overrides or {})}
    try:
        config = config_from_mapping(apply_overrides(tables, own))
    except UserError as exc:
        raise UserError(f"trial {trial.name}: {exc}") from None
    episode = dataclasses.replace(config.episode, seed=trial.seed)
    return config.replace(episode=episode)
