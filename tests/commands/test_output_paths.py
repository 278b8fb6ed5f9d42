"""One rule for every command's output paths: every subcommand that writes, given the same bad
paths, answers with one line naming the path and the reason, exit status 2, no traceback, and
creates nothing (checked before any work starts).

``evaluate`` and ``ros`` write no files, so they have no row. The read-only directory row runs
each command in a subprocess without the capabilities that let root write anywhere
(``CAP_DAC_OVERRIDE`` and friends dropped from its bounding set), so it holds as root too.
"""

from __future__ import annotations

import ctypes
import os
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from sapomdp.cli import main

REPO = Path(__file__).resolve().parents[2]
TIGER = REPO / "examples" / "problems" / "tiger.pomdp"


@dataclass(frozen=True)
class Command:
    """A subcommand's argv with ``{out}`` where its output path goes, and what it writes."""

    name: str
    argv: tuple[str, ...]
    writes_a_file: bool = False


_STUDY_RUN = ("study", "run", "example", "--participant", "P01", "--simulate", "switching")

#: Every subcommand that writes, with valid inputs other than its output path. ``{run}`` is a
#: recorded run directory, ``{tiger}`` a Cassandra model, ``{results}`` a sweep results file.
COMMANDS = (
    Command("demo", ("demo", "--backend", "kinematic", "--quiet", "--no-video", "--out", "{out}")),
    Command(
        "teleop", ("teleop", "--input", "terminal", "--backend", "kinematic", "--out", "{out}")
    ),
    Command("sweep", ("sweep", "example", "--workers", "1", "--quiet", "--out", "{out}"), True),
    Command(
        "study run",
        (*_STUDY_RUN, "--out", "{out}"),
    ),
    Command("study report", ("study", "report", "{out}")),
    Command("export-dataset", ("export-dataset", "{run}", "--format", "minari", "--out", "{out}")),
    Command("export-bag", ("export-bag", "{run}", "--out", "{out}"), True),
    Command("export-bag mcap", ("export-bag", "{run}", "--format", "mcap", "--out", "{out}")),
    Command("report", ("report", "{results}", "--out", "{out}")),
    Command("solve", ("solve", "{tiger}", "--time", "0.1", "--out", "{out}"), True),
    Command("bench", ("bench", "--quick", "--json", "{out}"), True),
    Command("benchmark", ("benchmark", "tiny", "--workers", "1", "--quiet", "--out", "{out}")),
    Command("scaling", ("scaling", "--quiet", "--out", "{out}")),
    Command("view --save", ("view", "{run}", "--save", "{out}"), True),
    Command("tree", ("tree", "{run}", "--step", "1", "--out", "{out}"), True),
)


@dataclass(frozen=True)
class BadPath:
    """A path no command can write, and a word its one-line answer must contain."""

    path: str
    reason: str


#: The same bad paths for every command.
BAD_PATHS = (
    BadPath("/proc/x", "no entries can be created there"),
    BadPath("/proc/x/y/z", "no entries can be created there"),
    BadPath("/etc/passwd/sub", "/etc/passwd is not a directory"),
    BadPath("/sys/x", "operation not permitted"),
    BadPath("/sys/kernel/x/y", "operation not permitted"),
)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """Real inputs: a recorded demo run and a sweep results file."""
    from sapomdp.assembly import run_config
    from sapomdp.config import load

    root = tmp_path_factory.mktemp("inputs")
    run_config(load("paper", ['episode.backend="kinematic"']), root / "run")
    results = root / "results.csv"
    results.write_text("config_id,seed,success\nabc,0,1\n", encoding="utf-8")
    return {"run": str(root / "run"), "tiger": str(TIGER), "results": str(results)}


def _argv(command: Command, out: str, inputs: dict[str, str]) -> list[str]:
    return [a.format(out=out, **inputs) for a in command.argv]


def _tree(root: Path) -> list[Path]:
    return sorted(root.rglob("*"))


def _one_line_error(command: Command, err: str, path: str, reason: str) -> None:
    lines = err.strip().splitlines()
    assert "Traceback" not in err
    assert len(lines) == 1, err
    assert lines[0].startswith(f"sapomdp {command.name.split()[0]}: error: "), lines[0]
    assert path in lines[0] and reason in lines[0], lines[0]


@pytest.mark.parametrize("bad", BAD_PATHS, ids=[b.path for b in BAD_PATHS])
@pytest.mark.parametrize("command", COMMANDS, ids=[c.name for c in COMMANDS])
def test_a_bad_output_path_is_one_line_status_2_and_creates_nothing(
    command: Command,
    bad: BadPath,
    inputs: dict[str, str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(_argv(command, bad.path, inputs)) == 2
    captured = capsys.readouterr()
    _one_line_error(command, captured.err, bad.path, bad.reason)
    assert captured.out == ""
    assert not os.path.lexists(bad.path)
    assert _tree(tmp_path) == []  # no default runs/ directory either


@pytest.mark.parametrize("command", COMMANDS, ids=[c.name for c in COMMANDS])
def test_an_output_of_the_wrong_kind_is_one_line_status_2(
    command: Command,
    inputs: dict[str, str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """A file where a directory goes, or a directory where a file goes."""
    monkeypatch.chdir(tmp_path)
    if command.writes_a_file:
        target, reason = tmp_path / "a_directory", "is a directory"
        target.mkdir()
    else:
        target, reason = tmp_path / "a_file", "exists and is not a directory"
        target.write_text("kept\n", encoding="utf-8")
    before = _tree(tmp_path)
    assert main(_argv(command, str(target), inputs)) == 2
    _one_line_error(command, capsys.readouterr().err, str(target), reason)
    assert _tree(tmp_path) == before
    if target.is_file():
        assert target.read_text(encoding="utf-8") == "kept\n"


_PR_CAPBSET_DROP = 24
#: CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH, CAP_FOWNER: what lets root ignore a directory's mode.
_DAC_CAPABILITIES = (1, 2, 3)


def _without_dac_override() -> Callable[[], None]:
    libc = ctypes.CDLL(None, use_errno=True)

    def drop() -> None:  # in the child, before exec
        for capability in _DAC_CAPABILITIES:
            libc.prctl(_PR_CAPBSET_DROP, capability, 0, 0, 0)
        libc.prctl(1, 9, 0, 0, 0)  # PR_SET_PDEATHSIG = SIGKILL: die with the test

    return drop


@pytest.mark.parametrize("command", COMMANDS, ids=[c.name for c in COMMANDS])
def test_a_read_only_directory_is_one_line_status_2_in_a_real_process(
    command: Command, inputs: dict[str, str], tmp_path: Path
) -> None:
    read_only = tmp_path / "read_only"
    read_only.mkdir()
    read_only.chmod(0o555)
    out = read_only / "missing_parent" / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO / "src"), *sys.path])}
    done = subprocess.run(
        [sys.executable, "-m", "sapomdp.cli", *_argv(command, str(out), inputs)],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
        preexec_fn=_without_dac_override(), start_new_session=True, check=False,
    )  # fmt: skip
    assert done.returncode == 2, done.stderr
    _one_line_error(command, done.stderr, str(out), "permission denied")
    assert _tree(read_only) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["read_only"]
