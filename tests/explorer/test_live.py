"""``--live``: a demo streams its steps to the web viewer as it runs; teleop resets start a
new recording; bad ``--live-*`` options are one line and status 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from sapomdp.assembly import build, run_config
from sapomdp.cli import main
from sapomdp.config import load
from sapomdp.explorer import recording as rec
from sapomdp.explorer.live import LiveExplorer, log_live_step
from sapomdp.explorer.readback import read_layout_names, read_recording
from sapomdp.explorer.viewer import free_port
from tests.autonomy.goals_setup import PAPER, integrating_arm
from tests.explorer.test_web_viewer import CLI, _check_explorer_page, _look


@pytest.mark.slow
def test_a_live_demo_shows_in_the_web_viewer(tmp_path: Path) -> None:
    process = subprocess.Popen(
        [sys.executable, "-c", CLI, "demo", "--backend", "kinematic", "--quiet", "--live",
         "--live-port", str(free_port()), "--live-seconds", "600", "--out", str(tmp_path / "run")],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert process.stderr is not None
        lines = [process.stderr.readline() for _ in range(2)]
        url_line = next((x for x in lines if "run explorer at" in x), "")
        assert "http://" in url_line, lines
        url = url_line.split(" at ", 1)[1].split()[0]
        while "keeps serving" not in (line := process.stderr.readline()):
            assert line, "the demo ended without serving"
        pixels, text = _look(url, tmp_path / "live.png")
    finally:
        process.kill()
        process.wait(timeout=30)
    _check_explorer_page(pixels, text)
    assert (tmp_path / "run" / "episode.jsonl").exists()  # recorded as without --live


def test_each_reset_starts_a_recording(tmp_path: Path) -> None:
    config = load(None, ['episode.backend="kinematic"', "episode.max_steps=4"])
    live = LiveExplorer(config, "test", 0)
    run_config(config, tmp_path / "a", observers=[live])
    run_config(config, tmp_path / "b", observers=[live])  # t starts again at 1
    assert live.episodes == 2


def test_live_bars_and_history_follow_the_goal_set(tmp_path: Path) -> None:
    """Live, the bars and the history grow a column for an object that appears mid-run (0
    once it vanishes), the series are named after every object, and the layout is sent again
    with the bar chart's title naming the new bar — read back from the recording."""
    config = load(None, ['planner.kind="hindsight"'])
    arm = integrating_arm(config.scene.ee_start, config.model.dt)
    loop = build(config, arm=arm).loop()
    stream = rec.new_stream("live")
    saved = tmp_path / "live.rrd"
    stream.save(saved, default_blueprint=rec.blueprint(False, config.object_names))
    recorder = rec.EpisodeRecorder(stream, config, None)  # as LiveExplorer makes it
    cup = (0.55, 0.0, 0.83)
    worlds = [PAPER] * 3 + [{**PAPER, "cup": cup}] * 4 + [{"bowl": PAPER["bowl"], "cup": cup}] * 4
    records = []
    for objects in worlds:  # the cup appears at step 4, mid-batch; the spoon and lemon vanish
        arm.on_objects(objects)
        record = loop.step(1, true_goal=0)
        log_live_step(recorder, record, loop)
        records.append(record)
    recorder.finish()
    stream.disconnect()
    assert [list(r.belief) for r in records] == [["bowl", "spoon", "lemon"]] * 3 + [
        ["bowl", "spoon", "lemon", "cup"]
    ] * 4 + [["bowl", "cup"]] * 4
    steps, static = read_recording(saved)
    grown = ["bowl", "spoon", "lemon", "cup"]
    assert sorted(steps[rec.BELIEF_BARS]) == [r.t for r in records]  # no step lost in a flush
    for record in records:
        shown = grown if "cup" in record.belief else grown[:3]
        expected = [record.belief.get(name, 0.0) for name in shown]
        bars = steps[rec.BELIEF_BARS][record.t]["BarChart:values"][0]["buffer"]
        assert bars == pytest.approx(expected, abs=1e-12)
        history = steps[rec.BELIEF_HISTORY][record.t]["Scalars:scalars"]
        assert history == pytest.approx(expected, abs=1e-12)
    assert static[rec.BELIEF_HISTORY]["SeriesLines:names"] == grown
    titles = {name for names in read_layout_names(saved) for name in names if "(0 " in name}
    assert titles == {
        "Belief (0 bowl, 1 spoon, 2 lemon)",
        "Belief (0 bowl, 1 spoon, 2 lemon, 3 cup)",
    }


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--live-seconds", "5"], "--live-seconds goes with --live"),
        (["--live", "--live-port", "99999"], "--live-port 99999 must be in 0..65535"),
        (["--live", "--live-seconds", "-1"], "--live-seconds -1.0 must be > 0"),
    ],
)
def test_bad_live_options(
    args: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["demo", "--backend", "kinematic", "--out", str(tmp_path / "r"), *args]
    assert main(argv) == 2
    assert capsys.readouterr().err == f"sapomdp demo: error: {message}\n"


def test_a_teleop_replay_streams_live(tmp_path: Path) -> None:
    """``sapomdp teleop --input replay FILE --live``: served, recorded as without ``--live``."""
    from sapomdp.assembly import make_arm
    from sapomdp.teleop.devices import InputFrame
    from sapomdp.teleop.keymap import Action
    from sapomdp.teleop.session import TeleopSession

    config = load(None, ['episode.backend="kinematic"', 'planner.kind="hindsight"'])
    recorded = tmp_path / "recorded"
    session = TeleopSession(config, make_arm(config), recorded)
    for frame in [InputFrame((Action.MOVE_POS_Y,))] + [InputFrame()] * 5:
        session.apply(frame)
        session.step()
    session.close()
    replayed = tmp_path / "replayed"
    done = subprocess.run(
        [sys.executable, "-c", CLI, "teleop", "--input", "replay", str(recorded / "inputs.jsonl"),
         "--out", str(replayed), "--live", "--live-port", "0", "--live-seconds", "1"],
        capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "run explorer at http://127.0.0.1:" in done.stderr
    assert "keeps serving" in done.stderr
    episode = (replayed / "episode.jsonl").read_bytes()
    assert episode == (recorded / "episode.jsonl").read_bytes()
