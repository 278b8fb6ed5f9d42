"""The results files of a sweep, written so that an interrupted sweep loses nothing.

``RESULTS.csv`` holds one row per finished episode; ``RESULTS.curves.jsonl`` (same stem) holds its
per-step curves; ``RESULTS.spec.json`` describes the sweep (spec id, swept keys, seeds,
configurations). Each episode is appended as soon as it finishes — curves first, then the CSV
row, each flushed and fsynced — so the CSV row is the commit record: on resume, a half-written
last line (the process was killed mid-write) is cut off, curves without a CSV row are dropped,
and every ``(config_id, seed)`` already in the CSV is skipped.

Every row carries the sweep's ``spec_id``; a results file written by a different spec is refused.
:func:`read_results` reads the files back (for ``sapomdp report``).
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from sapomdp.errors import UserError
from sapomdp.experiments.metrics import METRIC_COLUMNS

#: One CSV row as read back: column → text as written.
Row = dict[str, str]

#: Columns before the swept keys.
ID_COLUMNS: tuple[str, ...] = ("spec_id", "config_id", "config_index", "scenario")


def results_columns(swept_keys: Sequence[str]) -> list[str]:
    """The CSV header: ids, the swept keys (``scenario`` has its own column), seed, metrics."""
    swept = [k for k in swept_keys if k != "scenario"]
    return [*ID_COLUMNS, *swept, "seed", *METRIC_COLUMNS]


def curves_path(results: Path) -> Path:
    """``results.csv`` → ``results.curves.jsonl``."""
    return results.with_name(results.stem + ".curves.jsonl")


def spec_path(results: Path) -> Path:
    """``results.csv`` → ``results.spec.json``."""
    return results.with_name(results.stem + ".spec.json")


def format_cell(value: Any) -> str:
    """How a value is written to the CSV: booleans ``true``/``false``, ``None`` empty."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _cut_partial_line(path: Path) -> None:
    """Drop a trailing line without its newline (an append interrupted mid-write)."""
    with path.open("rb+") as f:
        data = f.read()
        if data and not data.endswith(b"\n"):
            f.truncate(data.rfind(b"\n") + 1)


