"""The documentation's shown outputs are what the commands print: each transcript (``$ command``
lines, each followed by the lines it prints) is read from its page under ``docs/`` and run in a
scratch directory (with the checkout's ``configs`` and ``examples``), and the printed lines are
compared — exactly, except wall-clock numbers and the digits the pages round.

Cheap (run in every suite): the demo's one-line errors, the devices' errors, the ``solve``
JSON, the Minari export and read-back, the study's participant-ID error, the Gymnasium snippet
(40 kinematic episodes, ~8 s of CPU), your own scenario (one kinematic episode) and your own
POMDP (the corridor file as shipped; HSVI for 30 trials and 100 evaluated runs, ~5 s of CPU).
Slow (marked): the Sawyer demo's summary (~1 min of physics and video). Not run: ``evaluate``
over 1000 / RockSample runs (their outputs are not shown) and ``study run bad.toml`` (its file is
the reader's own).
"""

from __future__ import annotations

import json
import math
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from tests.processes import die_with_parent, sapomdp_env

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "docs"


def page(name: str) -> str:
    """The Markdown of the documentation page ``docs/<name>``."""
    return (DOCS / name).read_text(encoding="utf-8")


def transcript(name: str, first_command: str) -> list[tuple[str, list[str]]]:
    """The transcript block of page ``name`` that holds ``$ first_command``: (command, printed
    lines) for each ``$`` line from it to the end of its code block."""
    text = page(name)
    start = text.index(f"$ {first_command}")
    end = text.index("```", start)
    pairs: list[tuple[str, list[str]]] = []
    for line in text[start:end].splitlines():
        if line.startswith("$ "):
            pairs.append((line[2:], []))
        elif line and pairs:
            pairs[-1][1].append(line)
    return pairs


@pytest.fixture
def scratch(tmp_path: Path) -> Path:
    """A user's working directory: the checkout's configs and examples, nothing else."""
    for name in ("configs", "examples"):
        (tmp_path / name).symlink_to(REPO / name)
    return tmp_path


