"""Read a `sapomdp export-dataset --format lerobot` directory back with LeRobot itself.

A manual check, not a test: LeRobot needs torch, so it is not one of sapomdp's dependencies.
In a scratch venv: `pip install 'lerobot==0.3.3'` (the last release on dataset format v2.1),
then `HF_HUB_OFFLINE=1 python scripts/check_lerobot_dataset.py DATASET_DIR...`.
"""

from __future__ import annotations

import sys

from lerobot.datasets.lerobot_dataset import CODEBASE_VERSION, LeRobotDataset


def main(roots: list[str]) -> None:
    print("lerobot codebase", CODEBASE_VERSION)
    for root in roots:
        dataset = LeRobotDataset("local/sapomdp", root=root, video_backend="pyav")
        print(
            root, "episodes", dataset.num_episodes, "frames", dataset.num_frames, "fps", dataset.fps
        )
        first, last = dataset[0], dataset[dataset.num_frames - 1]
        print({k: tuple(v.shape) if hasattr(v, "shape") else v for k, v in first.items()})
        belief = [round(float(x), 3) for x in last["observation.belief"]]
        print(
            "last frame: next.done",
            bool(last["next.done"]),
            "intent",
            int(last["intent"]),
            "belief",
            belief,
        )


if __name__ == "__main__":
    main(sys.argv[1:])
