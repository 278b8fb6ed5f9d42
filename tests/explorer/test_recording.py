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
    every = rec.episode_names(config, (line["belief"] for line in lines))  # bars and series
    positions = [list(o.position) for o in config.scene.objects]
    actions = SharedAutonomyPOMDP.from_config(config).action_names()
    blend = config.planner.kind is PlannerKind.BLEND
    assert {int(line["t"]) for line in lines} == set(steps[rec.END_EFFECTOR])
    path = [list(config.scene.ee_start)]
    previous_t = None
    for line in lines:
        t = line["t"]
        probs = [line["belief"].get(n, 0.0) for n in every]  # a vanished object: 0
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
        record = next(r for r in episode.records if r.t == t)
        assert document == rec.root_children_markdown(actions, timing, record)
        if line["grasp"] is not None:
            assert document.startswith(f"No decision after step {t}: the grasp of")
        elif "visits" in timings[t]:
            assert f"({timings[t]['simulations']} simulations)" in document
        previous_t = t
    assert static[rec.BELIEF_HISTORY]["SeriesLines:names"] == every
    # the goal points in force at every step (logged at the first step and where they change):
    # the step's recorded ones, else the configured ones
    hover = config.scene.hover_height
    configured = [[x, y, z + hover] for x, y, z in positions]
    logged = sorted(steps[rec.GOAL_POINTS])
    assert logged[0] == int(lines[0]["t"])
    for line in lines:
        latest = max(t for t in logged if t <= line["t"])
        goals = steps[rec.GOAL_POINTS][latest]["Points3D:positions"]
        expected = list(line["goal_points"].values()) if "goal_points" in line else configured
        np.testing.assert_allclose(goals, expected, rtol=1e-6)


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


