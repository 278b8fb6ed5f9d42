"""Dataset export of recorded runs: one module per format, all fed by
:func:`~sapomdp.datasets.episodes.read_episodes`."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from sapomdp.datasets.episodes import DatasetEpisode, read_episodes
from sapomdp.errors import UserError


class DatasetFormat(StrEnum):
    MINARI = "minari"  #: Farama Minari, through its own API
    LEROBOT = "lerobot"  #: LeRobot's dataset format v2.1 (parquet, mp4)
    ROBOMIMIC = "robomimic"  #: robomimic's HDF5 layout


@dataclass(frozen=True)
class ExportResult:
    """Where the dataset is (its directory, or the HDF5 file) and how much went in: episodes,
    steps, the runs' videos and those the dataset holds (LeRobot's only, when every episode
    has one), and how many episodes an interrupted run stopped (exported as truncated)."""

    path: Path
    episodes: int
    steps: int
    recorded_videos: int
    written_videos: int
    interrupted: int = 0


def export_dataset(run_dirs: Sequence[Path], fmt: DatasetFormat, out: Path) -> ExportResult:
    """Write the episodes of ``run_dirs`` as a ``fmt`` dataset under ``out``.

    Raises:
        UserError: unreadable runs, an existing output, or the format's library missing.
    """
    episodes = read_episodes(run_dirs)
    try:
        writer = _writer(fmt)
    except ImportError as exc:
        raise UserError(
            f"--format {fmt.value} needs {exc.name}: pip install 'sapomdp[learn]'"
        ) from None
    path = writer(episodes, out)
    written = len(list(path.glob("videos/*/*/*.mp4"))) if path.is_dir() else 0
    return ExportResult(
        path,
        len(episodes),
        sum(e.steps for e in episodes),
        recorded_videos=sum(e.video is not None for e in episodes),
        written_videos=written,
        interrupted=sum(e.interrupted for e in episodes),
    )


def _writer(fmt: DatasetFormat) -> Callable[[Sequence[DatasetEpisode], Path], Path]:
    """The format's writer (importing its library: minari, pyarrow or h5py)."""
    if fmt is DatasetFormat.MINARI:
        import minari  # noqa: F401 (fail here, before anything is written)

        from sapomdp.datasets.minari_format import write_minari

        return write_minari
    if fmt is DatasetFormat.LEROBOT:
        import pyarrow  # noqa: F401

        from sapomdp.datasets.lerobot_format import write_lerobot

        return write_lerobot
    import h5py  # noqa: F401

    from sapomdp.datasets.robomimic_format import write_robomimic

    return write_robomimic
