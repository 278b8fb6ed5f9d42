"""The explorer's recording read back: every step, every channel, equal to the run directory
it was made from (episode.jsonl, timings.jsonl, config.json)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from sapomdp.assembly import build
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.run_directory import RunWriter, summarize
from sapomdp.cli import main
from sapomdp.config import PlannerKind, load
from sapomdp.explorer import recording as rec
from sapomdp.explorer.episodes import find_episodes
from sapomdp.explorer.readback import read_recording
from tests.autonomy.goals_setup import PAPER, integrating_arm


def _rgba(rgb: np.ndarray) -> int:
    """Rerun's packed colour (0xRRGGBBAA) of an opaque RGB."""
    r, g, b = (int(x) for x in rgb)
    return (r << 24) | (g << 16) | (b << 8) | 0xFF


def _check_recording(run_dir: Path, rrd: Path) -> None:
    (episode,) = find_episodes(run_dir)
    steps, static = read_recording(rrd)
    lines = [json.loads(x) for x in (run_dir / "episode.jsonl").read_text().splitlines()]
    timings = {
        t["t"]: t for t in map(json.loads, (run_dir / "timings.jsonl").read_text().splitlines())
    }
    config = episode.config
    names = list(config.object_names)
    positions = [list(o.position) for o in config.scene.objects]
    actions = SharedAutonomyPOMDP.from_config(config).action_names()
    blend = config.planner.kind is PlannerKind.BLEND
    assert {int(line["t"]) for line in lines} == set(steps[rec.END_EFFECTOR])
    path = [list(config.scene.ee_start)]
    previous_t = None
    for line in lines:
        t = line["t"]
        probs = [line["belief"].get(n, 0.0) for n in names]  # a vanished object: 0
        objects = steps[rec.OBJECTS][t]
        shown, where = names, positions
        if "goal_points" in line:  # moved, new or vanished objects (3D: hover below)
            shown = list(line["goal_points"])
            hover = config.scene.hover_height
            where = [[x, y, z - hover] for x, y, z in line["goal_points"].values()]
        np.testing.assert_allclose(objects["Points3D:positions"], where, rtol=1e-6)
        shown_probs = [line["belief"][n] for n in shown]
        labels = [f"{n} {p:.2f}" for n, p in zip(shown, shown_probs, strict=True)]
        assert objects["Points3D:labels"] == labels
        assert objects["Points3D:colors"] == [_rgba(c) for c in rec.belief_colors(shown_probs)]
        ee = steps[rec.END_EFFECTOR][t]["Points3D:positions"]
        np.testing.assert_allclose(ee, [line["ee_position"]], rtol=1e-6)
        start = path[-1]
        path.append(line["ee_position"])
        strip = steps[rec.EE_PATH][t]["LineStrips3D:strips"]
        np.testing.assert_allclose(strip, [path], rtol=1e-6, atol=1e-7)
        arrow = steps[rec.COMMAND][t]
        np.testing.assert_allclose(arrow["Arrows3D:origins"], [start], rtol=1e-6)
        np.testing.assert_allclose(arrow["Arrows3D:vectors"], [line["command"]], atol=1e-8)
        bars = steps[rec.BELIEF_BARS][t]["BarChart:values"][0]
        assert bars["buffer"] == pytest.approx(probs, abs=1e-12)
        history = steps[rec.BELIEF_HISTORY][t]["Scalars:scalars"]
        assert history == pytest.approx(probs, abs=1e-12)
        assert steps[rec.ENTROPY][t]["Scalars:scalars"] == pytest.approx([line["entropy_bits"]])
        ce = line["cross_entropy_bits"]
        if ce is None:
            assert t not in steps.get(rec.CROSS_ENTROPY, {})
        else:
            assert steps[rec.CROSS_ENTROPY][t]["Scalars:scalars"] == pytest.approx([ce])
        goal = line["operator_goal"]
        text = f"input {line['operator_input']}" + ("" if goal is None else f" (goal {goal})")
        assert steps[rec.OPERATOR_INPUT][t]["TextLog:text"] == [text]
        velocity = line.get("operator_velocity")
        if velocity is None:
            assert t not in steps.get(rec.OPERATOR_VELOCITY, {})
        else:
            got = steps[rec.OPERATOR_VELOCITY][t]["Scalars:scalars"]
            assert got == pytest.approx(velocity)
        assert steps[rec.ROBOT_ACTION][t]["TextLog:text"] == [f"robot {line['robot_action']}"]
        timing = episode.timings.get(t)
        if line.get("assistance") is False:  # a teleop session with assistance off
            share = 0.0
        elif blend:  # the weight the policy reported for the decision that chose this action
            share = None if previous_t is None else timings[previous_t]["arbitration_weight"]
        else:
            pressed = line["operator_input"] not in ("none", "grasp") or velocity is not None
            share = config.arbitration.weight if pressed else 1.0
        if share is None:
            assert t not in steps[rec.ARBITRATION_WEIGHT]
        else:
            assert steps[rec.ARBITRATION_WEIGHT][t]["Scalars:scalars"] == pytest.approx([share])
        if line["grasp"] is not None:
            phase = line["grasp_phase"] or "decided"
            assert steps[rec.GRASP_PHASE][t]["TextLog:text"] == [f"grasp {line['grasp']}: {phase}"]
        elif line["grasp_ignored"]:
            assert steps[rec.GRASP_PHASE][t]["TextLog:text"][0].startswith("grasp ignored")
        else:
            assert t not in steps.get(rec.GRASP_PHASE, {})
        ms = steps[rec.PLANNING_MS][t]["Scalars:scalars"]
        assert ms == pytest.approx([timings[t]["planning_ms"]])
        document = steps[rec.ROOT_CHILDREN][t]["TextDocument:text"][0]
        assert document == rec.root_children_markdown(actions, timing)
        if timing is not None and timing.visits is not None:
            assert f"({timings[t]['simulations']} simulations)" in document
        previous_t = t
    assert static[rec.BELIEF_HISTORY]["SeriesLines:names"] == names
    goals = static[rec.GOAL_POINTS]["Points3D:positions"]
    hover = config.scene.hover_height
    np.testing.assert_allclose(goals, [[x, y, z + hover] for x, y, z in positions], rtol=1e-6)


