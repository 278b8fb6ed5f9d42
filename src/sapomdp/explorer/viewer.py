"""Serve explorer recordings to Rerun's web viewer (shipped inside the rerun-sdk wheel and
served from this machine: no network, so a headless machine can serve it), save them to
``.rrd`` files, and reopen saved ones.

One gRPC server buffers every recording; the web viewer (an HTTP server on ``web_port``)
connects to it, so each episode appears as its own recording in the viewer's source list.

The web viewer's files come from Rerun's own server (``rr.serve_web_viewer``, on a port of
its own) through :class:`_ViewerPage`, which serves them on ``web_port`` unchanged but for
one line in the page: Rerun's viewer logs at debug level to the browser's console (its shader
compiler alone writes thousands of lines while the page opens), and the line makes
``console.debug`` a no-op (docs/explorer.md, Costs).
"""

from __future__ import annotations

import functools
import re
import socket
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Sequence
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any, ClassVar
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


#: Put first in the web viewer's page: the browser drops the viewer's debug-level console
#: lines (warnings, errors and info still show).
QUIET_CONSOLE = b"<script>console.debug = function () {};</script>"


class _ViewerPage(BaseHTTPRequestHandler):
    """Relays Rerun's web viewer server (``upstream``): the page with :data:`QUIET_CONSOLE`
    put first in its ``<head>``, every other file as it is (kept in memory after the first
    request: the 48 MB WebAssembly is read from Rerun's server once)."""

    upstream: ClassVar[str] = ""
    files: ClassVar[dict[str, tuple[bytes, str]]] = {}
    protocol_version = "HTTP/1.1"

    def do_GET(self) -> None:
        path = self.path.split("?", 1)[0]
        page = path in ("/", "/index.html")
        try:
            body, kind = self.files.get(path) or self._fetch(self.path, keep=not page)
        except urllib.error.HTTPError as exc:
            self.send_error(exc.code)
            return
        if page:
            body = body.replace(b"<head>", b"<head>" + QUIET_CONSOLE, 1)
        self.send_response(200)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def _fetch(self, path: str, keep: bool) -> tuple[bytes, str]:
        with urllib.request.urlopen(f"{self.upstream}{path}", timeout=60) as response:
            got = (response.read(), response.headers.get("Content-Type", "text/plain"))
        if keep:
            self.files[path.split("?", 1)[0]] = got
        return got

    def log_message(self, format: str, *args: Any) -> None:
        """Quiet: the viewer's requests are not the user's business."""


def serve_web_viewer(web_port: int, connect_to: str | None = None) -> None:
    """Serve Rerun's web viewer on ``web_port`` (all interfaces, as Rerun's own server), its
    page with the debug console quietened; ``connect_to``: the gRPC address it opens.

    Raises:
        UserError: the port is taken.
    """
    inner = free_port()
    try:
        rr.serve_web_viewer(web_port=inner, open_browser=False, connect_to=connect_to)
        handler = type(
            "_Page", (_ViewerPage,), {"upstream": f"http://127.0.0.1:{inner}", "files": {}}
        )
        server = ThreadingHTTPServer(("0.0.0.0", web_port), handler)
    except (RuntimeError, OSError) as exc:
        raise UserError(f"--port {web_port}: cannot serve the web viewer ({exc})") from None
    threading.Thread(target=server.serve_forever, daemon=True).start()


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
    serve_web_viewer(port, url)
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
    serve_web_viewer(port)
    query = "&".join(f"url={quote(f'{files_url}/{f.name}', safe='')}" for f in files)
    return Served(files_url, f"http://127.0.0.1:{port}/?{query}", ())


def wait(seconds: float | None) -> None:
    """Keep serving for ``seconds`` (``None``: until interrupted)."""
    if seconds is None:
        while True:
            time.sleep(3600)
    time.sleep(seconds)
