"""Run one participant through a protocol, into a study directory; rerun to resume.

Layout of a study directory::

    DIR/manifest.json                       (sapomdp.studies.manifest)
    DIR/participants/<ID>/<trial name>/     a normal run directory per trial
                                            (episode.jsonl, timings.jsonl, config.json,
                                            summary.json)

The participant's **index** (its Latin-square row is ``index mod rows``) is ``--index`` if
given, else the smallest index no participant of the study has yet: participants run without
``--index`` get 0, 1, 2, ... in order of first appearance. It is stored in the manifest, so a
resumed participant keeps it.

**Resuming.** A trial runs into ``<name>.partial/`` and is renamed to ``<name>/`` once its
``summary.json`` is written and every file fsynced: a trial is finished exactly when
``<name>/summary.json`` exists, and finished trials are never run again. A trial that was
interrupted (killed, Ctrl-C, the machine went down) leaves ``<name>.partial/``; the next run
moves it aside to ``<name>.interrupted-<k>/`` (kept for inspection, listed in the manifest,
never analysed) and runs the trial again from scratch, with the same seed. A questionnaire
that was not completed is asked again. A participant must be resumed the way it was started
(the same ``--simulate`` operator or a person).

**Simulated operators** (``--simulate KIND``, any ``operator.kind``) cannot answer
questionnaires: they are recorded as not asked, unless ``answers`` supplies scripted
responses, which go through the same prompts as a person's typing.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.run_directory import SUMMARY_FILE, EpisodeSummary
from sapomdp.errors import UserError
from sapomdp.studies.counterbalancing import balanced_latin_square
from sapomdp.studies.drivers import Driver, StudyIO
from sapomdp.studies.manifest import (
    LOCK_FILE,
    MANIFEST_FILE,
    AnswerSource,
    ConditionRecord,
    Manifest,
    ParticipantEntry,
    Preference,
    Questionnaire,
    StudyLock,
    TrialEntry,
    TrialStatus,
    config_sha256,
    current_session,
    fsync_dir,
    read_manifest,
    utc_now,
    write_manifest,
)
from sapomdp.studies.participant import check_participant_id
from sapomdp.studies.protocol import StudyProtocol, load_protocol
from sapomdp.studies.questionnaire import ask_ranking, ask_tlx, raw_tlx
from sapomdp.studies.schedule import (
    TrialSpec,
    participant_trials,
    scenario_label,
    trial_config,
)

PARTICIPANTS_DIR = "participants"
PARTIAL_SUFFIX = ".partial"
INTERRUPTED_SUFFIX = ".interrupted-"


@dataclass(frozen=True)
class StudyRunOutcome:
    """What :func:`run_study` did for the participant."""

    study_dir: Path
    participant: ParticipantEntry
    ran: int
    skipped: int
    moved_aside: int


def new_manifest(protocol: StudyProtocol) -> Manifest:
    names = protocol.condition_names
    rows = balanced_latin_square(len(names))
    return Manifest(
        protocol_id=protocol.protocol_id,
        protocol_file=str(protocol.path),
        protocol_text=protocol.text,
        description=protocol.description,
        baseline=protocol.baseline,
        conditions=tuple(
            ConditionRecord(
                c.name,
                c.label,
                c.planner,
                c.description,
                {s: config_sha256(cfg) for s, cfg in c.configs.items()},
            )
            for c in protocol.conditions
        ),
        latin_square=tuple(tuple(names[i] for i in row) for row in rows),
    )


def _check_study_dir(study_dir: Path) -> None:
    if study_dir.exists() and not study_dir.is_dir():
        raise UserError(f"{study_dir} is a file, not a study directory")
    if study_dir.is_dir() and not (study_dir / MANIFEST_FILE).exists():
        others = [p.name for p in study_dir.iterdir() if p.name != LOCK_FILE]
        if others:
            raise UserError(
                f"{study_dir} is not a study directory (no {MANIFEST_FILE}) and not empty; "
                "choose a new --out"
            )


def _new_participant(
    manifest: Manifest, protocol: StudyProtocol, pid: str, index: int | None, mode: str
) -> ParticipantEntry:
    taken = {p.index: p.id for p in manifest.participants.values()}
    if index is None:
        index = next(i for i in range(len(taken) + 1) if i not in taken)
    elif index in taken:
        raise UserError(f"--index {index} is already participant {taken[index]}'s; choose another")
    row = index % len(manifest.latin_square)
    order = manifest.latin_square[row]
    trials = tuple(
        TrialEntry(**dataclasses.asdict(t), dir=f"{PARTICIPANTS_DIR}/{pid}/{t.name}")
        for t in participant_trials(protocol, order, index)
    )
    return ParticipantEntry(pid, index, row, order, mode, trials)


def _existing_participant(entry: ParticipantEntry, index: int | None, mode: str) -> None:
    if index is not None and index != entry.index:
        raise UserError(
            f"participant {entry.id} has index {entry.index} in this study; rerun without "
            f"--index or with --index {entry.index}"
        )
    if entry.mode != mode:
        how = entry.mode.split(":", 1)
        flag = f"--simulate {how[1]}" if how[0] == "simulate" else f"--input {how[1]}"
        raise UserError(f"participant {entry.id} was run as {entry.mode}; resume with {flag}")


def _fsync_tree(directory: Path) -> None:
    for path in directory.iterdir():
        if path.is_file():
            with path.open("rb") as f:
                os.fsync(f.fileno())
    fsync_dir(directory)


def _move_aside(partial: Path, final: Path) -> Path:
    k = 1
    while (aside := final.with_name(f"{final.name}{INTERRUPTED_SUFFIX}{k}")).exists():
        k += 1
    os.replace(partial, aside)
    return aside


def _trial_line(pid: str, total: int, t: TrialSpec, condition: str, s: EpisodeSummary) -> str:
    kind = f"practice {t.repetition}" if t.practice else f"#{t.repetition}"
    outcome = "success" if s.success else ("wrong grasp" if s.wrong_grasp else "no grasp")
    grasped = f", grasped {s.grasped}" if s.grasped else ""
    return (
        f"{pid} trial {t.number}/{total} {condition} {scenario_label(t.scenario)} {kind}: "
        f"{outcome}{grasped}, {s.time_s:.1f} s, {s.user_inputs} inputs"
    )


def run_study(
    protocol_file: str | Path,
    participant: str,
    study_dir: Path,
    driver: Driver,
    io: StudyIO,
    *,
    index: int | None = None,
) -> StudyRunOutcome:
    """Run (or resume) ``participant`` through the protocol into ``study_dir``.

    Raises:
        UserError: a bad protocol, participant ID or index; ``study_dir`` another study's or
            not a study directory; a participant resumed in another mode; an input that
            cannot work here; answers that end early.
    """
    protocol = load_protocol(protocol_file)
    pid = check_participant_id(participant)
    if index is not None and index < 0:
        raise UserError(f"--index {index} must be >= 0")
    driver.check()
    _check_study_dir(study_dir)
    study_dir.mkdir(parents=True, exist_ok=True)
    with StudyLock(study_dir):
        manifest = read_manifest(study_dir) or new_manifest(protocol)
        if manifest.protocol_id != protocol.protocol_id:
            raise UserError(
                f"{study_dir} is another study (protocol id {manifest.protocol_id}, from "
                f"{manifest.protocol_file}; this protocol is {protocol.protocol_id}); "
                "choose another --out"
            )
        if pid in manifest.participants:
            entry = manifest.participants[pid]
            _existing_participant(entry, index, driver.mode)
        else:
            entry = _new_participant(manifest, protocol, pid, index, driver.mode)
        specs = participant_trials(protocol, entry.order, entry.index)
        configs = [trial_config(protocol, t, driver.overrides()) for t in specs]
        return _Session(protocol, manifest, entry, study_dir, driver, io).run(specs, configs)


class _Session:
    """One invocation for one participant: holds the participant's entry as it changes and
    rewrites the manifest after every change."""

    def __init__(
        self,
        protocol: StudyProtocol,
        manifest: Manifest,
        entry: ParticipantEntry,
        study_dir: Path,
        driver: Driver,
        io: StudyIO,
    ) -> None:
        self.protocol, self.manifest, self.entry = protocol, manifest, entry
        self.study_dir, self.driver, self.io = study_dir, driver, io
        self.ran = self.skipped = self.moved_aside = 0

    def save(self, **changes: Any) -> None:
        self.entry = dataclasses.replace(self.entry, **changes)
        participants = {**self.manifest.participants, self.entry.id: self.entry}
        self.manifest = dataclasses.replace(self.manifest, participants=participants)
        write_manifest(self.study_dir, self.manifest)

    def set_trial(self, trial: TrialEntry) -> None:
        trials = list(self.entry.trials)
        trials[trial.number - 1] = trial
        self.save(trials=tuple(trials))

    def shown(self, condition: str) -> str:
        """How the terminal names a condition: by its label when a person is watching (the
        participant is not told the planner), else ``name (label)``."""
        label = self.protocol.condition(condition).label
        return f"condition {label}" if self.driver.asks_people else f"{condition} ({label})"

    def run(self, specs: tuple[TrialSpec, ...], configs: list[SAConfig]) -> StudyRunOutcome:
        self.save(sessions=(*self.entry.sessions, current_session()))
        order = ", ".join(self.shown(name) for name in self.entry.order)
        self.io.say(
            f"participant {self.entry.id}: index {self.entry.index}, Latin-square row "
            f"{self.entry.row}, condition order {order}; {self.driver.mode}"
        )
        if self.driver.asks_people and self.protocol.instructions:
            self.io.say("\n" + self.protocol.instructions.strip() + "\n")
        for condition in self.entry.order:
            for spec, config in zip(specs, configs, strict=True):
                if spec.condition == condition:
                    self.trial(spec, config, len(specs))
            self.questionnaire(condition)
        self.preference()
        sessions = self.entry.sessions
        self.save(sessions=(*sessions[:-1], dataclasses.replace(sessions[-1], ended_at=utc_now())))
        return StudyRunOutcome(self.study_dir, self.entry, self.ran, self.skipped, self.moved_aside)

    def trial(self, spec: TrialSpec, config: SAConfig, total: int) -> None:
        entry = self.entry.trials[spec.number - 1]
        final = self.study_dir / entry.dir
        if (final / SUMMARY_FILE).is_file():
            if entry.status is not TrialStatus.FINISHED:  # killed between rename and manifest
                finished = utc_now((final / SUMMARY_FILE).stat().st_mtime)
                self.set_trial(
                    dataclasses.replace(
                        entry,
                        status=TrialStatus.FINISHED,
                        finished_at=finished,
                        config_sha256=config_sha256(config),
                    )
                )
            self.skipped += 1
            return
        partial = final.with_name(final.name + PARTIAL_SUFFIX)
        aside = [p for p in (partial, final) if p.exists()]
        moved = tuple(str(_move_aside(p, final).relative_to(self.study_dir)) for p in aside)
        self.moved_aside += len(moved)
        entry = dataclasses.replace(
            entry, started_at=utc_now(), interrupted=(*entry.interrupted, *moved)
        )
        self.set_trial(entry)
        if self.driver.asks_people:
            kind = "Practice trial" if spec.practice else "Trial"
            self.io.say(f"\n{kind} {spec.number} of {total}, {self.shown(spec.condition)}.")
        partial.parent.mkdir(parents=True, exist_ok=True)
        summary = self.driver.run(config, partial, spec, self.io, self.protocol.trial_seconds)
        _fsync_tree(partial)
        os.replace(partial, final)
        fsync_dir(final.parent)
        entry = dataclasses.replace(
            entry,
            status=TrialStatus.FINISHED,
            finished_at=utc_now(),
            config_sha256=config_sha256(config),
        )
        self.set_trial(entry)
        self.ran += 1
        self.io.say(_trial_line(self.entry.id, total, spec, self.shown(spec.condition), summary))

    def _answers(self) -> tuple[TextIO, AnswerSource] | None:
        """Where answers come from: scripted answers if given, else a person's typing."""
        if self.io.answers is not None:
            return self.io.answers, AnswerSource.SCRIPTED
        return (self.io.stdin, AnswerSource.PERSON) if self.driver.asks_people else None

    def questionnaire(self, condition: str) -> None:
        if condition in self.entry.questionnaires:
            return
        answers = self._answers()
        if answers is None:
            q = Questionnaire(asked=False, reason=f"{self.driver.mode}: no person to answer")
        else:
            stream, source = answers
            ratings = ask_tlx(self.protocol.condition(condition).label, stream, self.io.stdout)
            q = Questionnaire(True, None, ratings, raw_tlx(ratings), utc_now(), source)
        self.save(questionnaires={**self.entry.questionnaires, condition: q})

    def preference(self) -> None:
        if self.entry.preference is not None:
            return
        answers = self._answers()
        if answers is None:
            pref = Preference(asked=False, reason=f"{self.driver.mode}: no person to answer")
        else:
            stream, source = answers
            by_label = {self.protocol.condition(n).label: n for n in self.entry.order}
            ranking = ask_ranking(list(by_label), stream, self.io.stdout)
            pref = Preference(True, None, tuple(by_label[r] for r in ranking), utc_now(), source)
        self.save(preference=pref)
