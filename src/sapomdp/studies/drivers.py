"""Who drives a study's trials: a simulated operator (:class:`SimulatedDriver`) or a person
at the teleop controls (:class:`PersonDriver`), and where prompts and answers go
(:class:`StudyIO`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from sapomdp.assembly import run_config
from sapomdp.autonomy.config import OperatorKind, SAConfig
from sapomdp.autonomy.run_directory import EpisodeSummary
from sapomdp.errors import UserError
from sapomdp.studies.person import (
    ParticipantInput,
    check_input_available,
    quit_key,
    run_person_trial,
    wait_until_ready,
)
from sapomdp.studies.schedule import TrialSpec


@dataclass(frozen=True)
class SimulatedDriver:
    """Trials driven by the simulated operator ``kind`` (any ``operator.kind`` value; the
    config validation names the valid ones)."""

    kind: str

    @property
    def mode(self) -> str:
        return f"simulate:{self.kind}"

    asks_people = False

    def overrides(self) -> dict[str, Any]:
        return {"operator.kind": self.kind}

    def check(self) -> None:
        """``kind`` must be an :class:`~sapomdp.autonomy.config.OperatorKind` value."""
        kinds = [k.value for k in OperatorKind]
        if self.kind not in kinds:
            raise UserError(
                f"--simulate {self.kind!r} is not an operator kind; one of {', '.join(kinds)}"
            )

    def run(
        self, config: SAConfig, out_dir: Path, trial: TrialSpec, io: StudyIO, limit_s: float | None
    ) -> EpisodeSummary:
        """Run the trial's episode into ``out_dir`` (``limit_s`` is for people only)."""
        return run_config(config, out_dir).summary


@dataclass(frozen=True)
class PersonDriver:
    """Trials driven by a person through the teleop session on the Sawyer."""

    source: ParticipantInput

    @property
    def mode(self) -> str:
        return f"person:{self.source.value}"

    asks_people = True

    def overrides(self) -> dict[str, Any]:
        return {"episode.backend": "robosuite"}

    def check(self) -> None:
        check_input_available(self.source)

    def run(
        self, config: SAConfig, out_dir: Path, trial: TrialSpec, io: StudyIO, limit_s: float | None
    ) -> EpisodeSummary:
        """Tell the participant the target, wait for Enter, run the teleop session (the
        viewer ends it after ``limit_s`` wall-clock seconds, if given)."""
        io.say(
            f"Grasp the {trial.target.upper()}, then press {quit_key(self.source, config)} to "
            "end the trial. The trial starts when you press Enter (the robot may move at once)."
        )
        wait_until_ready(io.stdin)
        return run_person_trial(config, out_dir, self.source, limit_s)


Driver = SimulatedDriver | PersonDriver


@dataclass(frozen=True)
class StudyIO:
    """Where prompts go and answers come from: ``answers`` (scripted responses) replaces
    ``stdin`` for the questionnaires when given."""

    stdin: TextIO
    stdout: TextIO
    answers: TextIO | None = None

    def say(self, text: str) -> None:
        self.stdout.write(text + "\n")
        self.stdout.flush()
