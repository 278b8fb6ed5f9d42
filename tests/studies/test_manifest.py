"""The manifest round-trips, is replaced atomically, and one session holds the directory."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sapomdp.errors import UserError
from sapomdp.studies.manifest import (
    MANIFEST_FILE,
    AnswerSource,
    ConditionRecord,
    Manifest,
    ParticipantEntry,
    Preference,
    Questionnaire,
    Session,
    StudyLock,
    TrialEntry,
    TrialStatus,
    read_manifest,
    write_manifest,
)


def _manifest() -> Manifest:
    plan = {"condition": "a", "scenario": "paper", "repetition": 1, "seed": 7, "target": "lemon"}
    trial = TrialEntry(number=1, practice=False, name="01-a", dir="participants/P1/01-a", **plan)
    done = TrialEntry(
        number=2,
        practice=True,
        name="02-a",
        dir="participants/P1/02-a",
        status=TrialStatus.FINISHED,
        started_at="t0",
        finished_at="t1",
        config_sha256="abc",
        interrupted=("participants/P1/02-a.interrupted-1",),
        **plan,
    )
    entry = ParticipantEntry(
        id="P1",
        index=0,
        row=0,
        order=("a", "b"),
        mode="simulate:rational",
        trials=(trial, done),
        questionnaires={
            "a": Questionnaire(False, "nobody"),
            "b": Questionnaire(True, None, {"mental": 5}, 5.0, "t2", AnswerSource.SCRIPTED),
        },
        preference=Preference(True, None, ("b", "a"), "t3", AnswerSource.PERSON),
        sessions=(Session("t0", "sapomdp 0.1.0", "3.11", "linux", "t4"),),
    )
    return Manifest(
        protocol_id="p1",
        protocol_file="x.toml",
        protocol_text="...",
        description="d",
        baseline="a",
        conditions=(
            ConditionRecord("a", "A", "teleop", "", {"paper": "0" * 64}),
            ConditionRecord("b", "B", "pomcp", "", {"paper": "1" * 64}),
        ),
        latin_square=(("a", "b"), ("b", "a")),
        participants={"P1": entry},
    )


def test_round_trip_and_no_temporary_left(tmp_path: Path) -> None:
    manifest = _manifest()
    write_manifest(tmp_path, manifest)
    assert read_manifest(tmp_path) == manifest
    assert sorted(p.name for p in tmp_path.iterdir()) == [MANIFEST_FILE]
    write_manifest(tmp_path, manifest)
    assert read_manifest(tmp_path) == manifest


def test_no_manifest_and_bad_manifests(tmp_path: Path) -> None:
    assert read_manifest(tmp_path) is None
    (tmp_path / MANIFEST_FILE).write_text("{")
    with pytest.raises(UserError, match="not JSON"):
        read_manifest(tmp_path)
    (tmp_path / MANIFEST_FILE).write_text(json.dumps({"format": "other"}))
    with pytest.raises(UserError, match="not a sapomdp study manifest"):
        read_manifest(tmp_path)
    raw = _manifest().to_json()
    del raw["participants"]["P1"]["order"]
    (tmp_path / MANIFEST_FILE).write_text(json.dumps(raw))
    with pytest.raises(UserError, match="malformed manifest"):
        read_manifest(tmp_path)


def test_a_second_session_is_refused_while_the_first_holds_the_lock(tmp_path: Path) -> None:
    with StudyLock(tmp_path), pytest.raises(UserError, match="in use by another"):
        StudyLock(tmp_path).__enter__()
    with StudyLock(tmp_path):  # released
        pass
