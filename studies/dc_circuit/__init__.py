"""How the DC power circuit's assumed parameters move the result: a one-at-a-time sweep.

No public source gives the D87 motor's resistance, inductance or magnetisation curve, or the
main alternator's excitation time constant (``drives/dc_series.py``). This study runs
``dry-wet-polach`` (dry to Polach's wet set at 10 s) with ``drive="dc-series"`` at the default
of every assumed parameter and with each one moved to the ends of its plausible range, and
reports the locomotive's wet-steady traction and the wear mass against AC (an inverter per
axle), the settling time and the leading axles' creep hunting. Each case runs twice: with the
circuit's designed creep controller (``drives.slip_gains``, designed for the defaults) and
with a PI re-designed on the case's own linearised loop (``exuloco.simulation.slip_design.design``, the
same 1.5 rad/s crossover where the plant allows it, else 70 % of the largest it allows), so
the report shows both how robust the default design is and what the circuit itself does.

The package:

* :mod:`studies.dc_circuit.analysis`: the computation (the cases, ``redesigned_gains``, the
  runs' rows and the AC reference, ``run_cases``). It never imports the report.
* :mod:`studies.dc_circuit.report`: the figure, ``numbers()`` (every number and the table the
  report shows, as template fields) and ``render()``, which fills ``report.md.in`` (the prose,
  a :class:`string.Template`).

``python -m studies.dc_circuit --out DIR`` or ``exuloco study dc-circuit --out DIR`` writes
``dc_circuit_report.md`` with a figure beside it.

Example
-------
>>> [label for label, _ in CASES[:2]]
['defaults', 'excitation 0.1 s']
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from exuloco.io import write_text
from studies import _template
from studies.dc_circuit.analysis import CASES, SCENARIO, redesigned_gains, run_cases

#: the report's names the package re-exports, imported on first use (``__getattr__``): the
#: worker processes' runs leave the report (and matplotlib) unimported
_FROM_REPORT = ("fig_creep", "numbers", "render")

__all__ = [
    "write_report",
    "main",
    "run_cases",
    "redesigned_gains",
    "CASES",
    "SCENARIO",
    *_FROM_REPORT,
]


__getattr__ = _template.lazy_report(__name__, _FROM_REPORT)


def write_report(out) -> Path:
    """Run the sweep and write ``out/dc_circuit_report.md`` with its figure."""
    from studies.dc_circuit.report import render

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    rows, ac = run_cases()
    return write_text(out / "dc_circuit_report.md", render(rows, ac, out, start))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m studies.dc_circuit", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--out", required=True, help="output directory")
    args = parser.parse_args(argv)
    print(write_report(args.out))
    return 0
