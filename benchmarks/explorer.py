"""The run explorer's costs: what recording adds to a demo, and how fast a run opens.

1. Recording overhead: the default demo (switching operator, POMCP, no video) with and
   without the explorer recording every step (:class:`~sapomdp.explorer.recording.
   EpisodeRecorder` on a stream saved to an ``.rrd`` file), in alternating pairs so that a
   changing machine load hits both: the control steps' wall time (``summary.wall_time_s``),
   the process's CPU time over the episode (every thread: Rerun encodes and writes in its own
   threads; CPU time is far less disturbed by other jobs on a shared machine than wall time),
   and the wall time spent inside the recorder's ``on_step`` calls.
2. Opening a run: ``sapomdp view RUN_DIR`` until it prints the viewer's address (every step
   recorded and sent to the gRPC server), until headless chromium (software WebGL) shows the
   scene and the belief plot (screenshots every 0.5 s, the check of
   ``tests/explorer/test_web_viewer.py``), chromium's CPU seconds by process type, with a
   fresh profile and again with that profile (warm caches), and ``--save`` of the same run.

Run: ``PYTHONPATH=src python benchmarks/explorer.py [--pairs N] [--backend kinematic|robosuite]
[--open RUN_DIR]``; prints Markdown.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sapomdp.assembly import run_config
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.config import SAConfig, load
from sapomdp.explorer.episodes import goal_points_of
from sapomdp.explorer.recording import EpisodeRecorder, new_stream, timing_of

CLI = "import sys; from sapomdp.cli import main; sys.exit(main(sys.argv[1:]))"


class _FileRecorder:
    """The explorer's recorder as a step observer, saving to ``path``: what ``--live`` does
    per step (:class:`~sapomdp.explorer.live.LiveExplorer`), to a file instead of a viewer."""

    def __init__(self, config: SAConfig, path: Path) -> None:
        self.stream = new_stream("bench")
        self.stream.save(path)
        self.recorder = EpisodeRecorder(self.stream, config, None)
        self.in_step_s = 0.0
        self.in_step_cpu_s = 0.0

    def on_step(self, record: StepRecord, loop: object) -> None:
        start, cpu = time.perf_counter(), time.thread_time()
        goals = goal_points_of(record.to_json())
        self.recorder.log_step(record, timing_of(record), None, goals)
        self.in_step_s += time.perf_counter() - start
        self.in_step_cpu_s += time.thread_time() - cpu

    def close(self) -> None:
        self.recorder.finish()
        self.stream.disconnect()


@dataclass(frozen=True)
class Pair:
    """One run without and one with recording: wall s of the control steps, CPU s of the
    episode (all threads), and the wall s and the calling thread's CPU s inside the
    recorder."""

    wall_without: float
    wall_with: float
    cpu_without: float
    cpu_with: float
    in_recorder: float
    in_recorder_cpu: float
    steps: int


def _cpu_run(config: SAConfig, out: Path, observers: list[_FileRecorder]) -> tuple[float, Any]:
    start = time.process_time()
    result = run_config(config, out, observers=observers)
    return time.process_time() - start, result


def recording_overhead(backend: str, pairs: int) -> list[Pair]:
    """One :class:`Pair` per pair of runs."""
    config = load(None, [f'episode.backend="{backend}"'])
    out: list[Pair] = []
    with tempfile.TemporaryDirectory() as tmp:
        run_config(config, Path(tmp) / "warm")  # compile / load the kernels
        for i in range(pairs):
            cpu_plain, plain = _cpu_run(config, Path(tmp) / f"plain{i}", [])
            recorder = _FileRecorder(config, Path(tmp) / f"run{i}.rrd")
            cpu_rec, recorded = _cpu_run(config, Path(tmp) / f"rec{i}", [recorder])
            walls = (plain.summary.wall_time_s, recorded.summary.wall_time_s)
            pair = Pair(
                *walls, cpu_plain, cpu_rec, recorder.in_step_s, recorder.in_step_cpu_s,
                recorded.summary.steps,
            )  # fmt: skip
            out.append(pair)
    return out


@dataclass(frozen=True)
class Opening:
    """One ``sapomdp view RUN_DIR`` opened in headless chromium: seconds from the command's
    start until it printed the address and until the page showed the scene, the belief plot
    and (for a run with a video) the camera frame; chromium's CPU seconds until then, by
    process type (``renderer``: the viewer's WebAssembly; ``gpu-process``: SwiftShader
    drawing its WebGL canvas; ``browser``, ``utility``, ...); ``warm`` for a second open with
    the profile of the first (HTTP cache and GPU shader cache filled)."""

    serve_s: float
    shown_s: float
    cpu_by_process: dict[str, float]
    warm: bool

    @property
    def chromium_cpu_s(self) -> float:
        return sum(self.cpu_by_process.values())


def _until_shown(
    url: str, start: float, png: Path, has_video: bool, profile: Path
) -> tuple[float, dict[str, float]]:
    """Seconds from ``start`` until the page at ``url`` (chromium on ``profile``) shows the
    scene, the plot and the camera (screenshots every 0.5 s), and chromium's CPU seconds by
    then, by process type."""
    from tests.explorer.chromium import HeadlessChromium
    from tests.explorer.test_web_viewer import _camera_pixels, _pixels, _scene_and_plot

    with HeadlessChromium(profile=profile) as browser:
        browser.open(url)
        for _ in range(1200):
            pixels = _pixels(browser.screenshot(png))
            red, blue, plot = _scene_and_plot(pixels)
            camera = _camera_pixels(pixels) > 2000 or not has_video
            if red > 200 and blue > 50 and plot > 300 and camera:
                return time.perf_counter() - start, browser.cpu_by_process()
            time.sleep(0.5)
    raise RuntimeError("the page never showed the scene, the plot and the camera")


def _open_once(run_dir: Path, profile: Path, warm: bool) -> Opening:
    from tests.explorer.test_web_viewer import serving

    start = time.perf_counter()
    with serving(run_dir, "http://") as url:
        served = time.perf_counter() - start
        has_video = (run_dir / "episode.mp4").exists()
        shown, cpu = _until_shown(url, start, profile / "page.png", has_video, profile / "p")
        return Opening(served, shown, cpu, warm)


def open_times(run_dir: Path, repeats: int) -> tuple[list[Opening], list[float]]:
    """Each repeat opens ``run_dir`` in headless chromium with a fresh profile (cold), then
    again with that profile (warm), and times ``--save``."""
    openings, save = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            openings.append(_open_once(run_dir, Path(tmp), warm=False))
            openings.append(_open_once(run_dir, Path(tmp), warm=True))
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            subprocess.run(
                [sys.executable, "-c", CLI, "view", str(run_dir), "--save", f"{tmp}/r.rrd"],
                check=True, capture_output=True,
            )  # fmt: skip
            save.append(time.perf_counter() - start)
    return openings, save


def _print_overhead(backend: str, n_pairs: int) -> None:
    pairs = recording_overhead(backend, n_pairs)
    print(f"\n### Recording overhead, {backend} arm, {n_pairs} pairs\n")
    print(
        "| pair | steps | wall without (s) | wall with (s) | CPU without (s) | CPU with (s) "
        "| CPU ratio | in recorder (s) | in recorder / wall without | recorder CPU / CPU without |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for i, p in enumerate(pairs, start=1):
        print(
            f"| {i} | {p.steps} | {p.wall_without:.3f} | {p.wall_with:.3f} | "
            f"{p.cpu_without:.3f} | {p.cpu_with:.3f} | {p.cpu_with / p.cpu_without:.3f} | "
            f"{p.in_recorder:.3f} | {p.in_recorder / p.wall_without:.3f} | "
            f"{p.in_recorder_cpu / p.cpu_without:.3f} |"
        )
    cpu = [p.cpu_with / p.cpu_without for p in pairs]
    wall = [p.wall_with / p.wall_without for p in pairs]
    share = [p.in_recorder / p.wall_without for p in pairs]
    cpu_share = [p.in_recorder_cpu / p.cpu_without for p in pairs]
    print(
        f"\nmedian CPU ratio {statistics.median(cpu):.3f} (range {min(cpu):.3f}–{max(cpu):.3f});"
        f" median wall ratio {statistics.median(wall):.3f} (range {min(wall):.3f}–"
        f"{max(wall):.3f}); median time in the recorder {statistics.median(share):.1%} of the "
        f"wall time without it; the recorder's own CPU {statistics.median(cpu_share):.1%} "
        f"(range {min(cpu_share):.1%}–{max(cpu_share):.1%}) of the demo's CPU without it"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=5)
    parser.add_argument("--backend", choices=["kinematic", "robosuite"], default="robosuite")
    parser.add_argument("--open", type=Path, default=None, metavar="RUN_DIR")
    parser.add_argument("--no-overhead", action="store_true", help="only --open")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"load average at start: {os.getloadavg()}")
    if not args.no_overhead:
        _print_overhead(args.backend, args.pairs)
    if args.open is not None:
        openings, save = open_times(args.open, args.repeats)
        steps = len((args.open / "episode.jsonl").read_text().splitlines())
        print(f"\n### Opening {args.open} ({steps} steps)\n")
        print(
            "| profile | address printed (s) | page shown (s) | chromium CPU (s) "
            "| GPU process | renderer | browser and others |"
        )
        print("|---|---:|---:|---:|---:|---:|---:|")
        for o in openings:
            gpu = o.cpu_by_process.get("gpu-process", 0.0)
            renderer = o.cpu_by_process.get("renderer", 0.0)
            print(
                f"| {'warm' if o.warm else 'cold'} | {o.serve_s:.2f} | {o.shown_s:.2f} "
                f"| {o.chromium_cpu_s:.1f} | {gpu:.1f} | {renderer:.1f} "
                f"| {o.chromium_cpu_s - gpu - renderer:.1f} |"
            )
        print(f"\n- `sapomdp view --save`: {[round(s, 2) for s in save]} s")
        started = time.perf_counter()
        subprocess.run([sys.executable, "-c", CLI, "--help"], check=True, capture_output=True)
        print(f"- `sapomdp --help` (the CLI's start-up): {time.perf_counter() - started:.2f} s")
    print(f"\nload average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
