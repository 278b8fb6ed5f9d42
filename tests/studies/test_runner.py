"""Running participants into a study directory: orders, records, resume, refusals."""

from __future__ import annotations

import dataclasses
import io
import json
from pathlib import Path

import pytest

from sapomdp.autonomy.run_directory import EpisodeSummary, read_steps, read_summary
from sapomdp.errors import UserError
from sapomdp.studies.drivers import PersonDriver, SimulatedDriver, StudyIO
from sapomdp.studies.manifest import (
    TrialStatus,
    config_sha256,
    read_manifest,
    write_manifest,
)
from sapomdp.studies.person import ParticipantInput
from sapomdp.studies.protocol import load_protocol
from sapomdp.studies.runner import run_study
from sapomdp.studies.schedule import participant_trials, trial_config
from tests.studies.conftest import SMALL, write_protocol

RATIONAL = SimulatedDriver("rational")


def quiet(answers: str | None = None) -> StudyIO:
    return StudyIO(io.StringIO(), io.StringIO(), None if answers is None else io.StringIO(answers))


def test_two_participants_get_different_orders_and_normal_run_directories(
    tmp_path: Path,
) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    first = run_study(spec, "P01", study, RATIONAL, quiet())
    second = run_study(spec, "P02", study, RATIONAL, quiet())
    assert (first.participant.index, second.participant.index) == (0, 1)
    assert first.participant.order == ("teleop", "blend", "pomcp")
    assert second.participant.order == ("blend", "pomcp", "teleop")
    manifest = read_manifest(study)
    assert manifest is not None
    assert list(manifest.participants) == ["P01", "P02"]
    assert len(manifest.latin_square) == 6  # 3 conditions: the 2n-row Williams design
    protocol = load_protocol(spec)
    for entry in manifest.participants.values():
        assert len(entry.trials) == 9
        assert entry.sessions[-1].ended_at is not None
        assert "sapomdp" in entry.sessions[-1].software_version
        for trial, spec_ in zip(
            entry.trials, participant_trials(protocol, entry.order, entry.index), strict=True
        ):
            assert trial.status is TrialStatus.FINISHED
            run_dir = study / trial.dir
            summary = EpisodeSummary.from_json(read_summary(run_dir))
            assert summary.seed == trial.seed
            assert summary.planner == protocol.condition(trial.condition).planner
            assert summary.operator == "rational"
            assert len(read_steps(run_dir)) == summary.steps
            written = json.loads((run_dir / "config.json").read_text())
            assert written["episode"]["seed"] == trial.seed
            assert trial.config_sha256 == config_sha256(
                trial_config(protocol, spec_, RATIONAL.overrides())
            )
        # nobody could answer: recorded as not asked
        assert all(not q.asked and q.ratings is None for q in entry.questionnaires.values())
        assert entry.preference is not None and entry.preference.ranking is None


