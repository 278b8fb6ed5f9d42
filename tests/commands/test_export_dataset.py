"""``sapomdp export-dataset``: what it prints, and one-line errors with exit status 2."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from sapomdp.assembly import run_config
from sapomdp.cli import main
from sapomdp.config import load


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("export") / "run"
    run_config(load("paper", ['episode.backend="kinematic"']), out)
    return out


def test_it_prints_what_it_wrote(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "rm"
    assert main(["export-dataset", str(run_dir), "--format", "robomimic", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("robomimic: 1 episodes, ") and printed.strip().endswith(
        f"-> {out / 'sapomdp.hdf5'}"
    )


def test_a_directory_without_a_run_is_one_line_and_status_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["export-dataset", str(tmp_path), "--format", "lerobot", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"sapomdp export-dataset: error: {tmp_path} is not a run directory: " + (
        "config.json is missing"
    )


def test_an_unknown_format_lists_the_formats(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["export-dataset", str(tmp_path), "--format", "tfds", "--out", str(tmp_path)])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "invalid choice: 'tfds'" in err and all(
        f in err for f in ("minari", "lerobot", "robomimic")
    )


def test_a_missing_library_is_named(
    run_dir: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setitem(sys.modules, "h5py", None)  # import h5py now raises ImportError
    argv = ["export-dataset", str(run_dir), "--format", "robomimic", "--out", str(tmp_path)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err == "sapomdp export-dataset: error: --format robomimic needs h5py: " + (
        "pip install 'sapomdp[learn]'"
    )


def test_a_run_given_twice_is_one_line_and_status_2(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["export-dataset", str(run_dir), str(run_dir), "--format", "robomimic"]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"sapomdp export-dataset: error: {run_dir} is given twice; export each run once"
