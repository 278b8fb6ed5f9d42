"""``manifest.json``: what a study directory holds, per participant.

Per participant: the Latin-square index and row, the condition order, how the trials were run
(a simulated operator or a person's input), every trial (directory, seed, target, status,
start and finish time in UTC, SHA-256 of its ``config.json``, earlier attempts that were
interrupted), the questionnaires, and each session (start, end, sapomdp / Python version,
platform). At the top: the protocol id and text, the conditions (with the SHA-256 of each
condition × scenario config), the Latin square and the baseline.

The file is rewritten whole after every change: to a temporary file, fsynced, renamed over the
old one, and the directory fsynced, so a crash leaves the old or the new manifest, never half
of one. :class:`StudyLock` keeps two ``sapomdp study run`` sessions out of one directory.
"""

from __future__ import annotations

import datetime as dt
import fcntl
import hashlib
import json
import os
import platform
import subprocess
import sys
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from enum import StrEnum
from importlib import metadata
from pathlib import Path
from typing import IO, Any

from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.run_directory import config_to_json
from sapomdp.errors import UserError
from sapomdp.studies.schedule import TrialSpec

MANIFEST_FILE = "manifest.json"
LOCK_FILE = ".lock"
FORMAT = "sapomdp-study/1"


def utc_now(timestamp_s: float | None = None) -> str:
    """The time now (or at the POSIX ``timestamp_s``), ISO 8601 in UTC to the second."""
    when = (
        dt.datetime.now(dt.UTC)
        if timestamp_s is None
        else dt.datetime.fromtimestamp(timestamp_s, dt.UTC)
    )
    return when.strftime("%Y-%m-%dT%H:%M:%SZ")


