"""Sourced, unit-carrying, range-checked dataclass fields for the drive parameter sets.

A compact equivalent of ``exuloco._fields`` (``drives`` must not import ``exuloco``).

Example
-------
>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class Coil(Parameters):
...     resistance: float = param(0.1, "ohm", "assumed: example", 0.0)
>>> Coil().replace(resistance=0.2).resistance
0.2
>>> Coil(resistance=-1.0)
Traceback (most recent call last):
...
ValueError: Coil.resistance = -1.0 ohm is outside the allowed range (0.0, inf)
"""
from __future__ import annotations

import dataclasses
import difflib
import math
from typing import Any


def param(default: Any, unit: str, source: str, low: float | None = None,
          high: float | None = None, closed: bool = False) -> Any:
    """A dataclass field with unit, source and allowed range (open ``(low, high)`` unless closed)."""
    return dataclasses.field(default=default, metadata={
        "unit": unit, "source": source, "low": low, "high": high, "closed": closed})


class Parameters:
    """Mixin for frozen parameter dataclasses: validation, ``replace`` and ``describe``."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            meta = f.metadata
            if "unit" not in meta:
                continue
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise TypeError(f"{type(self).__name__}.{f.name} must be a number, got {value!r}")
            low, high, closed = meta["low"], meta["high"], meta["closed"]
            bad = math.isnan(value)
            if low is not None:
                bad |= value < low if closed else value <= low
            if high is not None:
                bad |= value > high if closed else value >= high
            if bad:
                left, right = ("[", "]") if closed else ("(", ")")
                text = f"{left}{'-inf' if low is None else low}, {'inf' if high is None else high}{right}"
                raise ValueError(f"{type(self).__name__}.{f.name} = {value!r} {meta['unit']} "
                                 f"is outside the allowed range {text}")
        self._check()

    def _check(self) -> None:
        """Cross-field checks; subclasses override."""

    def replace(self, **changes: Any):
        """A validated copy with some fields changed; unknown names raise TypeError."""
        names = [f.name for f in dataclasses.fields(self)]
        for key in changes:
            if key not in names:
                close = difflib.get_close_matches(key, names, n=3)
                raise TypeError(f"{type(self).__name__} has no field {key!r}"
                                + (f"; did you mean {', '.join(close)}?" if close else ""))
        return dataclasses.replace(self, **changes)

    def describe(self) -> list[dict]:
        """One row per field: name, value, unit and source."""
        return [{"name": f.name, "value": getattr(self, f.name), "unit": f.metadata["unit"],
                 "source": f.metadata["source"]}
                for f in dataclasses.fields(self) if "unit" in f.metadata]
