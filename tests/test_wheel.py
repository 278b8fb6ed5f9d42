"""Installed from a wheel, outside the checkout, sapomdp finds its shipped configs: the tutorials'
`sapomdp sweep configs/sweeps/example.toml` and `sapomdp demo` work from any directory; and the
wheel's metadata makes the simulation (robosuite, mujoco, imageio with ffmpeg) a base
dependency, so a plain `pip install sapomdp` runs the Sawyer demo (`sim` stays, empty).

The test builds the wheel with `--no-deps` and installs it into a fresh venv whose dependencies
come from this environment through a `.pth` file: no network, seconds not minutes. A real
`pip install .` into a fresh venv resolving every dependency (done by hand, see
docs/install.md) is too slow and network-bound for the suite."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

#: The environment of a user's shell: no PYTHONPATH pointing into a checkout.
USER_ENV = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """sapomdp's wheel, built from this checkout without its dependencies."""
    root = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(root), str(REPO)],
        check=True,
        env=USER_ENV,
    )
    (built,) = root.glob("sapomdp-*.whl")
    return built


def _requirements(wheel: Path) -> list[str]:
    with zipfile.ZipFile(wheel) as archive:
        (name,) = (n for n in archive.namelist() if n.endswith(".dist-info/METADATA"))
        metadata = archive.read(name).decode()
    return [
        line.split(":", 1)[1].strip()
        for line in metadata.splitlines()
        if line.startswith("Requires-Dist:")
    ]


def test_the_simulation_is_a_base_dependency(wheel: Path) -> None:
    base = [r for r in _requirements(wheel) if "extra ==" not in r]
    names = {
        r.split(";")[0].split("[")[0].split("=")[0].split(">")[0].split("<")[0].strip()
        for r in base
    }
    assert {"robosuite", "mujoco", "imageio", "numba", "rich"} <= names, base
    assert any(r.startswith("imageio[ffmpeg]") for r in base), base
    assert not any('extra == "sim"' in r for r in _requirements(wheel))  # sim: an empty alias


@pytest.fixture(scope="module")
def installed(wheel: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh virtual environment with sapomdp's wheel installed (no checkout on its path);
    its dependencies come from this environment's site-packages through a .pth file, so the
    test needs no network."""
    root = tmp_path_factory.mktemp("venv")
    env_dir = root / "venv"
    venv.create(env_dir, with_pip=False)
    site = env_dir / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}"
    site = site / "site-packages"
    (site / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(env_dir / "bin" / "python"), "install",
         "--no-deps", "-q", str(wheel)],
        check=True, env=USER_ENV,
    )  # fmt: skip
    return env_dir


@pytest.mark.slow
def test_the_wheel_runs_a_shipped_sweep_from_outside_the_checkout(
    installed: Path, tmp_path: Path
) -> None:
    python = installed / "bin" / "python"
    where = subprocess.run(
        [str(python), "-c", "import sapomdp; print(sapomdp.__file__)"],
        cwd=tmp_path, capture_output=True, text=True, check=True, env=USER_ENV,
    )  # fmt: skip
    assert str(installed) in where.stdout and str(REPO / "src") not in where.stdout
    out = tmp_path / "example.csv"
    done = subprocess.run(
        [str(installed / "bin" / "sapomdp"), "sweep", "configs/sweeps/example.toml", "--out",
         str(out), "--workers", "1", "--quiet"],
        cwd=tmp_path, capture_output=True, text=True, timeout=600, env=USER_ENV,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 24  # 4 planners x 2 likelihoods x 3 seeds
    assert {r["planner.kind"] for r in rows} == {"pomcp", "hindsight", "blend", "teleop"}
    named = subprocess.run(
        [str(installed / "bin" / "sapomdp"), "demo", "--config", "clutter", "--backend",
         "kinematic", "--no-video", "--quiet", "--out", str(tmp_path / "run")],
        cwd=tmp_path, capture_output=True, text=True, timeout=600, env=USER_ENV,
    )  # fmt: skip
    assert named.returncode == 0, named.stderr
    assert (tmp_path / "run" / "episode.jsonl").is_file()
