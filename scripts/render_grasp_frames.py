"""Render a robosuite arm's grasp to PNG frames, to check by eye that the fingers close on it.

Usage (from the repository root)::

    MUJOCO_GL=osmesa PYTHONPATH=src python scripts/render_grasp_frames.py lemon /tmp/frames \
        --set robot.name='"Panda"'

It resets the arm at the object's goal point in ``configs/paper.toml`` (``hover_height`` above
the object), runs the grasp with a close-up camera, writes the last frame of each phase as
``<object>_<step>_<phase>.png`` and prints the outcome.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import imageio.v3 as iio
import numpy as np

from sapomdp.config import load
from sapomdp.robot.robosuite_arm import CameraView, RobosuiteArm, table_frame


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("object", help="scene object to grasp: bowl, spoon or lemon")
    parser.add_argument("out", type=Path, help="directory for the PNG frames")
    parser.add_argument("--config", type=Path, default=Path("configs/paper.toml"))
    parser.add_argument("--azimuth", type=float, default=180.0, help="camera azimuth, deg")
    parser.add_argument("--set", action="append", default=[], help="config override KEY=VALUE")
    args = parser.parse_args()
    config = load(args.config, args.set)
    position_ws = np.asarray(
        next(o.position for o in config.scene.objects if o.name == args.object), dtype=np.float64
    )
    x, y, z = (float(v) for v in table_frame(config.robot.name).to_world(position_ws))
    camera = CameraView((x, y, z + 0.04), distance=0.4, azimuth=args.azimuth, elevation=-12.0)
    arm = RobosuiteArm.from_config(config, render_size=(480, 360), camera=camera)
    try:
        arm.reset(position_ws + np.array([0.0, 0.0, config.scene.hover_height]))
        args.out.mkdir(parents=True, exist_ok=True)
        frames = []
        for i, step in enumerate(arm.grasp_steps(args.object)):
            text = f"{args.object} {step.phase} step {i} closure {step.gripper_closure:.2f}"
            frames.append((step.phase, arm.render_frame({}, [text])))
        for i, (phase, frame) in enumerate(frames):
            if i + 1 == len(frames) or frames[i + 1][0] != phase:
                iio.imwrite(args.out / f"{args.object}_{i:03d}_{phase}.png", frame)
        print(arm.grasp_outcome(), f"{len(frames)} steps")
    finally:
        arm.close()


if __name__ == "__main__":
    main()