def run_shell(command: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """``command`` as a user's shell runs it, ``sapomdp`` from this checkout."""
    bin_dir = cwd / ".bin"
    bin_dir.mkdir(exist_ok=True)
    launcher = bin_dir / "sapomdp"
    launcher.write_text(f'#!/bin/sh\nexec {sys.executable} -m sapomdp.cli "$@"\n')
    launcher.chmod(0o755)
    env = sapomdp_env(PATH=f"{bin_dir}{os.pathsep}{Path(sys.executable).parent}"
                      f"{os.pathsep}{os.environ['PATH']}")  # fmt: skip
    return subprocess.run(
        ["bash", "-c", command], cwd=cwd, env=env, capture_output=True, text=True,
        timeout=900, preexec_fn=die_with_parent, start_new_session=True, check=False,
    )  # fmt: skip


def printed(done: subprocess.CompletedProcess[str]) -> list[str]:
    return [line for line in (done.stdout + done.stderr).splitlines() if line.strip()]


def test_the_demo_errors(scratch: Path) -> None:
    for command, shown in transcript("tutorials/demo.md", "sapomdp demo --set belief.temp"):
        done = run_shell(command, scratch)
        assert done.returncode == 2 and printed(done) == shown, (command, done.stderr)


def test_the_device_errors(scratch: Path) -> None:
    for command, shown in transcript("tutorials/teleop.md", "sapomdp teleop --input gamepad"):
        done = run_shell(command, scratch)
        assert done.returncode == 2 and printed(done) == shown, (command, done.stderr)


def test_the_study_participant_error(scratch: Path) -> None:
    (command, shown), *_ = transcript("tutorials/user-study.md", "sapomdp study run configs/")
    done = run_shell(command, scratch)
    assert done.returncode == 2 and printed(done) == shown, done.stderr


#: solve's JSON: wall-clock seconds, not compared; everything else is the same on any load.
WALL_CLOCK_KEYS = {"time_s"}


def test_the_solve_json(scratch: Path) -> None:
    (command, (shown_line,)), *_ = transcript("tutorials/pomdp.md", "sapomdp solve examples/")
    done = run_shell(command, scratch)
    assert done.returncode == 0, done.stderr
    got, shown = json.loads(done.stdout), json.loads(shown_line)
    assert got.keys() == shown.keys()
    for key, value in shown.items():
        if key in WALL_CLOCK_KEYS:
            continue
        if isinstance(value, float):
            digits = len(repr(value).split(".")[1])
            tolerance = 0.5 * 10.0**-digits
            assert math.isclose(got[key], value, abs_tol=tolerance + 1e-12), (key, got[key])
        else:
            assert got[key] == value, key


def test_the_minari_export_and_read_back(scratch: Path) -> None:
    pairs = transcript(
        "tutorials/gymnasium.md", "sapomdp demo --config paper --backend kinematic --out runs/demo"
    )
    text = page("tutorials/gymnasium.md")
    block = text[text.index("$ MINARI_DATASETS_PATH=datasets python -c '") :]
    closing = block.index("'\n", len("$ MINARI_DATASETS_PATH=datasets python -c '"))
    python_command = block[2 : closing + 1]  # the quoted multi-line program
    shown_read_back = block[closing + 2 :].splitlines()[0]
    for command, shown in pairs[:2]:
        done = run_shell(command, scratch)
        assert done.returncode == 0 and printed(done) == shown, (command, done.stderr)
    done = run_shell(python_command, scratch)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == shown_read_back


def program_and_output(name: str, first_line: str) -> tuple[str, list[str]]:
    """The ```python block of page ``name`` that starts with ``first_line``, and the lines of the
    plain code block right after it (what the program prints)."""
    text = page(name)
    start = text.index(f"```python\n{first_line}")
    code = text[start + len("```python\n") : text.index("```", start + 10)]
    after = text.index("```\n", text.index("```", start + 10) + 3) + 4
    return code, text[after : text.index("```", after)].strip().splitlines()


def test_the_gymnasium_snippet(scratch: Path) -> None:
    code, shown = program_and_output("tutorials/gymnasium.md", "import gymnasium as gym")
    done = run_shell(f"python -c {shlex.quote(code)}", scratch)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines() == shown


#: demo lines with wall-clock numbers: compared with the numbers masked.
_PLANNING = re.compile(r"planning: [\d.]+ ms mean, [\d.]+ ms max")


@pytest.mark.slow
def test_the_sawyer_demo_summary(scratch: Path) -> None:
    text = page("tutorials/demo.md")
    start = text.index("```\nsuccess: ")
    shown = text[start + 4 : text.index("```", start + 4)].strip().splitlines()
    done = run_shell("sapomdp demo --quiet --out runs/demo", scratch)
    assert done.returncode == 0, done.stderr
    got = done.stdout.strip().splitlines()

    def masked(lines: list[str]) -> list[str]:
        lines = [_PLANNING.sub("planning: <wall clock>", line) for line in lines]
        return [re.sub(r"wrote \S+/episode", "wrote <out>/episode", line) for line in lines]

    assert masked(got) == masked(shown)


def test_your_own_scenario(scratch: Path) -> None:
    text = page("tutorials/scenario.md")
    start = text.index("```toml\n", text.index("`my-table.toml`:")) + len("```toml\n")
    (scratch / "my-table.toml").write_text(text[start : text.index("```", start)])
    (command, shown), *_ = transcript("tutorials/scenario.md", "sapomdp demo --config my-table")
    done = run_shell(command, scratch)
    assert done.returncode == 0, done.stderr
    got = [_PLANNING.sub("planning: <wall clock>", line) for line in printed(done)]
    assert got == [_PLANNING.sub("planning: <wall clock>", line) for line in shown]


def test_your_own_pomdp(scratch: Path) -> None:
    text = page("tutorials/pomdp.md")
    start = text.index("```text\n", text.index("`examples/problems/corridor.pomdp`")) + 8
    shown_file = text[start : text.index("```", start)]
    assert shown_file == (REPO / "examples/problems/corridor.pomdp").read_text(encoding="utf-8")
    code, shown = program_and_output("tutorials/pomdp.md", "from sapomdp.core.evaluate")
    done = run_shell(f"python -c {shlex.quote(code)}", scratch)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines() == shown
