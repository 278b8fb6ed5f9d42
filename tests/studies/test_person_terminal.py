"""A person's session through the terminal input, in a real pseudo-terminal: the study
prompts, the teleop session on the simulated Sawyer reading raw keys, the NASA-TLX and the
ranking typed as a participant would, all in one ``sapomdp study run --input terminal``."""

from __future__ import annotations

import json
import os
import re
import subprocess
import threading
import time
from pathlib import Path

import pytest

from sapomdp.autonomy.run_directory import EpisodeSummary, read_step_lines, read_summary
from sapomdp.studies.person import SESSION_FILE
from tests.experiments.conftest import cli_command, cli_env
from tests.processes import HANG_CEILING_S, die_with_parent, kill_group
from tests.studies.conftest import conditions, write_protocol

PROTOCOL = """
instructions = "Steer the arm with the keys shown."
scenarios = ["paper"]
trials_per_condition = 1
targets = ["lemon"]
[set]
"planner.budget_simulations" = 100
""" + conditions("teleop", "pomcp")


class Terminal:
    """The master side of a pseudo-terminal: collects everything the child writes."""

    def __init__(self, fd: int) -> None:
        self.fd = fd
        self.text = ""
        self._lock = threading.Lock()
        threading.Thread(target=self._pump, daemon=True).start()

    def _pump(self) -> None:
        while True:
            try:
                data = os.read(self.fd, 4096)
            except OSError:  # EIO: the child closed its side
                return
            if not data:
                return
            with self._lock:
                self.text += data.decode(errors="replace")

    def wait_for(self, pattern: str, count: int = 1, timeout_s: float = HANG_CEILING_S) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if len(re.findall(pattern, self.text)) >= count:
                    return
            time.sleep(0.05)
        raise AssertionError(f"no {pattern!r} (x{count}) in:\n{self.text[-3000:]}")

    def type(self, keys: str, gap_s: float = 0.0) -> None:
        for key in keys if gap_s else [keys]:
            os.write(self.fd, key.encode())
            time.sleep(gap_s)


@pytest.mark.slow
def test_a_person_runs_the_protocol_from_the_terminal(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path, PROTOCOL)
    study = tmp_path / "study"
    master, slave = os.openpty()
    proc = subprocess.Popen(
        cli_command("study", "run", str(spec), "--participant", "P05", "--input", "terminal",
                    "--out", str(study)),
        env={**cli_env(), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "osmesa")},
        stdin=slave, stdout=slave, stderr=slave, start_new_session=True,
        preexec_fn=die_with_parent,
    )  # fmt: skip
    os.close(slave)
    term = Terminal(master)
    try:
        term.wait_for("Steer the arm with the keys shown")
        for n, (keys, tlx) in enumerate((("wwwa", "60 50 40 30 20 10"), ("", "5 5 5 5 5 5")), 1):
            term.wait_for(r"Grasp the LEMON, then press q", n)
            term.type("\n")
            term.wait_for("sapomdp teleop keys:", n)
            time.sleep(1.0)
            term.type(keys, gap_s=0.4)
            time.sleep(1.0)
            term.type("q")
            term.wait_for("Workload questionnaire", n)
            term.type("".join(f"{x}\n" for x in ["101", *tlx.split()]))  # 101: asked again
        term.wait_for("Preference: rank the conditions A, B")
        term.type("B A\n")
        assert proc.wait(timeout=120) == 0, term.text[-3000:]
    finally:
        if proc.poll() is None:
            kill_group(proc)
        os.close(master)
    term.wait_for("manifest:")
    assert term.text.count("is not a whole number from 0 to 100") == 2
    assert "condition order condition A, condition B" in term.text
    assert "pomcp" not in term.text  # the participant is told labels, not planners
    entry = json.loads((study / "manifest.json").read_text())["participants"]["P05"]
    assert entry["mode"] == "person:terminal"
    assert entry["order"] == ["teleop", "pomcp"]
    assert [t["status"] for t in entry["trials"]] == ["finished", "finished"]
    assert entry["questionnaires"]["teleop"]["raw_tlx"] == 35.0
    assert entry["questionnaires"]["pomcp"]["raw_tlx"] == 5.0
    assert entry["preference"]["ranking"] == ["pomcp", "teleop"]
    assert entry["preference"]["source"] == "person"
    assert {q["source"] for q in entry["questionnaires"].values()} == {"person"}
    teleop_dir, pomcp_dir = (study / t["dir"] for t in entry["trials"])
    for run_dir in (teleop_dir, pomcp_dir):
        summary = EpisodeSummary.from_json(read_summary(run_dir))
        assert summary.backend == "robosuite" and summary.true_goal == "lemon"
        assert (run_dir / SESSION_FILE).is_file()
        lines = [line for _, line in read_step_lines(run_dir)]
        assert lines and all(line["episode"] == 1 and line["assistance"] for line in lines)
        assert summary.steps == len(lines)
    teleop = EpisodeSummary.from_json(read_summary(teleop_dir))
    assert teleop.planner == "teleop"
    assert teleop.user_inputs >= 4  # the typed w, w, w, a (each held a few steps)
    moves = {line["operator_input"] for _, line in read_step_lines(teleop_dir)}
    assert {"+x", "+y"} <= moves
