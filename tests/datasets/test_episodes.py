"""Run directories as dataset episodes: the observations, labels and rewards they carry."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from sapomdp.assembly import run_config
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.run_directory import read_steps, read_summary
from sapomdp.datasets.episodes import IntentSource, read_episodes, read_run_episodes
from sapomdp.errors import UserError
from sapomdp.experiments.scenarios import load_scenario


def test_a_demo_is_one_episode_matching_its_records(demo_run: Path) -> None:
    [episode] = read_run_episodes(demo_run)
    records = read_steps(demo_run)
    summary = read_summary(demo_run)
    assert episode.steps == len(records) == summary["steps"]
    np.testing.assert_allclose(episode.ee_position[0], episode.config.scene.ee_start)
    np.testing.assert_allclose(episode.ee_position[1:], [r.ee_position for r in records])
    np.testing.assert_allclose(episode.belief[0], [0.6, 0.2, 0.2])  # the prior
    assert [episode.input_names[i] for i in episode.operator_input[1:]] == [
        r.operator_input for r in records
    ]
    assert [episode.action_names[i] for i in episode.robot_action] == [
        r.robot_action for r in records
    ]
    assert episode.intent_source is IntentSource.RECORDED
    assert [episode.object_names[i] for i in episode.intent[:-1]] == [
        r.operator_goal for r in records
    ]
    assert episode.terminated and episode.grasped == summary["grasped"] == "lemon"


def test_rewards_are_the_models_on_the_recorded_transitions(demo_run: Path) -> None:
    [episode] = read_run_episodes(demo_run)
    model = SharedAutonomyPOMDP.from_config(episode.config)
    for k in range(episode.steps - 1):
        expected = model.move_reward(
            episode.ee_position[k], episode.ee_position[k + 1], int(episode.intent[k])
        )
        assert episode.reward[k] == pytest.approx(expected)
    assert episode.reward[-1] == 10.0  # grasped the operator's goal


def test_teleop_sessions_split_into_episodes_with_hindsight_or_no_intent(teleop_run: Path) -> None:
    episodes = read_run_episodes(teleop_run)
    assert [e.steps for e in episodes] == [12, 3]
    assert all(e.intent_source is IntentSource.UNKNOWN for e in episodes)  # nothing grasped
    assert all((e.intent == -1).all() and (e.reward == 0).all() for e in episodes)
    np.testing.assert_allclose(episodes[1].ee_position[0], episodes[1].config.scene.ee_start)


def test_a_sweeps_results_are_refused_with_the_exportable_kinds(tmp_path: Path) -> None:
    (tmp_path / "results.csv").write_text("spec_id,seed\n")
    with pytest.raises(UserError, match=r"sweep.s results.*`sapomdp demo` and `sapomdp teleop`"):
        read_run_episodes(tmp_path)
    with pytest.raises(UserError, match="sweep's results"):
        read_run_episodes(tmp_path / "results.csv")
    with pytest.raises(UserError, match="does not exist"):
        read_run_episodes(tmp_path / "missing")


def test_runs_of_different_scenes_are_refused(demo_run: Path, tmp_path: Path) -> None:
    run_config(load_scenario("paper-2d", ['episode.backend="kinematic"']), tmp_path / "2d")
    with pytest.raises(UserError, match=r"6 actions differ from .*8\); export runs of one scene"):
        read_episodes([demo_run, tmp_path / "2d"])


def test_a_grasp_by_a_person_labels_the_intent_in_hindsight(teleop_grasp_run: Path) -> None:
    [episode] = read_run_episodes(teleop_grasp_run)
    assert episode.intent_source is IntentSource.HINDSIGHT and episode.grasped == "lemon"
    assert (episode.intent == 2).all() and episode.terminated
    assert episode.reward[-1] == 10.0


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("belief", {}, "step 1 has no belief for bowl, spoon, lemon"),
        ("grasp_phase", "zzz", "grasp_phase 'zzz' is not one of none, decide"),
    ],
)
def test_a_malformed_record_is_one_line(
    demo_run: Path, tmp_path: Path, field: str, value: object, message: str
) -> None:
    broken = tmp_path / "run"
    shutil.copytree(demo_run, broken)
    path = broken / "episode.jsonl"
    lines = path.read_text(encoding="utf-8").splitlines()
    first = json.loads(lines[0])
    first[field] = value
    lines[0] = json.dumps(first)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(UserError, match=message):
        read_run_episodes(broken)