def config_sha256(config: SAConfig) -> str:
    """SHA-256 of the config as ``config.json`` holds it (keys sorted, no whitespace)."""
    text = json.dumps(config_to_json(config), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


class TrialStatus(StrEnum):
    PLANNED = "planned"  #: not started, or started and interrupted (it will be re-run)
    FINISHED = "finished"  #: its directory holds summary.json


@dataclass(frozen=True)
class TrialEntry(TrialSpec):
    """One trial of a participant as the manifest records it: the planned
    :class:`~sapomdp.studies.schedule.TrialSpec`, its directory (relative to the
    study directory) and what happened to it."""

    dir: str
    status: TrialStatus = TrialStatus.PLANNED
    started_at: str | None = None
    finished_at: str | None = None
    config_sha256: str | None = None
    #: directories of attempts that were interrupted midway (kept aside, not analysed)
    interrupted: tuple[str, ...] = ()


class AnswerSource(StrEnum):
    """Who answered a questionnaire."""

    PERSON = "person"  #: typed by the participant
    SCRIPTED = "scripted"  #: read from ``--answers`` (a pilot of the prompts, not a person)


@dataclass(frozen=True)
class Questionnaire:
    """The raw NASA-TLX of one condition. ``asked`` false with a ``reason`` when nobody could
    answer (a simulated operator): then ``ratings``, ``raw_tlx`` and ``source`` are ``None``."""

    asked: bool
    reason: str | None = None
    ratings: dict[str, int] | None = None
    raw_tlx: float | None = None
    answered_at: str | None = None
    source: AnswerSource | None = None


@dataclass(frozen=True)
class Preference:
    """The final ranking, condition names, most preferred first (``None`` when not asked)."""

    asked: bool
    reason: str | None = None
    ranking: tuple[str, ...] | None = None
    answered_at: str | None = None
    source: AnswerSource | None = None


@dataclass(frozen=True)
class Session:
    """One invocation of ``sapomdp study run`` for a participant."""

    started_at: str
    software_version: str
    python: str
    platform: str
    ended_at: str | None = None


@dataclass(frozen=True)
class ParticipantEntry:
    """Everything about one participant. ``mode`` is ``simulate:<operator kind>`` or
    ``person:<input>``."""

    id: str
    index: int
    row: int
    order: tuple[str, ...]
    mode: str
    trials: tuple[TrialEntry, ...]
    questionnaires: dict[str, Questionnaire] = field(default_factory=dict)
    preference: Preference | None = None
    sessions: tuple[Session, ...] = ()


@dataclass(frozen=True)
class ConditionRecord:
    """A protocol condition as the manifest records it; ``config_sha256`` maps each scenario
    to the SHA-256 of the condition's config there (before a trial's seed and target)."""

    name: str
    label: str
    planner: str
    description: str
    config_sha256: dict[str, str]


@dataclass(frozen=True)
class Manifest:
    """The whole ``manifest.json``; participants in order of first appearance."""

    protocol_id: str
    protocol_file: str
    protocol_text: str
    description: str
    baseline: str | None
    conditions: tuple[ConditionRecord, ...]
    latin_square: tuple[tuple[str, ...], ...]
    participants: dict[str, ParticipantEntry] = field(default_factory=dict)
    format: str = FORMAT

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def _trial(raw: Mapping[str, Any]) -> TrialEntry:
    return TrialEntry(
        **{**raw, "status": TrialStatus(raw["status"]), "interrupted": tuple(raw["interrupted"])}
    )


def _sourced(raw: Mapping[str, Any]) -> dict[str, Any]:
    source = raw["source"]
    return {**raw, "source": None if source is None else AnswerSource(source)}


def _participant(raw: Mapping[str, Any]) -> ParticipantEntry:
    pref = raw.get("preference")
    return ParticipantEntry(
        id=raw["id"],
        index=int(raw["index"]),
        row=int(raw["row"]),
        order=tuple(raw["order"]),
        mode=raw["mode"],
        trials=tuple(_trial(t) for t in raw["trials"]),
        questionnaires={k: Questionnaire(**_sourced(v)) for k, v in raw["questionnaires"].items()},
        preference=None
        if pref is None
        else Preference(
            **{
                **_sourced(pref),
                "ranking": None if pref["ranking"] is None else tuple(pref["ranking"]),
            }
        ),
        sessions=tuple(Session(**s) for s in raw["sessions"]),
    )


def manifest_from_json(raw: Any, where: str) -> Manifest:
    """Raises :class:`UserError` when ``raw`` is not a study manifest."""
    if not isinstance(raw, dict) or raw.get("format") != FORMAT:
        raise UserError(f"{where} is not a sapomdp study manifest (format {FORMAT})")
    try:
        return Manifest(
            protocol_id=raw["protocol_id"],
            protocol_file=raw["protocol_file"],
            protocol_text=raw["protocol_text"],
            description=raw["description"],
            baseline=raw["baseline"],
            conditions=tuple(ConditionRecord(**c) for c in raw["conditions"]),
            latin_square=tuple(tuple(r) for r in raw["latin_square"]),
            participants={k: _participant(v) for k, v in raw["participants"].items()},
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise UserError(f"{where}: malformed manifest ({exc!r})") from None


def read_manifest(study_dir: Path) -> Manifest | None:
    """The manifest of ``study_dir``, or ``None`` if it has none.

    Raises:
        UserError: the file is not JSON or not a study manifest.
    """
    path = study_dir / MANIFEST_FILE
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"{path}: cannot read ({exc})") from None
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{path}: not JSON ({exc.msg})") from None
    return manifest_from_json(raw, str(path))


def fsync_dir(path: Path) -> None:
    """Make a rename or new entry in ``path`` durable."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_manifest(study_dir: Path, manifest: Manifest) -> None:
    """Replace ``manifest.json`` atomically (see the module docstring)."""
    path = study_dir / MANIFEST_FILE
    tmp = path.with_name(MANIFEST_FILE + ".tmp")
    with tmp.open("w", encoding="utf-8") as f:
        f.write(json.dumps(manifest.to_json(), indent=2) + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    fsync_dir(study_dir)


def software_version() -> str:
    """``sapomdp <version>``, plus the git commit (``+dirty`` with local changes) when the
    package is imported from a git checkout."""
    try:
        version = metadata.version("sapomdp")
    except metadata.PackageNotFoundError:
        version = "not installed"
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "--short=12", "HEAD"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout.strip()  # fmt: skip
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout.strip()  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return f"sapomdp {version}"  # not a git checkout (an installed wheel), or no git
    return f"sapomdp {version} (git {commit}{'+dirty' if dirty else ''})"


def current_session() -> Session:
    """A :class:`Session` starting now, with this process's software and platform."""
    return Session(utc_now(), software_version(), sys.version.split()[0], platform.platform())


class StudyLock:
    """An exclusive ``flock`` on ``DIR/.lock`` while a session runs; a second session in the
    same directory gets a one-line error instead of racing on the manifest."""

    def __init__(self, study_dir: Path) -> None:
        self.path = study_dir / LOCK_FILE
        self._handle: IO[str] | None = None

    def __enter__(self) -> StudyLock:
        handle = self.path.open("a+", encoding="utf-8")
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            raise UserError(
                f"{self.path.parent} is in use by another `sapomdp study run`; wait for it to end"
            ) from None
        self._handle = handle
        return self

    def __exit__(self, *exc: object) -> None:
        if self._handle is not None:
            fcntl.flock(self._handle.fileno(), fcntl.LOCK_UN)
            self._handle.close()
            self._handle = None
