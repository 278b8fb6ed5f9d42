"""Dataset export of recorded runs: one module per format, all fed by
:func:`~sapomdp.experiments.datasets.episodes.read_episodes`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from sapomdp.experiments.datasets.episodes import read_episodes


class DatasetFormat(StrEnum):
    MINARI = "minari"  #: Farama Minari, through its own API
    LEROBOT = "lerobot"  #: LeRobot's dataset format v2.1 (parquet, mp4)
    ROBOMIMIC = "robomimic"  #: robomimic's HDF5 layout


@dataclass(frozen=True)
class ExportResult:
    """Where the dataset is (its directory, or the HDF5 file) and how much went in."""

    path: Path
    episodes: int
    steps: int


def export_dataset(run_dirs: Sequence[Path], fmt: DatasetFormat, out: Path) -> ExportResult:
    """Write the episodes of ``run_dirs`` as a ``fmt`` dataset under ``out``."""
    episodes = read_episodes(run_dirs)
    if fmt is DatasetFormat.MINARI:
        from sapomdp.experiments.datasets.minari_format import write_minari

        path = write_minari(episodes, out)
    elif fmt is DatasetFormat.LEROBOT:
        from sapomdp.experiments.datasets.lerobot_format import write_lerobot

        path = write_lerobot(episodes, out)
    else:
        from sapomdp.experiments.datasets.robomimic_format import write_robomimic

        path = write_robomimic(episodes, out)
    return ExportResult(path, len(episodes), sum(e.steps for e in episodes))
