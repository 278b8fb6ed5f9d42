"""Minari export, read back with ``minari.load_dataset`` and compared with the run directory."""

from __future__ import annotations

from pathlib import Path

import minari
import numpy as np
import pytest

from sapomdp.autonomy.run_directory import read_steps
from sapomdp.datasets import DatasetFormat, export_dataset
from sapomdp.datasets.minari_format import DEFAULT_DATASET_ID
from sapomdp.envs import DISCRETE_ID
from sapomdp.errors import UserError


def test_minari_reads_back_every_step(
    demo_run: Path, teleop_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    result = export_dataset([demo_run, teleop_run], DatasetFormat.MINARI, tmp_path)
    assert result.path == tmp_path / DEFAULT_DATASET_ID and result.episodes == 3
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    dataset = minari.load_dataset(DEFAULT_DATASET_ID)
    records = read_steps(demo_run)
    assert dataset.total_episodes == 3 and dataset.total_steps == len(records) + 12 + 3
    demo, first_teleop, _ = dataset.iterate_episodes()
    obs = demo.observations
    np.testing.assert_allclose(obs["ee_position"][1:], [r.ee_position for r in records], atol=1e-6)
    np.testing.assert_allclose(
        obs["belief"][1:], [list(r.belief.values()) for r in records], atol=1e-6
    )
    inputs = ("none", "+x", "-x", "+y", "-y", "+z", "-z", "grasp")
    actions = ("stay", *inputs[1:])
    assert [inputs[i] for i in obs["operator_input"][1:]] == [r.operator_input for r in records]
    assert [actions[i] for i in demo.actions] == [r.robot_action for r in records]
    goals = ("bowl", "spoon", "lemon")
    assert [goals[i] for i in demo.infos["intent"][:-1]] == [r.operator_goal for r in records]
    np.testing.assert_allclose(demo.infos["command"][1:], [r.command for r in records])
    assert demo.terminations[-1] and not demo.terminations[:-1].any()
    assert demo.rewards[-1] == 10.0  # the lemon, the operator's goal
    assert dataset.observation_space["belief"].shape == (3,)
    assert (first_teleop.infos["intent"] == -1).all()


def test_an_existing_dataset_is_not_overwritten(demo_run: Path, tmp_path: Path) -> None:
    export_dataset([demo_run], DatasetFormat.MINARI, tmp_path)
    with pytest.raises(UserError, match="exists"):
        export_dataset([demo_run], DatasetFormat.MINARI, tmp_path)


def test_the_dataset_recovers_its_environment(
    demo_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The env spec is recorded: ``recover_environment()`` builds the run's environment (its
    objects, arm and the belief observed), whose spaces are the dataset's."""
    export_dataset([demo_run], DatasetFormat.MINARI, tmp_path)
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    dataset = minari.load_dataset(DEFAULT_DATASET_ID)
    assert dataset.spec.env_spec is not None and dataset.spec.env_spec.id == DISCRETE_ID
    env = dataset.recover_environment()
    try:
        assert env.observation_space == dataset.observation_space
        assert env.action_space == dataset.action_space
        obs, _ = env.reset(seed=0)
        episode = next(dataset.iterate_episodes())
        np.testing.assert_allclose(obs["goal_positions"], episode.observations["goal_positions"][0])
        np.testing.assert_allclose(obs["ee_position"], episode.observations["ee_position"][0])
    finally:
        env.close()