def test_demo_recording_reads_back_equal_to_the_run(demo_run: Path, tmp_path: Path) -> None:
    rrd = tmp_path / "demo.rrd"
    assert main(["view", str(demo_run), "--save", str(rrd)]) == 0
    _check_recording(demo_run, rrd)
    lines = (demo_run / "episode.jsonl").read_text().splitlines()
    assert len(lines) > 20  # the scenario: a switch, a grasp
    assert any(json.loads(x)["grasp"] for x in lines)


def test_velocity_steps_and_the_blend_weight_read_back(tmp_path: Path) -> None:
    """Operator velocities (a stick) and the blend policy's reported arbitration weight."""
    config = load(None, ['episode.backend="kinematic"', 'planner.kind="blend"'])
    loop = build(config).loop()
    run_dir = tmp_path / "stick"
    writer = RunWriter(run_dir, config)
    records = []
    for velocity in [(0.05, 0.0, 0.0), (0.0, -0.08, 0.0), (0.0, 0.0, 0.0), (0.02, 0.02, -0.1)]:
        record = loop.step_velocity(velocity, true_goal=2)
        writer.write_step(record)
        records.append(record)
    writer.write_summary(summarize(config, records, "lemon", 0.0, 1.0))
    writer.close()
    assert "arbitration_weight" in (run_dir / "timings.jsonl").read_text()
    rrd = tmp_path / "stick.rrd"
    assert main(["view", str(run_dir), "--save", str(rrd)]) == 0
    _check_recording(run_dir, rrd)
    steps, _ = read_recording(rrd)
    assert len(steps[rec.OPERATOR_VELOCITY]) == 4  # the zero command too, as given


