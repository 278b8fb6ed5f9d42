"""How a config key is declared: :func:`setting` documents it once and drives its bounds check.

Every key of a section is a dataclass field made by :func:`setting`::

    discount: float = setting(0.7, doc="γ, the planners' discount per step (Table I).",
                              bounds="(0, 1)")

The field's metadata is ``{"doc": ..., "unit": ..., "bounds": ...}`` (``bounds`` an interval
such as ``"(0, 1]"``, ``"[0.005, inf)"``, or ``""`` for none): the configuration reference is
generated from it (:mod:`sapomdp.config.reference`), and :class:`Section` checks every value
against the same ``bounds`` text when the section is made, so the documented and the enforced
bound cannot drift. Choices come from a key's enum type. A section's rules that involve more
than one of its keys go in its ``check`` method, next to the fields; rules across sections go
in :class:`~sapomdp.config.sa_config.SAConfig`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

from sapomdp.errors import UserError

#: ``[low, high]`` with ``(``/``)`` for open ends; numbers or ``inf``.
_INTERVAL = re.compile(r"^([\[(])\s*([^,\s]+)\s*,\s*([^,\s]+)\s*([\])])$")


@dataclass(frozen=True)
class Interval:
    """A key's bounds, parsed from its ``bounds`` text (which messages quote verbatim)."""

    text: str
    low: int | float
    high: int | float
    low_open: bool
    high_open: bool

    def contains(self, value: float) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def requirement(self) -> str:
        """``in [0, 1]``, or ``> 0`` / ``>= 0.005`` when there is no upper bound."""
        if math.isinf(self.high):
            low = self.text[1:].split(",")[0].strip()
            return f"{'>' if self.low_open else '>='} {low}"
        return f"in {self.text}"


def _number(text: str) -> int | float:
    """An end of an interval: an integer exactly (seeds reach 2**63 - 1), else a float."""
    try:
        return int(text)
    except ValueError:
        return float(text)


@functools.cache
def parse_bounds(text: str) -> Interval:
    """The :class:`Interval` of a ``bounds`` text such as ``"(0, 1]"``.

    Raises:
        ValueError: not an interval (a programming error in a section's declaration).
    """
    match = _INTERVAL.match(text)
    if match is None:
        raise ValueError(f"bounds {text!r} must look like [low, high], (low, high], ...")
    opening, low, high, closing = match.groups()
    interval = Interval(text, _number(low), _number(high), opening == "(", closing == ")")
    if not interval.low <= interval.high:
        raise ValueError(f"bounds {text!r}: low is above high")
    return interval


def setting(
    default: Any = dataclasses.MISSING,
    *,
    doc: str,
    unit: str = "",
    bounds: str = "",
    factory: Callable[[], Any] | None = None,
) -> Any:
    """A documented config key: a dataclass field with ``doc``, ``unit`` and ``bounds`` metadata.

    ``default`` (or ``factory`` for a mutable or nested default) is the key's default. ``bounds``
    (see :func:`parse_bounds`) is checked by :class:`Section` on every number the key takes.
    """
    if not doc.strip():
        raise ValueError("a setting needs a doc")
    if bounds:
        parse_bounds(bounds)
    metadata = {"doc": doc, "unit": unit, "bounds": bounds}
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def require(ok: bool, message: str) -> None:
    """Raise :class:`UserError` with the one-line ``message`` unless ``ok``."""
    if not ok:
        raise UserError(message)


class Section:
    """A frozen config section: checks its keys' bounds, then its own :meth:`check`, when made.

    Subclasses are frozen dataclasses with a ``KEY`` (their table's dotted path, e.g.
    ``"teleop.gamepad"``) and fields made by :func:`setting`.
    """

    KEY: ClassVar[str]

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            bounds = f.metadata.get("bounds", "")
            value = getattr(self, f.name)
            if not bounds or isinstance(value, bool) or not isinstance(value, int | float):
                continue
            interval = parse_bounds(bounds)
            unit = f.metadata.get("unit", "")
            require(
                interval.contains(value),
                f"{self.key(f.name)} = {value} must be {interval.requirement()}"
                + (f" {unit}" if unit else ""),
            )
        self.check()

    def key(self, name: str) -> str:
        """The dotted key of field ``name``, e.g. ``model.discount``."""
        return f"{self.KEY}.{name}"

    def check(self) -> None:
        """Rules involving several keys of this section (none by default)."""
