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

#: A view's name in a layout.
_VIEW_NAME = "ViewBlueprint:display_name"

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


def read_layout_names(path: Path) -> list[set[str]]:
    """The views' names of every layout (blueprint) saved in ``path``, one set per layout
    (a live recording sends its layout again when objects appear: the belief bars' title
    names them), in no particular order."""
    reader = RrdReader(path)
    layouts = []
    for store in reader.blueprints():
        names: set[str] = set()
        for chunk in reader.stream(store=store).to_chunks():
            batch = chunk.to_record_batch()
            if _VIEW_NAME in batch.schema.names:
                names.update(n for row in batch.column(_VIEW_NAME).to_pylist() for n in row or [])
        layouts.append(names)
    return layouts
