"""Screenshots of a web page in headless Debian chromium, driven over the DevTools protocol on
a pipe (``--remote-debugging-pipe``: file descriptors 3 and 4, NUL-separated JSON), so no
WebSocket client is needed. WebGL runs on SwiftShader (software), as on a machine without a
GPU. (Compositing the page in software, ``--disable-gpu-compositing``, costs SwiftShader less
but leaves the camera panel's video undecoded: docs/explorer.md, Costs.)"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from types import TracebackType
from typing import Any

#: Chromium's options for a headless machine without a GPU: WebGL on SwiftShader.
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--remote-debugging-pipe",
)


def chromium_path() -> str | None:
    return shutil.which("chromium")


def _process_type(pid: int) -> str:
    """A chromium process's ``--type`` (``browser`` for the one without)."""
    try:
        words = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").split()
    except OSError:
        return "ended"
    types = [w.decode().split("=", 1)[1] for w in words if w.startswith(b"--type=")]
    return types[0] if types else "browser"


class HeadlessChromium:
    """One headless chromium with a fresh profile; :meth:`open` a page, :meth:`screenshot`
    it. Closed (and its profile removed) on exit."""

    def __init__(
        self,
        width: int = 1600,
        height: int = 900,
        flags: tuple[str, ...] = CHROMIUM_FLAGS,
        profile: Path | None = None,
    ) -> None:
        exe = chromium_path()
        if exe is None:
            raise RuntimeError("chromium is not installed (scripts/install-system-deps.sh)")
        #: a profile given is kept (a second browser on it opens with its caches warm)
        self._keep_profile = profile is not None
        self._profile = str(profile) if profile else tempfile.mkdtemp(prefix="sapomdp-chromium-")
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()

        def wire_pipes() -> None:  # in the child: its fds 3 and 4 are the protocol's pipes
            read_end, write_end = os.dup(to_chrome_r), os.dup(from_chrome_w)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        self._process = subprocess.Popen(
            [exe, *flags, f"--user-data-dir={self._profile}",
             f"--window-size={width},{height}"],
            preexec_fn=wire_pipes, close_fds=False,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._buffer = b""
        self._next_id = 0
        self._session: str | None = None
        self.size = (width, height)

    def _call(self, method: str, params: dict[str, Any] | None = None) -> dict[str, Any]:
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if self._session is not None and not method.startswith(("Target.", "Browser.")):
            message["sessionId"] = self._session
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        while True:
            while b"\0" not in self._buffer:
                chunk = os.read(self._from_chrome, 1 << 16)
                if not chunk:
                    raise RuntimeError("chromium closed the DevTools pipe")
                self._buffer += chunk
            raw, self._buffer = self._buffer.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return dict(reply["result"])

    def open(self, url: str) -> None:
        target = self._call("Target.createTarget", {"url": url})["targetId"]
        attached = self._call("Target.attachToTarget", {"targetId": target, "flatten": True})
        self._session = attached["sessionId"]
        width, height = self.size
        self._call(
            "Emulation.setDeviceMetricsOverride",
            {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
        )

    def cpu_seconds(self) -> float:
        """CPU time (user + system, s) used so far by chromium and every process it started
        (renderer, GPU process, utilities), from ``/proc``."""
        return sum(self.cpu_by_process().values())

    def cpu_by_process(self) -> dict[str, float]:
        """CPU time (user + system, s) used so far by chromium's processes, summed by the
        process type (``browser``, ``renderer``, ``gpu-process``, ``utility``, ``zygote``),
        from ``/proc``. (Chromium rewrites its children's command lines with spaces for
        NULs; the type is the ``--type=`` argument.)"""
        parents: dict[int, int] = {}
        ticks: dict[int, int] = {}
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:  # the process ended meanwhile
                continue
            fields = stat[stat.rindex(")") + 2 :].split()
            parents[int(entry)] = int(fields[1])
            ticks[int(entry)] = int(fields[11]) + int(fields[12])
        by_type: dict[str, float] = {}
        todo = [self._process.pid]
        while todo:
            pid = todo.pop()
            kind = _process_type(pid)
            by_type[kind] = by_type.get(kind, 0.0) + ticks.get(pid, 0) / os.sysconf("SC_CLK_TCK")
            todo += [child for child, parent in parents.items() if parent == pid]
        return by_type

    def screenshot(self, path: Path) -> Path:
        data = self._call("Page.captureScreenshot", {"format": "png"})["data"]
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        try:
            self._call("Browser.close")
            self._process.wait(timeout=20)
        except (RuntimeError, OSError, subprocess.TimeoutExpired):
            self._process.kill()
            self._process.wait(timeout=20)
        finally:
            os.close(self._to_chrome)
            os.close(self._from_chrome)
            if not self._keep_profile:
                shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> HeadlessChromium:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
