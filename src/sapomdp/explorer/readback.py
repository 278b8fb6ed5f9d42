"""Read an explorer recording (``.rrd``) back: every logged value of every entity, by step.

The inverse of :mod:`sapomdp.explorer.recording`, for checking a recording against the
``episode.jsonl`` it was made from and for scripts that want the values without a viewer.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

from rerun.chunk import RrdReader

from sapomdp.explorer.recording import STEP_TIMELINE

#: Columns that are bookkeeping, not logged values.
_CONTROL_COLUMNS = ("rerun.controls.RowId", "log_time", "sim_time", STEP_TIMELINE)

#: entity path (without the leading ``/``) → step → component column → value
Channels = dict[str, dict[int, dict[str, Any]]]


def read_recording(path: Path) -> tuple[Channels, dict[str, dict[str, Any]]]:
    """``(per-step values, static values)`` of the first recording in ``path``: per entity,
    each step's components (``"Scalars:scalars"``, ``"TextLog:text"``, …) as Python values,
    and the components logged once without a time."""
    steps: Channels = defaultdict(dict)
    static: dict[str, dict[str, Any]] = defaultdict(dict)
    for chunk in RrdReader(path).stream().to_chunks():
        entity = chunk.entity_path.lstrip("/")
        batch = chunk.to_record_batch()
        columns = [n for n in batch.schema.names if n not in _CONTROL_COLUMNS]
        values = {name: batch.column(name).to_pylist() for name in columns}
        if chunk.is_static:
            for name in columns:
                static[entity][name] = values[name][-1]
            continue
        for row, step in enumerate(batch.column(STEP_TIMELINE).to_pylist()):
            entry = steps[entity].setdefault(int(step), {})
            entry.update({name: values[name][row] for name in columns})
    return dict(steps), dict(static)
