"""robomimic export, read back with h5py and compared with the run directory."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from sapomdp.autonomy.run_directory import read_steps
from sapomdp.datasets import DatasetFormat, export_dataset


def test_robomimic_layout_reads_back(demo_run: Path, teleop_run: Path, tmp_path: Path) -> None:
    result = export_dataset([demo_run, teleop_run], DatasetFormat.ROBOMIMIC, tmp_path)
    records = read_steps(demo_run)
    n = len(records)
    with h5py.File(result.path, "r") as f:
        data = f["data"]
        assert sorted(data) == ["demo_0", "demo_1", "demo_2"]
        assert data.attrs["total"] == n + 12 + 3
        env_args = json.loads(data.attrs["env_args"])
        assert env_args["env_name"] == "sapomdp/SharedAutonomy-v0" and env_args["type"] == 2
        assert env_args["env_kwargs"]["config"]["scene"]["default_goal"] == "bowl"
        demo = data["demo_0"]
        assert demo.attrs["num_samples"] == n and demo.attrs["grasped"] == "lemon"
        ee = np.array([r.ee_position for r in records])
        np.testing.assert_allclose(demo["next_obs/ee_position"][:], ee)
        np.testing.assert_allclose(demo["obs/ee_position"][1:], ee[:-1])
        np.testing.assert_allclose(demo["obs/ee_position"][0], [0.5, 0.0, 1.0])  # ee_start
        np.testing.assert_allclose(
            demo["actions"][:], np.array([r.command for r in records]) / 0.01
        )
        assert np.abs(demo["actions"][:]).max() <= 1.0 + 1e-9
        goals = ["bowl", "spoon", "lemon"]
        assert [goals[i] for i in demo["obs/intent"][:]] == [r.operator_goal for r in records]
        assert demo["dones"][-1] == 1 and demo["dones"][:-1].sum() == 0
        assert demo["rewards"][-1] == 10.0
        assert demo["states"].shape == (n, 4)
        assert demo["obs/belief"].shape == (n, 3) and demo["obs/goal_positions"].shape == (n, 3, 3)
        assert [m.decode() for m in f["mask/train"][:]] == ["demo_0", "demo_1", "demo_2"]