def test_same_seed_same_episode_in_any_study(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    run_study(spec, "P01", tmp_path / "a", RATIONAL, quiet())
    run_study(spec, "P01", tmp_path / "b", RATIONAL, quiet())
    for trial in read_manifest(tmp_path / "a").participants["P01"].trials:  # type: ignore[union-attr]
        a = (tmp_path / "a" / trial.dir / "episode.jsonl").read_bytes()
        assert a == (tmp_path / "b" / trial.dir / "episode.jsonl").read_bytes()


def test_rerun_skips_finished_trials_and_reruns_an_interrupted_one(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    run_study(spec, "P01", study, RATIONAL, quiet())
    manifest = read_manifest(study)
    assert manifest is not None
    trials = manifest.participants["P01"].trials
    # Simulate a kill during trial 5: its directory back to .partial, half its steps gone.
    victim = study / trials[4].dir
    partial = victim.with_name(victim.name + ".partial")
    victim.rename(partial)
    (partial / "summary.json").unlink()
    lines = (partial / "episode.jsonl").read_text().splitlines(keepends=True)
    (partial / "episode.jsonl").write_text("".join(lines[: len(lines) // 2]))
    stamps = {
        t.dir: (study / t.dir / "summary.json").stat().st_mtime_ns
        for t in trials
        if t is not trials[4]
    }
    outcome = run_study(spec, "P01", study, RATIONAL, quiet())
    assert (outcome.ran, outcome.skipped, outcome.moved_aside) == (1, 8, 1)
    for d, stamp in stamps.items():
        assert (study / d / "summary.json").stat().st_mtime_ns == stamp  # never re-run
    aside = victim.with_name(victim.name + ".interrupted-1")
    assert aside.is_dir() and not (aside / "summary.json").exists()
    assert len((victim / "episode.jsonl").read_text().splitlines()) == len(lines)
    entry = read_manifest(study).participants["P01"]  # type: ignore[union-attr]
    assert entry.trials[4].interrupted == (str(aside.relative_to(study)),)
    assert len(entry.sessions) == 2
    # a third run has nothing left to do
    assert run_study(spec, "P01", study, RATIONAL, quiet()).ran == 0


def test_scripted_answers_go_through_the_questionnaire(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    tlx = "".join(f"{10 * c}\n" * 6 for c in range(1, 4))
    out = run_study(spec, "P01", study, RATIONAL, quiet(tlx + "C A B\n"))
    entry = out.participant
    assert [entry.questionnaires[c].raw_tlx for c in entry.order] == [10.0, 20.0, 30.0]
    assert entry.preference is not None
    assert entry.preference.ranking == ("pomcp", "teleop", "blend")


def test_answers_that_end_early_leave_the_questionnaire_to_the_resume(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    with pytest.raises(UserError, match="input ended"):
        run_study(spec, "P01", study, RATIONAL, quiet("50\n"))
    entry = read_manifest(study).participants["P01"]  # type: ignore[union-attr]
    assert entry.questionnaires == {}
    assert sum(t.status is TrialStatus.FINISHED for t in entry.trials) == 3
    tlx = "".join(f"{c}\n" * 6 for c in range(3))
    done = run_study(spec, "P01", study, RATIONAL, quiet(tlx + "A B C\n"))
    assert done.skipped == 3 and done.ran == 6
    assert [done.participant.questionnaires[c].raw_tlx for c in done.participant.order] == [
        0.0,
        1.0,
        2.0,
    ]


def test_explicit_index_chooses_the_row(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    out = run_study(spec, "S-9", study, RATIONAL, quiet(), index=3)
    assert (out.participant.index, out.participant.row) == (3, 3)
    assert out.participant.order == ("pomcp", "blend", "teleop")
    assert run_study(spec, "S-10", study, RATIONAL, quiet()).participant.index == 0
    with pytest.raises(UserError, match="already participant S-9's"):
        run_study(spec, "S-11", study, RATIONAL, quiet(), index=3)
    with pytest.raises(UserError, match="has index 3"):
        run_study(spec, "S-9", study, RATIONAL, quiet(), index=4)


def test_refusals(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    run_study(spec, "P01", study, RATIONAL, quiet())
    other = write_protocol(tmp_path, SMALL.replace("seed = 5", "seed = 6"), "other.toml")
    with pytest.raises(UserError, match="is another study"):
        run_study(other, "P02", study, RATIONAL, quiet())
    with pytest.raises(UserError, match="resume with --simulate rational"):
        run_study(spec, "P01", study, SimulatedDriver("switching"), quiet())
    with pytest.raises(UserError, match="looks like a name"):
        run_study(spec, "carol", study, RATIONAL, quiet())
    with pytest.raises(UserError, match="not an operator kind"):
        run_study(spec, "P03", study, SimulatedDriver("telepathic"), quiet())
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "notes.txt").write_text("x")
    with pytest.raises(UserError, match="not a study directory"):
        run_study(spec, "P01", tmp_path / "junk", RATIONAL, quiet())


def test_a_person_without_a_display_is_refused_before_any_trial(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(UserError, match="no display"):
        run_study(
            write_protocol(tmp_path),
            "P01",
            tmp_path / "s",
            PersonDriver(ParticipantInput.VIEWER),
            quiet(),
        )
    assert not (tmp_path / "s").exists()


def test_a_trial_finished_just_before_a_kill_is_not_run_again(tmp_path: Path) -> None:
    """Killed after the trial's rename but before the manifest recorded it."""
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    run_study(spec, "P01", study, RATIONAL, quiet())
    manifest = read_manifest(study)
    assert manifest is not None
    entry = manifest.participants["P01"]
    trials = list(entry.trials)
    trials[8] = dataclasses.replace(trials[8], status=TrialStatus.PLANNED, finished_at=None)
    entry = dataclasses.replace(entry, trials=tuple(trials), preference=None)
    write_manifest(study, dataclasses.replace(manifest, participants={"P01": entry}))
    outcome = run_study(spec, "P01", study, RATIONAL, quiet())
    assert (outcome.ran, outcome.skipped) == (0, 9)
    last = outcome.participant.trials[8]
    assert last.status is TrialStatus.FINISHED and last.finished_at is not None
    assert outcome.participant.preference is not None  # recorded again (not asked)