def test_recorded_goal_points_are_drawn_per_step(demo_run: Path, tmp_path: Path) -> None:
    """Steps that record ``goal_points`` (objects moved, appeared, vanished: the record format
    of moving goals) show them from that step on; each object is drawn its configured height
    (a new one ``hover_height``) below its goal point; bars and series cover every object of
    the episode, 0 for one not in the goal set."""
    run_dir = tmp_path / "moved"
    shutil.copytree(demo_run, run_dir)
    config = load(None, ['episode.backend="kinematic"'])
    hover = config.scene.hover_height
    bowl, spoon, _ = ([x, y, z + hover] for x, y, z in (o.position for o in config.scene.objects))
    moved = {"bowl": bowl, "spoon": [spoon[0] + 0.1, spoon[1], spoon[2]], "cup": [0.5, 0.0, 0.9]}
    lines = [json.loads(x) for x in (run_dir / "episode.jsonl").read_text().splitlines()]
    for line in lines[10:]:
        b = line["belief"]
        line["belief"] = {"bowl": b["bowl"], "spoon": b["spoon"], "cup": b["lemon"]}
        line["goal_points"] = moved
    (run_dir / "episode.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    rrd = tmp_path / "moved.rrd"
    assert main(["view", str(run_dir), "--save", str(rrd)]) == 0
    steps, static = read_recording(rrd)
    first, at = int(lines[0]["t"]), int(lines[10]["t"])
    assert sorted(steps[rec.GOAL_POINTS]) == [first, at]  # logged where they changed
    goals = steps[rec.GOAL_POINTS][at]["Points3D:positions"]
    np.testing.assert_allclose(goals, list(moved.values()), rtol=1e-6)
    assert static[rec.BELIEF_HISTORY]["SeriesLines:names"] == ["bowl", "spoon", "lemon", "cup"]
    for line in lines[10:]:
        t, b = int(line["t"]), line["belief"]
        objects = steps[rec.OBJECTS][t]
        below = [[x, y, z - hover] for x, y, z in moved.values()]
        np.testing.assert_allclose(objects["Points3D:positions"], below, rtol=1e-6)
        assert objects["Points3D:labels"] == [f"{n} {p:.2f}" for n, p in b.items()]
        expected = [b["bowl"], b["spoon"], 0.0, b["cup"]]
        history = steps[rec.BELIEF_HISTORY][t]["Scalars:scalars"]
        assert history == pytest.approx(expected, abs=1e-12)
        bars = steps[rec.BELIEF_BARS][t]["BarChart:values"][0]["buffer"]
        assert bars == pytest.approx(expected, abs=1e-12)
    bad = tmp_path / "bad"
    shutil.copytree(run_dir, bad)
    lines[3]["goal_points"] = {"bowl": [0.1, "x", 0.2]}
    (bad / "episode.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    assert main(["view", str(bad), "--save", str(tmp_path / "bad.rrd")]) == 2


def test_every_episode_of_a_session_shows_its_root_children(tmp_path: Path) -> None:
    """A teleop session's timings restart at t = 1 after a reset; each episode's steps still
    show their own decision's root (paired with episode.jsonl line by line)."""
    from sapomdp.assembly import make_arm
    from sapomdp.teleop.devices import InputFrame
    from sapomdp.teleop.keymap import Action
    from sapomdp.teleop.session import TeleopSession

    config = load(None, ['episode.backend="kinematic"'])
    session_dir = tmp_path / "session"
    session = TeleopSession(config, make_arm(config), session_dir)
    frames = [InputFrame((Action.MOVE_POS_Y,))] + [InputFrame()] * 2
    frames += [InputFrame((Action.RESET,))] + [InputFrame((Action.MOVE_NEG_X,))] * 3
    for frame in frames:
        session.apply(frame)
        session.step()
    session.close()
    lines = [json.loads(x) for x in (session_dir / "episode.jsonl").read_text().splitlines()]
    timings = [json.loads(x) for x in (session_dir / "timings.jsonl").read_text().splitlines()]
    assert {line["episode"] for line in lines} == {1, 2}
    saved = tmp_path / "saved"
    assert main(["view", str(session_dir), "--save", str(saved)]) == 0
    files = sorted(saved.glob("*.rrd"))
    assert len(files) == 2
    for number, rrd in enumerate(files, start=1):
        steps, _ = read_recording(rrd)
        mine = [(line, tm) for line, tm in zip(lines, timings, strict=True)
                if line["episode"] == number]  # fmt: skip
        assert sorted(steps[rec.ROOT_CHILDREN]) == [line["t"] for line, _ in mine]
        for line, timing in mine:
            document = steps[rec.ROOT_CHILDREN][line["t"]]["TextDocument:text"][0]
            assert f"({timing['simulations']} simulations)" in document
            ms = steps[rec.PLANNING_MS][line["t"]]["Scalars:scalars"]
            assert ms == pytest.approx([timing["planning_ms"]])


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


def test_a_live_recorder_sends_every_five_steps_at_most_every_half_second(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Batches by steps and by wall time (an injected clock, in ms): a loop at real time sends
    every 5 steps, one 5x faster every 0.5 s; every step still arrives (read back)."""
    config = load(None, ['planner.kind="hindsight"'])
    loop = build(config, arm=integrating_arm(config.scene.ee_start, config.model.dt)).loop()
    sent: list[int] = []
    send = rec._send

    def counted(stream: object, rows: list[rec._Row], path: object) -> None:
        sent.append(len(rows))
        send(stream, rows, path)  # type: ignore[arg-type]

    monkeypatch.setattr(rec, "_send", counted)
    now_ms = [0]
    stream = rec.new_stream("live")
    saved = tmp_path / "live.rrd"
    stream.save(saved)
    recorder = rec.EpisodeRecorder(stream, config, None, clock=lambda: now_ms[0] / 1000)
    records = []
    for step_ms in [100] * 12 + [20] * 30:  # real time, then 5x real time
        records.append(loop.step(1, true_goal=0))
        now_ms[0] += step_ms
        recorder.log_step(records[-1], None)
    recorder.finish()
    stream.disconnect()
    # at 0.5 s and 1.0 s (5 steps each); at 1.5 s (2 + 15 steps); the last 15 at the finish
    assert sent == [5, 5, 17, 15]
    steps, _ = read_recording(saved)
    assert sorted(steps[rec.BELIEF_BARS]) == [r.t for r in records]