def test_the_camera_video_is_on_the_step_timeline(demo_run: Path, tmp_path: Path) -> None:
    """Frame i of episode.mp4 (one per step, as the demo renders it) shows at the i-th step."""
    import imageio.v2 as imageio

    run_dir = tmp_path / "with-video"
    shutil.copytree(demo_run, run_dir)
    steps_t = [json.loads(x)["t"] for x in (run_dir / "episode.jsonl").read_text().splitlines()]
    writer = imageio.get_writer(run_dir / "episode.mp4", fps=10, codec="libx264", quality=5)
    for i in range(len(steps_t)):
        frame = np.zeros((64, 96, 3), dtype=np.uint8)
        frame[:, : 1 + i % 96] = (200, 30, 30)
        writer.append_data(frame)
    writer.close()
    rrd = tmp_path / "video.rrd"
    assert main(["view", str(run_dir), "--save", str(rrd)]) == 0
    steps, static = read_recording(rrd)
    assert static[rec.CAMERA]["AssetVideo:media_type"] == ["video/mp4"]
    frames = {t: v["VideoFrameReference:timestamp"][0] for t, v in steps[rec.CAMERA].items()}
    assert frames == {t: i * 100_000_000 for i, t in enumerate(steps_t)}  # ns, 10 fps


def test_a_teleop_session_with_assistance_switched_off(tmp_path: Path) -> None:
    """The robot's share is 0 while the person drives alone."""
    from sapomdp.assembly import make_arm
    from sapomdp.config import load
    from sapomdp.teleop.devices import InputFrame
    from sapomdp.teleop.keymap import Action
    from sapomdp.teleop.session import TeleopSession

    config = load(None, ['episode.backend="kinematic"'])
    session_dir = tmp_path / "session"
    session = TeleopSession(config, make_arm(config), session_dir)
    frames = [InputFrame((Action.MOVE_POS_X,))] + [InputFrame()] * 3
    frames += [InputFrame((Action.TOGGLE_ASSISTANCE, Action.MOVE_POS_Y))] + [InputFrame()] * 4
    for frame in frames:
        session.apply(frame)
        session.step()
    session.close()
    rrd = tmp_path / "session.rrd"
    assert main(["view", str(session_dir), "--save", str(rrd)]) == 0
    _check_recording(session_dir, rrd)
    steps, _ = read_recording(rrd)
    shares = [v["Scalars:scalars"][0] for _, v in sorted(steps[rec.ARBITRATION_WEIGHT].items())]
    assert shares[-5:] == [0.0] * 5 and 0.0 not in shares[:4]


def test_goals_that_moved_appeared_and_vanished_read_back(tmp_path: Path) -> None:
    """The scene shows the objects where each step's goal points put them (a pushed bowl, a cup
    that appeared, the lemon gone); the bars keep the configured objects."""
    config = load(None, ['planner.kind="hindsight"'])
    arm = integrating_arm(config.scene.ee_start, config.model.dt)
    loop = build(config, arm=arm).loop()
    run_dir = tmp_path / "moving"
    writer = RunWriter(run_dir, config)
    records = []
    bowl = (PAPER["bowl"][0], PAPER["bowl"][1] - 0.1, PAPER["bowl"][2])
    for objects in (
        PAPER,
        {**PAPER, "bowl": bowl},
        {**PAPER, "bowl": bowl, "cup": (0.55, 0.0, 0.83)},
        {"bowl": bowl, "spoon": PAPER["spoon"], "cup": (0.55, 0.0, 0.83)},
    ):
        arm.on_objects(objects)
        record = loop.step(1, true_goal=0)
        writer.write_step(record)
        records.append(record)
    writer.write_summary(summarize(config, records, "bowl", 0.0, 1.0))
    writer.close()
    assert [r.goal_points is None for r in records] == [True, False, False, False]
    rrd = tmp_path / "moving.rrd"
    assert main(["view", str(run_dir), "--save", str(rrd)]) == 0
    _check_recording(run_dir, rrd)
