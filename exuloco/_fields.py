"""Sourced, unit-carrying dataclass fields and their range checks (shared by parameter sets)."""
from __future__ import annotations

import dataclasses
import math
from typing import Any


def param(default: Any, unit: str, source: str, low: float | None = None, high: float | None = None,
          low_open: bool = True, high_open: bool = False) -> Any:
    """A dataclass field with its unit, source and allowed range ``(low, high]`` by default."""
    return dataclasses.field(default=default, metadata={
        "unit": unit, "source": source, "low": low, "high": high,
        "low_open": low_open, "high_open": high_open})


def range_text(meta: dict) -> str:
    low, high = meta["low"], meta["high"]
    left = "(" if meta["low_open"] else "["
    right = ")" if meta["high_open"] else "]"
    return f"{left}{'-inf' if low is None else low}, {'inf' if high is None else high}{right}"


def validate_fields(obj: Any) -> None:
    """Raise ValueError naming the first field outside its declared range (NaN never passes)."""
    for f in dataclasses.fields(obj):
        meta = f.metadata
        if "unit" not in meta:
            continue
        value = getattr(obj, f.name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"{type(obj).__name__}.{f.name} must be a number, got {value!r}")
        low, high = meta["low"], meta["high"]
        bad = math.isnan(value)
        if low is not None:
            bad |= value <= low if meta["low_open"] else value < low
        if high is not None:
            bad |= value >= high if meta["high_open"] else value > high
        if bad:
            raise ValueError(f"{type(obj).__name__}.{f.name} = {value!r} {meta['unit']} is outside "
                             f"the allowed range {range_text(meta)}")


def describe_fields(obj: Any) -> list[dict]:
    """One row per field: name, value, unit and source (for reports and provenance tables)."""
    return [{"name": f.name, "value": getattr(obj, f.name), "unit": f.metadata["unit"],
             "source": f.metadata["source"]}
            for f in dataclasses.fields(obj) if "unit" in f.metadata]


def checked_replace(obj: Any, **changes) -> Any:
    """``dataclasses.replace`` that names an unknown field and suggests the closest ones."""
    import difflib
    names = [f.name for f in dataclasses.fields(obj)]
    for key in changes:
        if key not in names:
            close = difflib.get_close_matches(key, names, n=3)
            raise TypeError(f"{type(obj).__name__} has no field {key!r}"
                            + (f"; did you mean {', '.join(close)}?" if close else ""))
    return dataclasses.replace(obj, **changes)


def lookup(mapping: dict, name: str, what: str, known: str = "known"):
    """``mapping[name]``, or a KeyError that lists the known names and the closest ones."""
    import difflib
    try:
        return mapping[name]
    except KeyError:
        close = difflib.get_close_matches(str(name), mapping, n=3)
        raise KeyError(f"unknown {what} {name!r}; {known}: {', '.join(mapping)}"
                       + (f" (did you mean {', '.join(close)}?)" if close else "")) from None
