"""The dry-wet-dry wear study: AC against DC on the paper's scenarios, as a Markdown report.

Runs ``exuloco.simulate`` for each variant (``VARIANTS``: each power circuit on its designed
creep controller and torque allocation, the paper's controller, the traction rod raised) on
each scenario (``SCENARIOS``), saves every run (npz + summary.json + phases.csv), draws the
paper's Figs. 4-13 as PNGs (speed, creep, traction, wear index, the creep-curve trajectory,
zooms of each transient, spectra), puts our Table 4 beside the paper's and checks the paper's
claims one by one: the report states for each whether our model agrees and, where it does
not, why.

The package:

* :mod:`studies.wear.analysis`: the computation (the runs, ``run_all``, saved under
  ``runs/`` and reloaded with ``reuse`` or ``stored_runs``; the measures the claims read,
  ``settling_time`` and ``dominant_frequency``). It never imports the report, nor
  matplotlib: the worker processes that simulate load only it.
* :mod:`studies.wear.report`: the figures, ``claims()`` (each paper claim with our numbers
  and a verdict), ``numbers()`` (every number, table and section the report shows, as
  template fields) and ``render()``, which fills ``report.md.in`` (the prose, a
  :class:`string.Template`).

``exuloco study wear --out DIR`` or ``python -m studies.wear --out DIR [--reuse]``
(``studies.wear_study`` is the old name of this package, kept as an alias:
``python -m studies.wear_study`` runs it too).

Example
-------
>>> SCENARIOS
('dry-wet-polach', 'dry-wet-dry-polach', 'dry-wet-dry')
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from exuloco.defaults import DEFAULT_STEP
from exuloco.io import write_text
from studies import _template
from studies.wear.analysis import (
    DEFAULT_VARIANTS,
    DRIVES,
    HIGH_ROD,
    PAPER_BOGIE_PITCH_HZ,
    PAPER_CONTROLLER,
    PAPER_TABLE4,
    PAPER_TRACTION_WET_KN,
    PAPER_WET_DRY_PEAK,
    SCENARIOS,
    VARIANTS,
    bogie_pitch_frequencies,
    dominant_frequency,
    high_rod,
    run_all,
    settling_time,
    stored_runs,
)

#: the report's names the package re-exports, imported on first use (``__getattr__``): the
#: worker processes' ``_run_case`` leaves the report (and matplotlib) unimported
_FROM_REPORT = (
    "claims",
    "verdict",
    "discussion",
    "uncertainty_text",
    "figures",
    "figure_files",
    "numbers",
    "render",
    "VERDICT_PAIRS",
    "DISCUSSION",
)

__all__ = [
    "write_report",
    "main",
    "run_all",
    "stored_runs",
    "settling_time",
    "dominant_frequency",
    "bogie_pitch_frequencies",
    "high_rod",
    "DRIVES",
    "VARIANTS",
    "DEFAULT_VARIANTS",
    "SCENARIOS",
    "PAPER_CONTROLLER",
    "HIGH_ROD",
    "PAPER_TABLE4",
    "PAPER_TRACTION_WET_KN",
    "PAPER_WET_DRY_PEAK",
    "PAPER_BOGIE_PITCH_HZ",
    *_FROM_REPORT,
]


__getattr__ = _template.lazy_report(__name__, _FROM_REPORT)


def write_report(
    out,
    drives=DEFAULT_VARIANTS,
    scenarios=SCENARIOS,
    step: float = DEFAULT_STEP,
    log=print,
    reuse: bool = False,
    workers: int | None = None,
    params: str | None = None,
) -> Path:
    """Run the study and write out/wear_report.md with figures/ and runs/ beside it
    (``reuse``: load runs already saved in out/runs instead of simulating them again;
    ``params``: a parameter set's name or a locomotive file, default the GT46Ace set)."""
    from studies.wear.report import render

    out = Path(out)
    t0 = time.perf_counter()
    runs = run_all(out, drives, scenarios, step, log, reuse, workers, params)
    wall = time.perf_counter() - t0
    text = render(runs, out, scenarios, step, wall, params, workers)
    summary = {f"{n}-{d}": r.summary() for (n, d), r in runs.items()}
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return write_text(out / "wear_report.md", text)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--reuse", action="store_true", help="load runs saved in OUT/runs")
    args = parser.parse_args(argv)
    print(write_report(args.out, reuse=args.reuse))
    return 0
