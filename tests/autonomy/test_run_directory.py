"""The run directory's writer and readers agree: what a run writes reads back the same."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sapomdp.assembly import run_config
from sapomdp.autonomy.run_directory import (
    EPISODE_FILE,
    EpisodeSummary,
    StepRecord,
    read_steps,
    read_summary,
)
from sapomdp.config import load
from sapomdp.errors import UserError


def test_an_episode_reads_back_as_written(tmp_path: Path) -> None:
    config = load(overrides=['episode.backend="kinematic"', "episode.max_steps=25"])
    result = run_config(config, tmp_path)
    steps = read_steps(tmp_path)
    assert [s.to_json() for s in steps] == [r.to_json() for r in result.records]
    assert EpisodeSummary.from_json(read_summary(tmp_path)) == result.summary
    assert json.loads((tmp_path / "config.json").read_text())["episode"]["max_steps"] == 25


def test_a_malformed_step_names_its_line(tmp_path: Path) -> None:
    config = load(overrides=['episode.backend="kinematic"', "episode.max_steps=3"])
    run_config(config, tmp_path)
    lines = (tmp_path / EPISODE_FILE).read_text().splitlines()
    broken = json.loads(lines[1])
    del broken["belief"]
    lines[1] = json.dumps(broken)
    (tmp_path / EPISODE_FILE).write_text("\n".join(lines) + "\n")
    with pytest.raises(UserError, match=r"episode.jsonl:2: step has no 'belief'"):
        read_steps(tmp_path)


def test_a_summary_without_a_field_is_named() -> None:
    with pytest.raises(UserError, match="summary has no 'success'"):
        EpisodeSummary.from_json({})


def test_a_step_with_a_wrong_type_is_one_line(tmp_path: Path) -> None:
    config = load(overrides=['episode.backend="kinematic"', "episode.max_steps=1"])
    line = run_config(config).records[0].to_json()
    line["ee_position"] = "here"
    with pytest.raises(UserError, match="line 7: malformed step"):
        StepRecord.from_json(line, "line 7")


@pytest.mark.parametrize("field", ["ee_position", "belief", "entropy_bits"])
def test_a_step_with_a_nan_is_malformed(field: str) -> None:
    config = load(overrides=['episode.backend="kinematic"', "episode.max_steps=1"])
    line = run_config(config).records[0].to_json()
    if field == "ee_position":
        line[field] = [float("nan"), 0.0, 1.0]
    elif field == "belief":
        line[field] = {name: float("nan") for name in line[field]}
    else:
        line[field] = float("inf")
    with pytest.raises(UserError, match=r"line 3: malformed step .*not a finite number"):
        StepRecord.from_json(line, "line 3")
