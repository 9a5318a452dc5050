"""Starting a heavy train: 4,500 t from standstill to 20 km/h at notch 8, and the speed map.

Runs the ``start-dry``, ``start-wet`` and ``start-leaves`` presets (``exuloco.inputs.scenario``: the
modified Davis resistance of 50 x 90 t cars, level track; the run ends at 20 km/h) with each
power circuit on its defaults (its designed creep controller and torque allocation)
and with the paper's controller on three of them (``VARIANTS``), and reports the time and
distance to 20 km/h, the peak and mean tractive effort against the 600 kN starting rating and
the adhesion the rails offer, and the creep and worn rail mass per axle. The start is in
equilibrium: an axle whose share of the request its adhesion cannot hold begins with the
adhesion controller's cut (``exuloco.simulation.run``), so nothing is refused. A start the
divergence guard stops is run again past it (``UNGUARDED_CREEP``) and marked.

The speed-range map (``--map``; 945 runs, 2.5-8 minutes on 2 cores as they are shared, kept
in ``map.json`` beside the report and reused) runs every library condition at every notch
from 0 to 115 km/h for 3 s each with the DC drive's defaults and records whether the run
stays finite within the creep limit.

The package:

* :mod:`studies.start.analysis`: the computation (the starts' rows, ``run_start``, which
  ``starts.json`` stores without their traces; the speed map's cells, ``map.json``). It never
  imports the report.
* :mod:`studies.start.report`: the figures, ``numbers()`` (every number, table and finding
  the report shows, as template fields) and ``render()``, which fills ``report.md.in`` (the
  prose, a :class:`string.Template`).

``python -m studies.start --out DIR [--map]`` or ``exuloco study start --out DIR``
(``studies.start_study`` is the old name of this package, kept as an alias:
``python -m studies.start_study`` runs it too).

Example
-------
>>> SCENARIOS
('start-dry', 'start-wet', 'start-leaves')
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from exuloco.io import write_text
from studies import _template
from studies.start.analysis import (
    DRIVES,
    MAP_DURATION,
    MAP_NOTCHES,
    MAP_SPEEDS_KMH,
    PAPER,
    REFERENCE_RATING,
    SCENARIOS,
    SWING_FROM,
    TARGET_KMH,
    UNGUARDED_CREEP,
    VARIANTS,
    _locomotive,
    adhesion_ceiling,
    map_cells,
    map_conditions,
    run_start,
    run_starts,
    speed_map,
    stored_rows,
)

#: the report's names the package re-exports, imported on first use (``__getattr__``): the
#: worker processes' ``run_start`` leaves the report (and matplotlib) unimported
_FROM_REPORT = (
    "findings",
    "uncertainty_finding",
    "map_failures",
    "fig_starts",
    "fig_map",
    "render",
    "numbers",
)

__all__ = [
    "write_report",
    "main",
    "run_start",
    "run_starts",
    "adhesion_ceiling",
    "speed_map",
    "map_cells",
    "map_conditions",
    "stored_rows",
    "SCENARIOS",
    "DRIVES",
    "VARIANTS",
    "PAPER",
    "REFERENCE_RATING",
    "TARGET_KMH",
    "MAP_SPEEDS_KMH",
    "MAP_NOTCHES",
    "MAP_DURATION",
    "UNGUARDED_CREEP",
    "SWING_FROM",
    *_FROM_REPORT,
]


__getattr__ = _template.lazy_report(__name__, _FROM_REPORT)


def write_report(out, with_map: bool = False, variants=VARIANTS, params: str | None = None) -> Path:
    """Run the starts (and the map with ``with_map``, else reuse ``out/map.json``) and write
    ``out/start_report.md`` with its figures and ``starts.json``; ``params``: a parameter
    set's name or a locomotive file for every start (default the GT46Ace set; the map keeps
    the default)."""
    from studies.start.report import render

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows, start_wall = run_starts(variants, params)
    cells, map_wall = map_cells(out, with_map)
    loco = _locomotive("gt46ace" if params is None else params)
    text = render(rows, out, loco.starting_tractive_effort, loco.name, start_wall, cells, map_wall)
    path = write_text(out / "start_report.md", text)
    write_text(out / "starts.json", json.dumps(stored_rows(rows), indent=1))
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--map", action="store_true", help="compute the speed map (6-8 min)")
    args = parser.parse_args(argv)
    print(write_report(args.out, args.map))
    return 0
