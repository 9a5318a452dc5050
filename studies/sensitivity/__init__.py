"""Sensitivity of rail wear and traction to the creep threshold and the speed, AC against DC.

A ``exuloco.sweeps.runner`` over a creep_threshold x speed_kmh grid for both drives on the dry -> wet
(Polach) scenario, cut short so the default grid runs in minutes on 2 cores. Draws heat maps
of the wear mass and of the mean traction in the wet transient over the two parameters (DC and
AC side by side, one colour scale), line plots of both against the threshold (AC solid, DC
dashed, one colour per speed), and writes ``sensitivity_report.md`` with the PNGs beside it
and the tidy table in ``sweep/sweep.csv``.

The package:

* :mod:`studies.sensitivity.analysis`: the computation (the grid and its base scenario, the
  sweep, ``run_sweep``, stored in ``sweep/`` and read back by ``stored_table``; the grids of
  wear mass, traction and creep, ``metrics`` and ``peak_creep``). It never imports the
  report.
* :mod:`studies.sensitivity.report`: the figures, ``numbers()`` (every number, table and
  remark the report shows, as template fields) and ``render()``, which fills
  ``report.md.in`` (the prose, a :class:`string.Template`).

Run: ``python -m studies.sensitivity --out DIR [--duration S] [--workers N | --scheduler
ADDR]`` or ``exuloco study sensitivity --out DIR``. A rerun into the same folder reuses the
finished cases.

Example
-------
>>> base_scenario().duration
20.0
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from exuloco.defaults import DEFAULT_STEP
from exuloco.io import write_text
from studies import _template
from studies.sensitivity.analysis import (
    BASE,
    DRIVES,
    DURATION,
    GRID,
    SPEEDS_KMH,
    THRESHOLDS,
    WET_PHASE,
    base_scenario,
    metrics,
    peak_creep,
    run_sweep,
    stored_table,
)

#: the report's names the package re-exports, imported on first use (``__getattr__``):
#: importing the package leaves the report (and matplotlib) unimported
_FROM_REPORT = (
    "LABELS",
    "COLOURS",
    "plot_heatmaps",
    "plot_lines",
    "figures",
    "numbers",
    "render",
)

__all__ = [
    "write_report",
    "main",
    "base_scenario",
    "run_sweep",
    "stored_table",
    "metrics",
    "peak_creep",
    "DRIVES",
    "THRESHOLDS",
    "SPEEDS_KMH",
    "BASE",
    "DURATION",
    "WET_PHASE",
    "GRID",
    *_FROM_REPORT,
]


__getattr__ = _template.lazy_report(__name__, _FROM_REPORT)


def write_report(
    out_dir,
    duration: float = DURATION,
    thresholds=THRESHOLDS,
    speeds_kmh=SPEEDS_KMH,
    drives=DRIVES,
    client=None,
    workers=None,
    step: float = DEFAULT_STEP,
    progress: bool = True,
    base=None,
    phase: str = WET_PHASE,
    params=None,
    options: dict | None = None,
) -> Path:
    """Run the sweep (reusing finished cases in out_dir/sweep) and write the report.

    ``base`` (default: ``base_scenario(duration)``) and ``phase`` (the traction window) let a
    test use a short scenario of its own; ``params``: a parameter set (name) other than the
    default; ``options``: more sweep options (``exuloco.sweeps.cases.OPTION_NAMES``)."""
    from studies.sensitivity.report import render

    out = Path(out_dir)
    xs, ys = [float(v) for v in thresholds], [v for v in speeds_kmh]
    swept = base_scenario(duration) if base is None else base
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    table = run_sweep(out, swept, xs, ys, drives, client, workers, step, progress, params, options)
    wall = time.perf_counter() - t0
    text = render(table, out, xs, ys, drives, base, phase, step, wall, load, duration)
    return write_text(out / "sensitivity_report.md", text)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument(
        "--duration",
        type=float,
        default=DURATION,
        help=f"simulated seconds per case (default {DURATION:g})",
    )
    parser.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    parser.add_argument("--scheduler", help="Dask scheduler address tcp://HOST:PORT")
    parser.add_argument(
        "--step-ms",
        type=float,
        default=DEFAULT_STEP * 1e3,
        help="mechanical step [ms] (default %(default)s)",
    )
    args = parser.parse_args(argv)
    os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
    os.environ.setdefault("EXUDYN_NO_USER_SETTINGS", "1")
    print(
        write_report(
            args.out,
            duration=args.duration,
            client=args.scheduler,
            workers=args.workers,
            step=args.step_ms / 1e3,
        )
    )
    return 0
