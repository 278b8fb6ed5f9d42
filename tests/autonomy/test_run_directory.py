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


@pytest.mark.parametrize("field", ["ee_position", "belief", "entropy_bits", "operator_model"])
def test_a_step_with_a_nan_is_malformed(field: str) -> None:
    config = load(overrides=['episode.backend="kinematic"', "episode.max_steps=1"])
    line = run_config(config).records[0].to_json()
    if field == "ee_position":
        line[field] = [float("nan"), 0.0, 1.0]
    elif field in ("belief", "operator_model"):
        line[field] = {name: float("nan") for name in line[field]}
    else:
        line[field] = float("inf")
    with pytest.raises(UserError, match=r"line 3: malformed step .*not a finite number"):
        StepRecord.from_json(line, "line 3")


def _operator_models(kind: str, *overrides: str) -> tuple[dict[str, float], dict[str, float]]:
    config = load(
        overrides=[
            'episode.backend="kinematic"',
            "episode.max_steps=40",
            f'operator.kind="{kind}"',
            *overrides,
        ]
    )
    records = run_config(config).records
    first, last = records[0].operator_model, records[-1].operator_model
    assert first is not None and last is not None
    return first, last


def test_each_step_records_what_the_filter_believes_about_the_operator() -> None:
    # adaptive silence (the default): the kind is learnt from the inputs within 40 steps
    first, reactive = _operator_models("reactive")
    assert set(first) == {"inconsistent", "reactive"}
    assert reactive["reactive"] > 0.99 and reactive["inconsistent"] < 0.01
    _, open_loop = _operator_models("switching")
    assert open_loop["reactive"] < 0.01 and open_loop["inconsistent"] < 0.01
    # the learnt switch rate adds its regime; ignore silence has no reactive kind
    _, two_rates = _operator_models("reactive", "belief.fast_switch_probability=0.01")
    assert set(two_rates) == {"inconsistent", "reactive", "fast_switching"}
    assert 0.0 < two_rates["fast_switching"] < 1.0
    _, ignore = _operator_models("reactive", 'belief.silence="ignore"')
    assert set(ignore) == {"inconsistent"}
