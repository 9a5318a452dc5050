"""Traction against wear: every adhesion controller on dry-wet-dry, and the wear-aware front.

Runs each controller of ``drives.adhesion_control`` (``CASES``) on every power circuit
(``DRIVES``) on ``dry-wet-dry-polach`` (Polach's wet set; the paper's ``dry-wet-dry`` with
``CHECK_CASES`` only), each with the circuit's defaults (designed gains, the request shared
by axle load where it can) and, as rows of their own, with the request shared equally and
with the paper's controller (``PAPER_CONTROLLER``); measures traction, adhesion utilisation,
slip energy, wear mass, slip events and the wet-to-dry recovery, draws the
traction-against-wear plane beside the steady frontier that a creep set point reaches on the
contact model (per circuit and allocation), sweeps the wear-aware controller's weight on Dask
(``exuloco.sweeps.runner``) to trace the achievable front, and finds with scipy the weight
that meets the threshold controller's traction with the least wear. ``exuloco study control
--out DIR`` writes ``control_report.md``, its figures and ``summary.json`` (one entry per
run).

The package:

* :mod:`studies.control.analysis`: the computation (the cases, the runs and their measures,
  the weight sweep, the set-point fronts and each run's distance to them, the equal-traction
  search). It never imports the report.
* :mod:`studies.control.report`: the figures, ``findings()``, ``numbers()`` (every number,
  table and finding the report shows, as template fields) and ``render()``, which fills
  ``report.md.in`` (the prose, a :class:`string.Template`).

``python -m studies.control --out DIR [--quick]`` runs it too (``studies.control_study`` is
the old name of this package, kept as an alias: ``python -m studies.control_study`` runs it
as well).

Example
-------
>>> [label for label, _, _ in CASES][:3]
['threshold', 'pi', 'readhesion']
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from exuloco.io import write_text
from studies import _template
from studies.control.analysis import (
    CASES,
    CHECK_CASES,
    DRIVES,
    DURATION,
    EQUAL,
    LAW_DRIVES,
    PAPER,
    PAPER_CONTROLLER,
    SANDING,
    SCENARIOS,
    SLIP_EVENT_CREEP,
    SUMMARY_KEYS,
    SWEEP_DRIVE,
    THRESHOLD_CASES,
    WEIGHTS,
    WET_WINDOW,
    below_front,
    cases_for,
    equal_traction,
    find,
    front_key,
    frontier,
    fronts,
    metrics,
    place_on_fronts,
    request_shares,
    run_cases,
    study_scenario,
    summary,
    sweep_reference,
    weight_front,
)

#: the report's names the package re-exports, imported on first use (``__getattr__``): the
#: worker processes' ``_run`` leaves the report (and matplotlib) unimported
_FROM_REPORT = (
    "findings",
    "fig_plane",
    "fig_front",
    "figures",
    "numbers",
    "render",
)

__all__ = [
    "write_report",
    "main",
    "cases_for",
    "study_scenario",
    "request_shares",
    "metrics",
    "run_cases",
    "weight_front",
    "frontier",
    "front_key",
    "fronts",
    "below_front",
    "place_on_fronts",
    "equal_traction",
    "find",
    "sweep_reference",
    "summary",
    "SCENARIOS",
    "DRIVES",
    "EQUAL",
    "SANDING",
    "PAPER",
    "PAPER_CONTROLLER",
    "CASES",
    "LAW_DRIVES",
    "THRESHOLD_CASES",
    "CHECK_CASES",
    "DURATION",
    "SWEEP_DRIVE",
    "WEIGHTS",
    "SLIP_EVENT_CREEP",
    "WET_WINDOW",
    "SUMMARY_KEYS",
    *_FROM_REPORT,
]


__getattr__ = _template.lazy_report(__name__, _FROM_REPORT)


def write_report(out, client=None, quick: bool = False) -> Path:
    """Run the study and write ``out/control_report.md``, figures and ``summary.json``."""
    from studies.control.report import figures, fill, numbers

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    runs = run_cases(
        scenarios=SCENARIOS[:1] if quick else SCENARIOS, drives=(SWEEP_DRIVE,) if quick else DRIVES
    )
    cases_wall = time.perf_counter() - start
    front_runs = weight_front(
        WEIGHTS[::2] if quick else WEIGHTS, client=(client or "serial") if quick else client
    )
    front_of = place_on_fronts(runs)
    # report.render's steps one by one: the wall time the report states includes the figures
    figures(runs, front_of, front_runs, out)
    write_text(out / "summary.json", json.dumps(summary(runs), indent=2) + "\n")
    fields = numbers(runs, front_runs, cases_wall, time.perf_counter() - start, quick)
    return write_text(out / "control_report.md", fill(fields))


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m studies.control", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--out", required=True)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    print(write_report(args.out, quick=args.quick))
    return 0
