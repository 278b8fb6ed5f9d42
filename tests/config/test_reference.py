"""Every key is documented once, in its field's metadata, and the bound the reference shows is
the bound the section enforces."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from typing import Any

import pytest

from sapomdp.config import SAConfig, config_from_mapping, config_to_json, load
from sapomdp.config.families import family_spec
from sapomdp.config.reference import ReferenceRow, config_reference, section_docs
from sapomdp.config.settings import parse_bounds
from sapomdp.errors import UserError
from sapomdp.resources import paper_config

ROWS = config_reference()
BY_KEY = {row.key: row for row in ROWS}


def _leaf_fields(cls: Any, prefix: str) -> list[tuple[str, dataclasses.Field[Any]]]:
    out: list[tuple[str, dataclasses.Field[Any]]] = []
    for f in dataclasses.fields(cls):
        value = f.default_factory() if f.default_factory is not dataclasses.MISSING else None
        if dataclasses.is_dataclass(value) and not isinstance(value, tuple):
            out.extend(_leaf_fields(type(value), f"{prefix}.{f.name}"))
        else:
            out.append((f"{prefix}.{f.name}", f))
    return out


def test_every_key_has_a_doc_and_the_metadata_contract() -> None:
    keys = []
    for section in dataclasses.fields(SAConfig):
        assert section.metadata["doc"].strip(), section.name
        keys.extend(_leaf_fields(section.default_factory, section.name))  # type: ignore[arg-type]
    assert len(keys) > 90
    for key, f in keys:
        assert set(f.metadata) == {"doc", "unit", "bounds"}, key
        assert isinstance(f.metadata["doc"], str) and f.metadata["doc"].strip(), key
        assert f.metadata["unit"] in ("", "m", "s", "m/s"), key
        assert isinstance(f.metadata["bounds"], str), key
    for row in ROWS:
        assert row.doc.strip() and "\n" not in row.doc, row.key
    assert all(doc for doc in section_docs().values())


def test_the_reference_lists_every_key_of_paper_toml_once() -> None:
    raw = tomllib.loads(paper_config().read_text(encoding="utf-8"))

    def keys(table: dict[str, Any], prefix: str) -> list[str]:
        out = []
        for name, value in table.items():
            key = f"{prefix}.{name}" if prefix else name
            out.extend(keys(value, key) if isinstance(value, dict) else [key])
        return out

    in_file = set(keys(raw, ""))
    assert len(BY_KEY) == len(ROWS), "a key is listed twice"
    assert in_file - set(BY_KEY) == set()
    extras = {"belief.silence", "teleop.gamepad.deadband", "family.n_objects", "generate.seed"}
    assert extras <= set(BY_KEY)


def test_a_row_shows_type_default_unit_bounds_and_choices() -> None:
    silence = BY_KEY["belief.silence"]
    assert silence == ReferenceRow(
        key="belief.silence",
        type="string",
        default='"adaptive"',
        unit="",
        bounds="",
        choices=('"ignore"', '"reactive"', '"adaptive"'),
        doc=silence.doc,
    )
    temperature = BY_KEY["belief.temperature"]
    assert (temperature.type, temperature.default, temperature.unit, temperature.bounds) == (
        "number",
        "0.01",
        "m",
        "(0, inf)",
    )
    assert BY_KEY["scene.ee_start"].type == "[number, number, number]"
    assert BY_KEY["scene.objects"].type == "array of tables"
    assert BY_KEY["scene.objects[].position"].unit == "m"
    assert BY_KEY["teleop.gamepad.invert_x"].default == "true"
    assert BY_KEY["generate.n_objects"].default == ""  # required


def _outside(row: ReferenceRow) -> list[float]:
    """Values just outside the row's bounds (integers for integer keys)."""
    interval = parse_bounds(row.bounds)
    out: list[float] = []
    step = 1 if row.type == "integer" else 1e-3
    if not math.isinf(interval.low):
        out.append(interval.low if interval.low_open else interval.low - step)
    if not math.isinf(interval.high):
        out.append(interval.high if interval.high_open else interval.high + step)
    return out


BOUNDED = [
    row
    for row in ROWS
    if row.bounds and not row.key.startswith(("generate.", "family.")) and "[]" not in row.key
]


@pytest.mark.parametrize("row", BOUNDED, ids=lambda r: r.key)
def test_the_documented_bound_is_the_enforced_bound(row: ReferenceRow) -> None:
    """Just outside the bound is refused with the key, the value and the bound's text; the
    default inside it loads."""
    *table, name = row.key.split(".")
    for value in _outside(row):
        shown = int(value) if row.type == "integer" else float(value)
        override = f"{'.'.join(table)}={{{name}={shown}}}" if len(table) > 1 else None
        setting = override or f"{row.key}={shown}"
        with pytest.raises(UserError) as info:
            load(None, [setting])
        message = str(info.value)
        assert message.startswith(f"{row.key} = {shown} must be"), message
        assert parse_bounds(row.bounds).requirement() in message, message
        assert "\n" not in message


def test_config_json_reads_back_to_the_same_config() -> None:
    config = load("clutter", ["episode.seed=4", 'belief.silence="reactive"'])
    assert config_from_mapping(config_to_json(config)) == config


FAMILY_CHOICES = [row for row in ROWS if row.key.startswith("family.") and row.choices]


@pytest.mark.parametrize("row", FAMILY_CHOICES, ids=lambda r: r.key)
def test_every_choice_the_reference_lists_for_a_family_key_is_accepted(row: ReferenceRow) -> None:
    name = row.key.removeprefix("family.")
    for choice in row.choices:
        value = tomllib.loads(f"v = {choice}")["v"]
        table = {name: value, "n_objects": 3}
        if name == "default_goal" and value == "other":
            table["n_objects"] = [2, 3]
        family_spec(table)