def read_rows(path: Path) -> tuple[list[str], list[Row]]:
    """Header and rows of a results CSV (strings as written)."""
    with path.open(newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
        return list(reader.fieldnames or []), rows


def _fsync_write(handle: IO[str], text: str) -> None:
    handle.write(text)
    handle.flush()
    os.fsync(handle.fileno())


class ResultsStore:
    """Appends episodes to a sweep's results files; knows which are already there.

    Args:
        path: the results CSV.
        spec_id: the sweep's fingerprint; rows of any other spec make :meth:`open` refuse.
        columns: the CSV header (:func:`results_columns`).
    """

    def __init__(self, path: Path, spec_id: str, columns: Sequence[str]) -> None:
        self.path = path
        self.spec_id = spec_id
        self.columns = list(columns)
        self._csv: IO[str] | None = None
        self._curves: IO[str] | None = None

    def open(self, meta: Mapping[str, Any]) -> set[tuple[str, int]]:
        """Check or create the files and return the ``(config_id, seed)`` already finished.

        ``meta`` is written to the ``.spec.json`` sidecar.
        """
        done: set[tuple[str, int]] = set()
        if self.path.exists() and self.path.stat().st_size > 0:
            _cut_partial_line(self.path)
            header, rows = read_rows(self.path)
            others = sorted({r["spec_id"] for r in rows if r.get("spec_id") != self.spec_id})
            if others:
                raise UserError(
                    f"{self.path} holds results of a different sweep spec (spec id {others[0]}, "
                    f"this spec is {self.spec_id}); choose another --out or remove the file"
                )
            if header != self.columns:
                raise UserError(
                    f"{self.path} has other columns than this sweep writes (a different spec "
                    "or sapomdp version); choose another --out or remove the file"
                )
            sidecar = spec_path(self.path)
            if sidecar.exists():
                old = json.loads(sidecar.read_text(encoding="utf-8")).get("spec_id")
                if old != self.spec_id:
                    raise UserError(
                        f"{self.path} belongs to a different sweep spec (spec id {old}, this "
                        f"spec is {self.spec_id}); choose another --out or remove the file"
                    )
            for r in rows:
                key = (r["config_id"], int(r["seed"]))
                if key in done:
                    raise UserError(f"{self.path}: episode {key} appears twice; file is damaged")
                done.add(key)
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            buf = io.StringIO()
            csv.writer(buf, lineterminator="\n").writerow(self.columns)
            with self.path.open("w", encoding="utf-8", newline="") as f:
                _fsync_write(f, buf.getvalue())
        self._rewrite_curves(done)
        tmp = spec_path(self.path).with_suffix(".json.tmp")
        tmp.write_text(json.dumps(dict(meta), indent=2, default=str) + "\n", encoding="utf-8")
        os.replace(tmp, spec_path(self.path))
        self._csv = self.path.open("a", encoding="utf-8", newline="")
        self._curves = curves_path(self.path).open("a", encoding="utf-8")
        return done

    def _rewrite_curves(self, done: set[tuple[str, int]]) -> None:
        """Keep exactly one curves line per finished episode (drop partial and orphan lines)."""
        path = curves_path(self.path)
        kept: dict[tuple[str, int], str] = {}
        if path.exists():
            for line in path.read_text(encoding="utf-8").splitlines(keepends=True):
                if not line.endswith("\n"):
                    continue  # cut off mid-write
                entry = json.loads(line)
                key = (entry["config_id"], int(entry["seed"]))
                if key in done and entry.get("spec_id") == self.spec_id:
                    kept[key] = line
        tmp = path.with_suffix(".jsonl.tmp")
        with tmp.open("w", encoding="utf-8") as f:
            _fsync_write(f, "".join(kept.values()))
        os.replace(tmp, path)

    def append(self, row: Mapping[str, Any], curves: Mapping[str, Any]) -> None:
        """Write one finished episode: its curves line, then its CSV row (the commit)."""
        if self._csv is None or self._curves is None:
            raise RuntimeError("ResultsStore.append before open()")
        entry = {
            "spec_id": self.spec_id,
            "config_id": row["config_id"],
            "seed": row["seed"],
            **curves,
        }
        _fsync_write(self._curves, json.dumps(entry, separators=(",", ":")) + "\n")
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([format_cell(row[c]) for c in self.columns])
        _fsync_write(self._csv, buf.getvalue())

    def close(self) -> None:
        for handle in (self._csv, self._curves):
            if handle is not None:
                handle.close()
        self._csv = self._curves = None


@dataclass(frozen=True)
class Results:
    """A results file read back: rows, which columns label configurations, and curves."""

    path: Path
    header: list[str]
    rows: list[Row]
    label_keys: list[str]
    curves: dict[tuple[str, int], dict[str, Any]]
    meta: dict[str, Any]


def read_results(path: str | Path) -> Results:
    """Read a results CSV and its sidecars (missing sidecars: no curves / no spec text)."""
    p = Path(path)
    if not p.is_file():
        raise UserError(f"results file {p} does not exist")
    header, rows = read_rows(p)
    if not header or header[: len(ID_COLUMNS)] != list(ID_COLUMNS) or "seed" not in header:
        raise UserError(f"{p} is not a sapomdp sweep results file (unexpected header)")
    if not rows:
        raise UserError(f"{p} has no finished episodes yet")
    swept = header[len(ID_COLUMNS) : header.index("seed")]
    scenarios = {r["scenario"] for r in rows}
    label_keys = (["scenario"] if len(scenarios) > 1 else []) + swept
    curves: dict[tuple[str, int], dict[str, Any]] = {}
    cp = curves_path(p)
    if cp.exists():
        for line in cp.read_text(encoding="utf-8").splitlines():
            if line.strip():
                entry = json.loads(line)
                curves[(entry["config_id"], int(entry["seed"]))] = entry
    sp = spec_path(p)
    meta = json.loads(sp.read_text(encoding="utf-8")) if sp.exists() else {}
    return Results(p, header, rows, label_keys, curves, meta)
