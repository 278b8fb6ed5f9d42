"""``sapomdp study run`` / ``report`` from the command line, as a user runs them: different
orders for P01 and P02, a report naming every condition, SIGKILL mid-trial then resume,
questionnaire answers piped into the process, and one-line errors with exit status 2."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
from tests.experiments.conftest import cli_command, cli_env
from tests.processes import die_with_parent
from tests.studies.conftest import SMALL, conditions, write_protocol

from sapomdp.cli import main

EXAMPLE = "configs/studies/example.toml"


def _run(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        cli_command("study", *args),
        env=cli_env(),
        input=stdin,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )


def _manifest(study: Path) -> dict:  # type: ignore[type-arg]
    return json.loads((study / "manifest.json").read_text())


@pytest.mark.slow
def test_example_study_p01_p02_orders_differ_and_the_report_names_every_condition(
    tmp_path: Path,
) -> None:
    study = tmp_path / "study"
    for pid in ("P01", "P02"):
        done = _run(
            "run", EXAMPLE, "--participant", pid, "--simulate", "rational", "--out", str(study)
        )
        assert done.returncode == 0, done.stderr
        assert "12 trials run, 0 already finished" in done.stderr
    participants = _manifest(study)["participants"]
    assert participants["P01"]["order"] != participants["P02"]["order"]
    assert sorted(participants["P01"]["order"]) == ["blend", "pomcp", "teleop"]
    report = _run("report", str(study))
    assert report.returncode == 0, report.stderr
    text = (study / "report.md").read_text()
    for name in ("teleop", "blend", "pomcp"):
        assert f"| {name} |" in text
    assert (study / "report.json").is_file()
    assert (study / "conditions.png").stat().st_size > 10_000


#: Trials of 6000 steps with a silent operator (teleop and blend never grasp): ~2.5 s each.
LONG = """
scenarios = ["paper"]
trials_per_condition = 2
[set]
"episode.max_steps" = 6000
""" + conditions("teleop", "blend")


def _steps(path: Path) -> int:
    return path.read_text().count("\n") if path.exists() else 0


@pytest.mark.slow
def test_sigkill_mid_trial_then_rerun_resumes_without_rerunning_finished_trials(
    tmp_path: Path,
) -> None:
    spec = write_protocol(tmp_path, LONG)
    study = tmp_path / "study"
    args = ["run", str(spec), "--participant", "P07", "--simulate", "silent", "--out", str(study)]
    proc = subprocess.Popen(
        cli_command("study", *args),
        env=cli_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
        preexec_fn=die_with_parent,
    )
    second = study / "participants" / "P07" / "02-teleop-paper-2.partial"
    try:
        deadline = time.monotonic() + 300
        while _steps(second / "episode.jsonl") < 50 and time.monotonic() < deadline:
            assert proc.poll() is None, "the study ended before it could be killed"
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    trials = _manifest(study)["participants"]["P07"]["trials"]
    assert [t["status"] for t in trials] == ["finished", "planned", "planned", "planned"]
    first = study / trials[0]["dir"]
    first_stamp = (first / "summary.json").stat().st_mtime_ns
    first_steps = (first / "episode.jsonl").read_bytes()
    killed_steps = _steps(second / "episode.jsonl")
    assert 50 <= killed_steps < 6000

    done = _run(*args)
    assert done.returncode == 0, done.stderr
    assert "3 trials run, 1 already finished, 1 interrupted kept aside" in done.stderr
    assert (first / "summary.json").stat().st_mtime_ns == first_stamp  # not re-run
    assert (first / "episode.jsonl").read_bytes() == first_steps
    trials = _manifest(study)["participants"]["P07"]["trials"]
    assert all(t["status"] == "finished" for t in trials)
    aside = study / "participants" / "P07" / "02-teleop-paper-2.interrupted-1"
    assert trials[1]["interrupted"] == [str(aside.relative_to(study))]
    assert _steps(aside / "episode.jsonl") >= killed_steps  # the partial attempt is kept
    assert not (aside / "summary.json").exists()
    assert _steps(study / trials[1]["dir"] / "episode.jsonl") == 6000  # re-run in full
    assert len(_manifest(study)["participants"]["P07"]["sessions"]) == 2


def test_questionnaire_answers_piped_into_the_process(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    # teleop, blend, pomcp for the first participant; two bad answers are asked again
    answers = "50\n150\nfifty\n40\n30\n20\n10\n0\n" + "5\n" * 12 + "B A\nB C A\n"
    done = _run(
        "run", str(spec), "--participant", "P01", "--simulate", "rational",
        "--answers", "-", "--out", str(study), stdin=answers,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("please answer again") == 2
    assert "exactly once" in done.stdout
    entry = _manifest(study)["participants"]["P01"]
    assert entry["questionnaires"]["teleop"]["ratings"] == {
        "mental": 50, "physical": 40, "temporal": 30, "performance": 20, "effort": 10,
        "frustration": 0,
    }  # fmt: skip
    assert entry["questionnaires"]["teleop"]["raw_tlx"] == 25.0
    assert entry["preference"]["ranking"] == ["blend", "pomcp", "teleop"]


def test_answers_that_end_early_are_one_line_and_the_rerun_asks_again(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    args = ["run", str(spec), "--participant", "P01", "--simulate", "rational", "--answers", "-"]
    cut = _run(*args, "--out", str(study), stdin="1\n2\n")
    assert cut.returncode == 2
    assert cut.stderr.strip().splitlines() == [
        "sapomdp study: error: questionnaire: the input ended before an answer to Temporal demand"
    ]
    done = _run(*args, "--out", str(study), stdin="7\n" * 18 + "A B C\n")
    assert done.returncode == 0, done.stderr
    assert "6 trials run, 3 already finished" in done.stderr


BAD_PROTOCOLS = {
    "unknown planner": (
        SMALL.replace('"planner.kind" = "blend"', '"planner.kind" = "mcts"'),
        "condition 'blend', scenario 'paper': planner.kind = 'mcts' is not one of",
    ),
    "missing key": (
        SMALL.replace("trials_per_condition = 2\n", ""),
        "needs 'trials_per_condition'",
    ),
    "zero trials": (
        SMALL.replace("trials_per_condition = 2", "trials_per_condition = 0"),
        "trials_per_condition = 0 must be >= 1",
    ),
    "unknown scenario": (SMALL.replace('["paper"]', '["kitchen"]'), "unknown scenario 'kitchen'"),
}


@pytest.mark.parametrize("case", list(BAD_PROTOCOLS))
def test_bad_protocol_is_one_line_exit_2(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text, message = BAD_PROTOCOLS[case]
    spec = write_protocol(tmp_path, text)
    out = tmp_path / "study"
    code = main(
        [
            "study",
            "run",
            str(spec),
            "--participant",
            "P01",
            "--simulate",
            "rational",
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
    assert not out.exists()


def test_bad_participant_and_foreign_directory_are_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    base = ["study", "run", str(spec), "--simulate", "rational", "--out", str(study)]
    for pid, message in (("alice", "looks like a name"), ("P/01", "must be 1-32 letters")):
        assert main([*base, "--participant", pid]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err
    assert main([*base, "--participant", "P01"]) == 0
    capsys.readouterr()
    other = write_protocol(tmp_path, SMALL.replace("seed = 5", "seed = 9"), "other.toml")
    assert (
        main(
            [
                "study",
                "run",
                str(other),
                "--participant",
                "P02",
                "--simulate",
                "rational",
                "--out",
                str(study),
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is another study" in err
    assert main(["study", "report", str(tmp_path)]) == 2
    assert "not a study directory" in capsys.readouterr().err
