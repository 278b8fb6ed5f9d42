"""``sapomdp ros --live``: the node serves the run explorer's web viewer while it runs and logs
every step to it (a real roscore; the page itself is looked at in tests/explorer)."""

from __future__ import annotations

import re
import time
import urllib.request
from pathlib import Path

import pytest

from sapomdp.explorer.viewer import free_port
from tests.ros.conftest import NodeProcess, RosMaster

pytestmark = pytest.mark.slow


def test_the_node_serves_the_explorer_live(ros_master: RosMaster, tmp_path: Path) -> None:
    port = free_port()
    args = ("--set", "planner.kind=hindsight", "--backend", "kinematic", "--max-steps", "40",
            "--live", "--live-port", str(port), "--live-seconds", "30")  # fmt: skip
    node = NodeProcess(ros_master, tmp_path / "node.log", *args)
    try:
        for _ in range(600):  # until the viewer's address is printed (start-up on a busy host)
            found = re.search(r"run explorer at (http://\S+)", node.text())
            if found or not node.alive():
                break
            time.sleep(0.5)
        assert found, node.text()
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=30) as page:
            assert page.status == 200 and b"Rerun" in page.read()
        assert node.proc.wait(timeout=300) == 0, node.text()
        assert "the run explorer keeps serving" in node.text()
    finally:
        node.kill()
