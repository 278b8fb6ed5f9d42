"""Real-time factor of the shared-control loop on the simulated Sawyer.

Measures, at the default settings of ``configs/paper.toml`` with ``episode.backend=robosuite``:

- physics + OSC alone: control steps/s of ``RobosuiteArm.apply`` (50 substeps each);
- the closed loop (operator → arbitration → OSC + physics → belief → planner) over whole
  episodes: simulated time / wall time;
- offscreen rendering: ms per belief-tinted frame (only if an OpenGL backend works).

Run: ``PYTHONPATH=src python benchmarks/realtime_factor.py [--episodes N]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from sapomdp.robot.gl_backend import select_gl_backend

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "paper.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--steps", type=int, default=200, help="physics-only control steps")
    args = parser.parse_args()
    gl = select_gl_backend()  # before MuJoCo is imported

    from sapomdp.assembly import run_config
    from sapomdp.config import load
    from sapomdp.robot.robosuite_arm import RobosuiteArm
    from sapomdp.robot.video import belief_lines, belief_tints

    config = load(CONFIG, ["episode.backend=robosuite"])
    arm = RobosuiteArm.from_config(config)
    dt = config.model.dt
    start = np.asarray(config.scene.ee_start)
    arm.reset(start)
    for _ in range(20):  # warm-up (numba JIT in robosuite)
        arm.apply(np.zeros(3))
    arm.reset(start)
    t0 = time.perf_counter()
    for k in range(args.steps):
        direction = 1.0 if (k // 40) % 2 == 0 else -1.0
        arm.apply(np.array([0.0, 0.004 * direction, 0.0]))
    physics_s = time.perf_counter() - t0
    rate = args.steps / physics_s
    print(f"physics + OSC: {rate:.1f} control steps/s = {rate * dt:.1f}x real time")

    sim_s = wall_s = 0.0
    plan_ms: list[float] = []
    for seed in range(args.episodes):
        cfg = load(CONFIG, ["episode.backend=robosuite", f"episode.seed={seed}"])
        result = run_config(cfg, None, arm=arm)
        summary = result.summary
        wall_s += summary.wall_time_s  # the control steps; reset is in setup_s
        sim_s += len(result.records) * dt
        plan_ms += [r.planning_ms for r in result.records]
        print(
            f"  episode seed {seed}: {len(result.records)} steps, grasped {summary.grasped}, "
            f"{summary.wall_time_s:.2f} s wall (+ {summary.setup_s:.2f} s reset)"
        )
    print(
        f"closed loop ({config.planner.kind.value}, {config.planner.budget_simulations} "
        f"simulations): real-time factor {sim_s / wall_s:.2f}x "
        f"({1000 * wall_s / (sim_s / dt):.1f} ms per control step, "
        f"planning {np.mean(plan_ms):.1f} ms of it)"
    )
    if gl.available:
        belief = {o.name: 1.0 / len(config.scene.objects) for o in config.scene.objects}
        arm.render_frame(belief_tints(belief), belief_lines(belief, 1.585))  # context warm-up
        t0 = time.perf_counter()
        for _ in range(10):
            arm.render_frame(belief_tints(belief), belief_lines(belief, 1.585))
        ms = 100.0 * (time.perf_counter() - t0)
        print(
            f"render ({gl.backend}, {arm.render_size[0]}x{arm.render_size[1]}): {ms:.1f} ms/frame"
        )
    else:
        print(gl.message)
    arm.close()


if __name__ == "__main__":
    main()
