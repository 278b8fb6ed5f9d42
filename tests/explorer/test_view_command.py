"""``sapomdp view``: what it opens (runs, teleop sessions, studies episode by episode) and
its bad input (one line, status 2)."""

from __future__ import annotations

import json
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from sapomdp.cli import main
from sapomdp.explorer import recording as rec
from sapomdp.explorer.episodes import find_episodes
from sapomdp.explorer.readback import read_recording


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err, err
    assert len(err.splitlines()) == 1, err


def test_not_a_run_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _one_line_error(capsys, ["view", str(tmp_path)], "is not a run directory")
    _one_line_error(capsys, ["view", str(tmp_path / "nowhere")], "does not exist")
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    _one_line_error(capsys, ["view", str(text)], "is not a run directory")


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("{not json", "episode.jsonl:3: not JSON"),
        ('{"t": 3}', "episode.jsonl:3: step has no"),
        ('{"t": 3, "ee_position": [0, 0]}', "episode.jsonl:3"),
        ("[1, 2]", "episode.jsonl:3: expected a JSON object"),
    ],
)
def test_malformed_episode(
    demo_run: Path, tmp_path: Path, line: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    broken = tmp_path / "broken"
    shutil.copytree(demo_run, broken)
    lines = (broken / "episode.jsonl").read_text().splitlines()
    lines[2] = line
    (broken / "episode.jsonl").write_text("\n".join(lines) + "\n")
    _one_line_error(capsys, ["view", str(broken), "--save", str(tmp_path / "x.rrd")], message)


def test_unwritable_save_paths(
    demo_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    target = blocker / "run.rrd"
    _one_line_error(capsys, ["view", str(demo_run), "--save", str(target)], "is not a directory")
    _one_line_error(capsys, ["view", str(demo_run), "--save", str(tmp_path)], "is a directory")


def test_options_out_of_range(demo_run: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _one_line_error(capsys, ["view", str(demo_run), "--episode", "2"], "is not one of 1..1")
    _one_line_error(capsys, ["view", str(demo_run), "--port", "70000"], "must be in 0..65535")
    _one_line_error(capsys, ["view", str(demo_run), "--serve-seconds", "0"], "must be > 0")


def test_a_missing_viewer_names_the_extra(demo_run: Path) -> None:
    """Without rerun-sdk importable, one line says which extra to install."""
    block = (
        "import sys, importlib.abc\n"
        "class Block(importlib.abc.MetaPathFinder):\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] in ('rerun', 'rerun_bindings'):\n"
        "            raise ModuleNotFoundError(name)\n"
        "sys.meta_path.insert(0, Block())\n"
        "from sapomdp.cli import main\n"
        "sys.exit(main(sys.argv[1:]))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", block, "view", str(demo_run)],
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert done.returncode == 2
    assert done.stderr.strip() == (
        "sapomdp view: error: the run explorer needs rerun-sdk: pip install 'sapomdp[view]'"
    )


def _study(demo_run: Path, root: Path) -> Path:
    """A study-like tree: two trials of one participant, an interrupted one left aside."""
    for name in ("p01/assisted", "p01/direct", "p01/direct.partial"):
        shutil.copytree(demo_run, root / "participants" / name)
    return root


def test_a_study_opens_episode_by_episode(
    demo_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = _study(demo_run, tmp_path / "study")
    assert main(["view", str(study), "--list"]) == 0
    listed = capsys.readouterr().out.splitlines()
    assert [line.split()[:2] for line in listed] == [
        ["1", "participants/p01/assisted"],
        ["2", "participants/p01/direct"],
    ]
    out = tmp_path / "recordings"
    assert main(["view", str(study), "--save", str(out)]) == 0
    files = sorted(out.glob("*.rrd"))
    assert [f.name for f in files] == [
        "participants_p01_assisted.rrd",
        "participants_p01_direct.rrd",
    ]
    n_steps = len((demo_run / "episode.jsonl").read_text().splitlines())
    for f in files:
        steps, _ = read_recording(f)
        assert len(steps[rec.END_EFFECTOR]) == n_steps
    one = tmp_path / "second.rrd"
    assert main(["view", str(study), "--episode", "2", "--save", str(one)]) == 0
    assert len(read_recording(one)[0][rec.BELIEF_BARS]) == n_steps
    # a saved recording only reopens
    _one_line_error(capsys, ["view", str(one), "--save", str(tmp_path / "y.rrd")], "only reopens")


def test_a_teleop_session_is_split_into_its_episodes(demo_run: Path, tmp_path: Path) -> None:
    session = tmp_path / "session"
    shutil.copytree(demo_run, session)
    lines = [json.loads(x) for x in (session / "episode.jsonl").read_text().splitlines()]
    half = len(lines) // 2
    tagged = [{"episode": 1 if i < half else 2, "assistance": True, **line}
              for i, line in enumerate(lines)]  # fmt: skip
    (session / "episode.jsonl").write_text("".join(json.dumps(x) + "\n" for x in tagged))
    episodes = find_episodes(session)
    assert [e.label for e in episodes] == ["session episode 1", "session episode 2"]
    assert [len(e.records) for e in episodes] == [half, len(lines) - half]


def test_a_broken_recording_and_a_taken_port(
    demo_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    broken = tmp_path / "broken.rrd"
    broken.write_text("not a recording")
    _one_line_error(capsys, ["view", str(broken)], "not a readable Rerun recording")
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "notes.txt").write_text("")
    _one_line_error(capsys, ["view", str(empty)], "is not a run directory")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as taken:
        taken.bind(("0.0.0.0", 0))
        taken.listen()
        port = taken.getsockname()[1]
        done = subprocess.run(
            [sys.executable, "-c", "import sys; from sapomdp.cli import main; "
             "sys.exit(main(sys.argv[1:]))", "view", str(demo_run), "--port", str(port)],
            capture_output=True, text=True, timeout=300, check=False,
        )  # fmt: skip
    assert done.returncode == 2
    assert done.stderr.strip().startswith(f"sapomdp view: error: --port {port}: cannot serve")
    assert len(done.stderr.strip().splitlines()) == 1


def test_the_web_viewer_page_is_served_with_its_debug_console_quiet() -> None:
    """``sapomdp view`` serves Rerun's web viewer with one line put first in the page (the
    browser drops the viewer's debug-level console lines); the WebAssembly is served as it
    is, as ``application/wasm``; a missing file is a 404."""
    import urllib.error
    import urllib.request

    from sapomdp.explorer.viewer import QUIET_CONSOLE, free_port, serve_web_viewer

    port = free_port()
    serve_web_viewer(port)
    base = f"http://127.0.0.1:{port}"
    with urllib.request.urlopen(f"{base}/?url=x", timeout=60) as response:
        page = response.read()
        assert response.headers["Content-Type"].startswith("text/html")
    head = page.index(b"<head>") + len(b"<head>")
    assert page[head : head + len(QUIET_CONSOLE)] == QUIET_CONSOLE
    assert page.count(QUIET_CONSOLE) == 1
    assert b"re_viewer_bg.wasm" in page  # Rerun's page, not ours
    for _ in range(2):  # the second from memory
        with urllib.request.urlopen(f"{base}/re_viewer_bg.wasm", timeout=120) as response:
            assert response.headers["Content-Type"] == "application/wasm"
            wasm = response.read()
        assert wasm[:4] == b"\0asm"
        assert int(response.headers["Content-Length"]) == len(wasm)
    with pytest.raises(urllib.error.HTTPError) as missing:
        urllib.request.urlopen(f"{base}/no-such-file", timeout=60)
    assert missing.value.code == 404
