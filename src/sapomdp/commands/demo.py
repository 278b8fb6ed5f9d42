"""``sapomdp demo``: the paper's scenario end to end, recorded to a run directory."""

from __future__ import annotations

import argparse
import datetime as dt
import json
import signal
import sys
from pathlib import Path
from typing import TYPE_CHECKING, cast

from sapomdp.assembly import make_arm, run_config
from sapomdp.autonomy.arm import RenderableArm
from sapomdp.autonomy.config import ArmKind, SAConfig
from sapomdp.autonomy.episode import EpisodeInterrupted, EpisodeResult, StepObserver
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.commands._config_args import add_config_arguments, config_from_args
from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.commands.view import (
    add_live_arguments,
    check_live_arguments,
    keep_serving,
    open_live,
)
from sapomdp.reports.episode_figures import write_episode_figures

if TYPE_CHECKING:
    from sapomdp.robot.video import EpisodeVideoWriter

NAME = "demo"
HELP = "Run the paper's shared-autonomy scenario (bowl by default, operator steers to the lemon)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    parser.add_argument("--out", type=Path, default=None, help="run directory (runs/<time>)")
    parser.add_argument("--backend", help="arm backend (episode.backend)")
    parser.add_argument("--operator", help="simulated operator (operator.kind)")
    parser.add_argument("--planner", help="assistance planner (planner.kind)")
    parser.add_argument("--seed", type=int, help="episode seed (episode.seed)")
    parser.add_argument("--quiet", action="store_true", help="no per-step progress")
    parser.add_argument(
        "--no-video", action="store_true", help="do not render episode.mp4 (robosuite backend)"
    )
    add_live_arguments(parser)


def _overrides(args: argparse.Namespace) -> list[str]:
    shortcuts = {
        "episode.backend": args.backend,
        "operator.kind": args.operator,
        "planner.kind": args.planner,
        "episode.seed": args.seed,
    }
    extra = [f"{k}={json.dumps(v)}" for k, v in shortcuts.items() if v is not None]
    return extra


class _ProgressLine:
    """The per-step progress line on stderr, redrawn in place with ``\\r``."""

    def __init__(self) -> None:
        self.drawn = False

    def __call__(self, record: StepRecord) -> None:
        belief = "  ".join(f"{k} {v:.2f}" for k, v in record.belief.items())
        print(
            f"\rstep {record.t:4d}  input {record.operator_input:>4}  robot "
            f"{record.robot_action:>4}  {belief}  H {record.entropy_bits:.2f} bits",
            end="",
            file=sys.stderr,
            flush=True,
        )
        self.drawn = True

    def end(self) -> None:
        """End the line, so that what follows starts on its own."""
        if self.drawn:
            print(file=sys.stderr, flush=True)
            self.drawn = False


def _open_video(config: SAConfig, out_dir: Path) -> EpisodeVideoWriter | None:
    """A video writer for the rendering backend, or ``None`` with one line saying why not.

    Opened before the arm: the OpenGL backend must be chosen before MuJoCo is imported.
    """
    if config.episode.backend is not ArmKind.ROBOSUITE:
        return None
    from sapomdp.robot.video import open_episode_video

    writer, message = open_episode_video(out_dir, 1.0 / config.model.dt)
    if writer is None:
        print(f"sapomdp demo: {message}", file=sys.stderr)
    return writer


def run(args: argparse.Namespace) -> int:
    out_dir = args.out or Path("runs") / dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    require_writable("--out", out_dir, OutputKind.DIRECTORY)
    config = config_from_args(args, _overrides(args))
    check_live_arguments(args)
    print(
        f"sapomdp demo: {config.operator.kind.value} operator, {config.planner.kind.value} "
        f"planner, {config.episode.backend.value} arm, {config.belief.likelihood.value} "
        f"likelihood, seed {config.episode.seed} -> {out_dir}",
        file=sys.stderr,
    )
    live = open_live(args, config, f"demo {out_dir.name}", NAME)
    out_dir.mkdir(parents=True, exist_ok=True)
    progress = _ProgressLine()
    # SIGTERM stops the run as Ctrl-C does: between two steps, with summary.json written.
    previous_sigterm = signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        result, interrupted = _run_episode(args, config, out_dir, progress, live)
    finally:  # a KeyboardInterrupt before the first step propagates: nothing recorded
        signal.signal(signal.SIGTERM, previous_sigterm)
        progress.end()
    s = result.summary
    if result.records:
        write_episode_figures(result.records, out_dir, s.true_goal)
    if interrupted:
        print(f"interrupted: true  (after {s.steps} steps; summary.json says so)")
    belief = ", ".join(f"{k} {v:.3f}" for k, v in s.final_belief.items())
    print(f"success: {str(s.success).lower()}")
    lift = "" if s.lift_height_m is None else f", lifted {100 * s.lift_height_m:.1f} cm"
    print(f"grasped: {json.dumps(s.grasped)}  (true goal: {s.true_goal}{lift})")
    print(f"steps: {s.steps} ({s.time_s:.1f} s simulated), operator inputs: {s.user_inputs}")
    print(f"final belief: {belief}")
    ce = "n/a" if s.mean_cross_entropy_bits is None else f"{s.mean_cross_entropy_bits:.3f}"
    print(f"mean entropy: {s.mean_entropy_bits:.3f} bits, mean cross-entropy: {ce} bits")
    print(f"planning: {s.planning_ms_mean:.1f} ms mean, {s.planning_ms_max:.1f} ms max")
    video = " and episode.mp4" if (out_dir / "episode.mp4").exists() else ""
    figures = ", figures" if result.records else ""
    print(f"wrote {out_dir}/episode.jsonl, summary.json{figures}{video}", flush=True)
    if interrupted:
        raise KeyboardInterrupt  # the CLI says "sapomdp demo: interrupted", exit 130
    if live is not None:
        keep_serving(args, NAME)
    return 0


def _run_episode(
    args: argparse.Namespace,
    config: SAConfig,
    out_dir: Path,
    progress: _ProgressLine,
    live: StepObserver | None,
) -> tuple[EpisodeResult, bool]:
    """Run and record the episode; the result and whether Ctrl-C / SIGTERM stopped it (its
    run directory complete for the steps done)."""
    writer = None if args.no_video else _open_video(config, out_dir)
    arm = make_arm(config)
    try:
        observers: list[StepObserver] = [] if live is None else [live]
        if writer is not None:
            from sapomdp.robot.video import VideoObserver

            observers.append(VideoObserver(cast(RenderableArm, arm), writer))
        return (
            run_config(
                config,
                out_dir,
                arm=arm,
                observers=observers,
                on_progress=None if args.quiet else progress,
            ),
            False,
        )
    except EpisodeInterrupted as stop:
        return stop.result, True
    finally:
        arm.close()
