"""The study reports' templates, loaded and filled in one place.

A study package (``studies/<name>/``) keeps its report's fixed prose in ``report.md.in``, a
``string.Template`` (``${name}`` fields, ``$$`` for a dollar) shipped as package data; its
``report.numbers(...)`` computes every field (docs/DEVELOP.md, "Study reports").
"""

from __future__ import annotations

import importlib
from importlib.resources import files
from string import Template

#: the template's file name inside each study package
TEMPLATE = "report.md.in"


def load(package: str) -> Template:
    """The template of study package ``package`` (e.g. ``"studies.start"``)."""
    return Template((files(package) / TEMPLATE).read_text(encoding="utf-8"))


def fill(package: str, fields: dict) -> str:
    """The template of ``package`` with ``fields`` substituted (KeyError naming a missing one)."""
    return load(package).substitute(fields)


def lazy_report(package: str, names):
    """A module ``__getattr__`` for ``package`` that imports its report on first use of one
    of ``names`` (so the analysis and worker processes leave the report, and matplotlib,
    unimported); any other name is an AttributeError."""
    names = frozenset(names)

    def __getattr__(name: str):
        if name in names:
            return getattr(importlib.import_module(f"{package}.report"), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__


def rod_heights() -> dict[str, str]:
    """The default traction-rod height, its plausible range (the register's) and the
    high-rod set's [m]."""
    from exuloco.inputs.assumptions import entry
    from exuloco.inputs.parameters import HIGH_ROD_SET, parameter_set

    rod = entry("LocomotiveParameters", "traction_rod_height")
    return {
        "rod": f"{rod.value:g}",
        "rod_low": f"{rod.low:g}",
        "rod_high": f"{rod.high:g}",
        "high_rod": f"{parameter_set(HIGH_ROD_SET).traction_rod_height:.2f}",
    }
