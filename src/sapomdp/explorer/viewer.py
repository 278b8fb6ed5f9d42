"""Serve explorer recordings to Rerun's web viewer (shipped inside the rerun-sdk wheel and
served from this machine: no network, so a headless machine can serve it), save them to
``.rrd`` files, and reopen saved ones.

One gRPC server buffers every recording; the web viewer (an HTTP server on ``web_port``)
connects to it, so each episode appears as its own recording in the viewer's source list.
"""

from __future__ import annotations

import functools
import re
import socket
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any
from urllib.parse import quote

import rerun as rr
import rerun.blueprint as rrb
from rerun.chunk import RrdReader

from sapomdp.config import SAConfig
from sapomdp.errors import UserError
from sapomdp.explorer.episodes import Episode
from sapomdp.explorer.recording import (
    blueprint,
    episode_names,
    new_stream,
    record_episode,
)

#: The suffix of Rerun recordings.
RRD_SUFFIX = ".rrd"
#: How much of the recordings the gRPC server keeps for viewers that connect late.
SERVER_MEMORY_LIMIT = "75%"


@dataclass(frozen=True)
class Served:
    """A running viewer: where the recordings are served from (the gRPC server they are
    logged to, or the HTTP server of saved files) and the web viewer's address (open it in a
    browser; it connects there)."""

    source_url: str
    web_url: str
    streams: tuple[rr.RecordingStream, ...]


def free_port() -> int:
    """A TCP port free on this machine now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def serve(streams: Sequence[rr.RecordingStream], layout: rrb.Blueprint, web_port: int) -> Served:
    """Serve ``streams`` (the first hosts the gRPC server, the others send to it) in
    ``layout`` and the web viewer on ``web_port`` (0: a free port).

    Raises:
        UserError: the port is taken.
    """
    first, *others = streams
    port = web_port or free_port()
    url = first.serve_grpc(
        grpc_port=0,
        default_blueprint=layout,
        server_memory_limit=SERVER_MEMORY_LIMIT,
    )
    for stream in others:
        stream.connect_grpc(url)
    try:
        rr.serve_web_viewer(web_port=port, open_browser=False, connect_to=url)
    except RuntimeError as exc:
        raise UserError(f"--port {port}: cannot serve the web viewer ({exc})") from None
    web_url = f"http://127.0.0.1:{port}/?url={quote(url, safe='')}"
    return Served(url, web_url, tuple(streams))


def live_stream(
    label: str, config: SAConfig, has_video: bool, web_port: int
) -> tuple[rr.RecordingStream, Served]:
    """A stream for a run as it happens, served to the web viewer."""
    stream = new_stream(label)
    return stream, serve([stream], blueprint(has_video, config.object_names), web_port)


def serve_episodes(episodes: Sequence[Episode], web_port: int) -> Served:
    """Record every episode into its own stream and serve them all."""
    streams = [new_stream(e.label) for e in episodes]
    has_video = any(e.video is not None for e in episodes)
    served = serve(streams, blueprint(has_video, _names(episodes[0])), web_port)
    for stream, episode in zip(streams, episodes, strict=True):
        record_episode(stream, episode)
    return served


def _names(episode: Episode) -> list[str]:
    """The objects of ``episode``'s bars, in their order (the layout names them)."""
    return episode_names(episode.config, (r.belief for r in episode.records))


def _file_name(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", label).strip("_") + RRD_SUFFIX


def save_episodes(episodes: Sequence[Episode], path: Path) -> list[Path]:
    """Write the recordings without opening anything: one episode to the file ``path``,
    several to ``path/<label>.rrd`` (``path`` a directory, created). Returns the files.

    Raises:
        UserError: the path cannot be written.
    """
    if len(episodes) == 1:
        targets = [path]
    else:
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UserError(f"--save {path}: cannot create the directory ({exc})") from None
        targets = [path / _file_name(e.label) for e in episodes]
    for target, episode in zip(targets, episodes, strict=True):
        _check_writable(target)
        stream = new_stream(episode.label)
        layout = blueprint(episode.video is not None, _names(episode))
        stream.save(target, default_blueprint=layout)
        record_episode(stream, episode)
        stream.disconnect()
    return targets


def _check_writable(target: Path) -> None:
    if target.is_dir():
        raise UserError(f"--save {target} is a directory; give a file (e.g. run{RRD_SUFFIX})")
    try:
        with target.open("ab"):
            pass
    except OSError as exc:
        raise UserError(f"--save {target}: cannot write ({exc.strerror})") from None


def recording_files(path: Path) -> list[Path]:
    """The ``.rrd`` files to reopen: ``path`` itself or every one in the directory."""
    if path.is_file():
        return [path]
    files = sorted(path.glob(f"*{RRD_SUFFIX}"))
    if not files:
        raise UserError(f"{path}: no {RRD_SUFFIX} recordings in it")
    return files


class _RecordingHandler(SimpleHTTPRequestHandler):
    """Serves the files of one directory to the web viewer (another origin: CORS allowed)."""

    def end_headers(self) -> None:
        self.send_header("Access-Control-Allow-Origin", "*")
        super().end_headers()

    def log_message(self, format: str, *args: Any) -> None:
        """Quiet: the viewer's requests are not the user's business."""


def serve_saved(files: Sequence[Path], web_port: int) -> Served:
    """Reopen saved recordings: serve the files over HTTP on this machine and the web viewer
    pointed at them, which loads each with the layout saved in it.

    Raises:
        UserError: a file is not a readable Rerun recording.
    """
    for path in files:
        try:
            RrdReader(path).recordings()
        except (OSError, ValueError, RuntimeError) as exc:  # RuntimeError: Rerun's decoder
            raise UserError(f"{path}: not a readable Rerun recording ({exc})") from None
    folder = files[0].resolve().parent
    if any(f.resolve().parent != folder for f in files):
        raise UserError("the recordings to reopen must be in one directory")
    handler = functools.partial(_RecordingHandler, directory=str(folder))
    server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    files_url = f"http://127.0.0.1:{server.server_address[1]}"
    port = web_port or free_port()
    try:
        rr.serve_web_viewer(web_port=port, open_browser=False)
    except RuntimeError as exc:
        raise UserError(f"--port {port}: cannot serve the web viewer ({exc})") from None
    query = "&".join(f"url={quote(f'{files_url}/{f.name}', safe='')}" for f in files)
    return Served(files_url, f"http://127.0.0.1:{port}/?{query}", ())


def wait(seconds: float | None) -> None:
    """Keep serving for ``seconds`` (``None``: until interrupted)."""
    if seconds is None:
        while True:
            time.sleep(3600)
    time.sleep(seconds)
