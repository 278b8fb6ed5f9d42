"""Each robosuite arm on the paper's table: reach, grasps of the shipped objects, real-time factor.

For every arm (``--robots``, default all of :class:`~sapomdp.config.RobotName`), with
``configs/paper.toml`` and ``robot.name`` set:

- reach: the grip site, pointing down at z = 0.90 m (workspace frame, 10 cm over the table) on
  the centre line y = 0 (reached from ``scene.ee_start``, 0.50 m out), is pushed along +x 1 cm per
  control step until it stops
  following (less than 2 mm gained over 5 steps); the farthest x it got to, and its distance
  from the shoulder;
- grasps: from each shipped object's goal point (``hover_height`` above it) the arm's grasp
  primitive runs; held or not, and the object's lift height, m;
- grasps beyond the paper's layout (``--family-seeds``): the same grasps on tables of the
  ``family-spread`` scenario (``sapomdp.config.families``) at those seeds, its objects o1, o2,
  o3 built as the bowl, the spoon and the lemon, with ``family.min_spacing`` 0.19 m (the full
  bowl's and spoon's footprints, 8.5 and 9.9 cm, keep apart: no compact models); a fresh arm
  per table;
- physics + OSC alone: control steps/s of ``apply`` (50 substeps of 2 ms each), side by side
  in this process with a second arm running robosuite's controllers as they are
  (``lean_controllers=False``), in alternating blocks of 20 steps: the CPU-time ratio of the
  two is what :mod:`sapomdp.robot.robosuite_speed` gains, and their joint states must end
  equal (the same trajectory bit for bit);
- the closed loop without video (operator → arbitration → OSC + physics → belief → POMCP), the
  paper's default episode for seeds 0..N-1: simulated time / wall time, reset included.

Both rates are also given per CPU second of this process (``time.process_time``): on a shared
machine the wall-clock rate measures the load, the CPU rate what one core delivers.

Run: ``MUJOCO_GL=egl PYTHONPATH=src nice python benchmarks/arms.py [--robots Panda UR5e]
[--episodes 2] [--family-seeds 1000 1001 1002 1003] [--json out.json]``; prints Markdown tables
and the load average.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.robot.gl_backend import select_gl_backend

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "paper.toml"
OBJECTS = ("bowl", "spoon", "lemon")
#: The layout family of the held-out tables, and its spacing for the full-size objects, m.
FAMILY, FAMILY_SPACING = "family-spread", 0.19


def _reach(arm: Any, start: np.ndarray, height: float) -> float:
    """Farthest workspace x (m) the grip site follows to along y = 0 at ``height`` m, from a
    reset at ``start`` (m) and a descent to ``height``."""
    arm.reset(start)
    for _ in range(round(abs(start[2] - height) / 0.01) + 5):
        arm.apply(
            np.array([0.0, 0.0, float(np.clip(height - arm.target_position[2], -0.01, 0.01))])
        )
    best = [float(arm.ee_position()[0])]
    for _ in range(80):
        best.append(float(arm.apply(np.array([0.01, 0.0, 0.0]))[0]))
        if len(best) > 5 and best[-1] - best[-6] < 0.002:
            break
    return max(best)


def _grasps(arm: Any, config: Any) -> dict[str, dict[str, Any]]:
    """Each shipped object grasped from its goal point: held, lift height (m), steps (a goal
    point the arm cannot reach is a miss, with the reason)."""
    from sapomdp.errors import UserError

    out = {}
    for name in OBJECTS:
        position = next(o.position for o in config.scene.objects if o.name == name)
        try:
            arm.reset(np.asarray(position) + np.array([0.0, 0.0, config.scene.hover_height]))
        except UserError as exc:
            out[name] = {"held": False, "lift_m": None, "steps": 0, "error": str(exc)}
            continue
        steps = sum(1 for _ in arm.grasp_steps(name))
        outcome = arm.grasp_outcome()
        out[name] = {"held": outcome.held, "lift_m": outcome.lift_height_m, "steps": steps}
    return out


def family_grasps(robot: str, seed: int) -> dict[str, Any]:
    """The grasps on the family table of ``seed`` (its o1, o2, o3 as bowl, spoon, lemon)."""
    from sapomdp.config import load
    from sapomdp.errors import UserError
    from sapomdp.robot.robosuite_arm import RobosuiteArm

    table = load(FAMILY, [f"episode.seed={seed}", f"family.min_spacing={FAMILY_SPACING}"])
    placed = [
        f'{{name="{name}", position={list(o.position)}}}'
        for name, o in zip(OBJECTS, table.scene.objects, strict=False)
    ]
    config = load(
        CONFIG,
        [f'robot.name="{robot}"', f"scene.objects=[{', '.join(placed)}]"],
    )
    positions = {o.name: list(o.position) for o in config.scene.objects}
    try:
        arm = RobosuiteArm.from_config(config)
    except UserError as exc:  # a table the arm cannot take (out of its reach): every grasp missed
        missed = {"held": False, "lift_m": None, "steps": 0, "error": str(exc)}
        return {"seed": seed, "positions": positions, **{name: missed for name in OBJECTS}}
    try:
        grasps = _grasps(arm, config)
    finally:
        arm.close()
    return {"seed": seed, "positions": positions, **grasps}


def _physics_side_by_side(arm: Any, config: Any, blocks: int = 10) -> dict[str, Any]:
    """Physics + OSC of ``arm`` and of a fresh arm with robosuite's controllers as they are,
    alternating blocks of 20 ``apply`` steps (the same moves on both); rates per wall and CPU
    second of the lean arm, per CPU second of the other, and whether their states agree."""
    from sapomdp.robot.robosuite_arm import RobosuiteArm

    as_is = RobosuiteArm.from_config(config, lean_controllers=False)
    try:
        start = np.asarray(config.scene.ee_start)
        arm.reset(start)
        as_is.reset(start)
        wall = {"lean": 0.0, "as_is": 0.0}
        cpu = {"lean": 0.0, "as_is": 0.0}
        order = [("lean", arm), ("as_is", as_is)]
        for block in range(blocks):
            for key, which in order if block % 2 == 0 else order[::-1]:
                t0, c0 = time.perf_counter(), time.process_time()
                for k in range(20):
                    direction = 1.0 if ((20 * block + k) // 25) % 2 == 0 else -1.0
                    which.apply(np.array([0.0, 0.004 * direction, 0.0]))
                wall[key] += time.perf_counter() - t0
                cpu[key] += time.process_time() - c0
        simulated = 20 * blocks * config.model.dt
        same = bool(
            np.array_equal(arm.mj_data.qpos, as_is.mj_data.qpos)
            and np.array_equal(arm.mj_data.qvel, as_is.mj_data.qvel)
        )
    finally:
        as_is.close()
    return {
        "physics_rtf": simulated / wall["lean"],
        "physics_rtf_cpu": simulated / cpu["lean"],
        "physics_rtf_cpu_as_is": simulated / cpu["as_is"],
        "physics_same_state": same,
    }


def measure(robot: str, episodes: int, family_seeds: list[int]) -> dict[str, Any]:
    from sapomdp.assembly import run_config
    from sapomdp.config import load
    from sapomdp.robot.robosuite_arm import RobosuiteArm

    base = [f'robot.name="{robot}"', "episode.backend=robosuite"]
    config = load(CONFIG, base)
    t0 = time.perf_counter()
    arm = RobosuiteArm.from_config(config)
    build_s = time.perf_counter() - t0
    out: dict[str, Any] = {"robot": robot, "build_s": build_s, "reach_bound_m": arm.gripper.reach_m}
    try:
        reach_x = _reach(arm, np.asarray(config.scene.ee_start), 0.90)
        shoulder_ws = arm.frame.to_workspace(arm.gripper.shoulder_world)
        out["reach_x_m"] = reach_x
        out["reach_from_shoulder_m"] = float(
            np.linalg.norm(np.array([reach_x, 0.0, 0.90]) - shoulder_ws)
        )
        out.update(_grasps(arm, config))
        out.update(_physics_side_by_side(arm, config))
        sim_s = wall_s = cpu_s = 0.0
        for seed in range(episodes):
            cfg = load(CONFIG, [*base, f"episode.seed={seed}"])
            t0, c0 = time.perf_counter(), time.process_time()
            result = run_config(cfg, None, arm=arm)
            wall_s += time.perf_counter() - t0
            cpu_s += time.process_time() - c0
            sim_s += len(result.records) * cfg.model.dt
        out["loop_rtf"] = sim_s / wall_s
        out["loop_rtf_cpu"] = sim_s / cpu_s
        out["loop_steps"] = round(sim_s / config.model.dt)
    finally:
        arm.close()
    out["family"] = [family_grasps(robot, seed) for seed in family_seeds]
    return out


def _family_cells(row: dict[str, Any]) -> list[str]:
    """Per object: held / tables, and the lift heights (cm) of every table."""
    cells = []
    for name in OBJECTS:
        runs = [t[name] for t in row["family"]]
        held = sum(1 for r in runs if r["held"] and (r["lift_m"] or 0.0) >= 0.05)
        lifts = ", ".join(f"{100 * (r['lift_m'] or 0.0):.1f}" for r in runs)
        cells.append(f"{held}/{len(runs)} ({lifts})")
    return cells


def main() -> None:
    from sapomdp.config import RobotName

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=[r.value for r in RobotName])
    parser.add_argument("--episodes", type=int, default=2, help="closed-loop episodes per arm")
    parser.add_argument(
        "--family-seeds", type=int, nargs="*", default=[], help="held-out family tables"
    )
    parser.add_argument("--json", type=Path, help="also write the measurements here")
    args = parser.parse_args()
    select_gl_backend()  # before MuJoCo is imported
    load_before = os.getloadavg()
    rows = []
    for robot in args.robots:
        row = measure(robot, args.episodes, args.family_seeds)
        rows.append(row)
        print(json.dumps(row), flush=True)
        if args.json is not None:  # after each arm: a later failure keeps the rows so far
            args.json.write_text(json.dumps({"rows": rows, "load_before": load_before}, indent=2))
    load_after = os.getloadavg()
    print()
    print(
        "| arm | reach x at z 0.90 (from shoulder) | bowl | spoon | lemon | physics RTF wall "
        "(CPU; robosuite as is, CPU) | closed-loop RTF wall (CPU) |"
    )
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        cells = []
        for name in OBJECTS:
            g = r[name]
            lift = g["lift_m"] if g["lift_m"] is not None else 0.0
            cells.append(f"{'held' if g['held'] else 'not held'}, {100 * lift:.1f} cm")
        print(
            f"| {r['robot']} | {r['reach_x_m']:.2f} m ({r['reach_from_shoulder_m']:.2f} m) | "
            + " | ".join(cells)
            + f" | {r['physics_rtf']:.2f}x ({r['physics_rtf_cpu']:.1f}x; "
            f"{r['physics_rtf_cpu_as_is']:.1f}x{'' if r['physics_same_state'] else ', DIFFERS'}) "
            f"| {r['loop_rtf']:.2f}x "
            f"({r['loop_rtf_cpu']:.1f}x; {r['loop_steps']} steps) |"
        )
    if args.family_seeds:
        print(f"\n{FAMILY} tables {args.family_seeds}: held and lifted >= 5 cm / tables (lift, cm)")
        print("| arm | bowl | spoon | lemon |")
        print("|---|---|---|---|")
        for r in rows:
            print(f"| {r['robot']} | " + " | ".join(_family_cells(r)) + " |")
    print(f"\nload average (1, 5, 15 min): before {load_before}, after {load_after}")
    if args.json is not None:
        payload = {"rows": rows, "load_before": load_before, "load_after": load_after}
        args.json.write_text(json.dumps(payload, indent=2))


if __name__ == "__main__":
    main()
