"""The sensitivity study's computation: the grid, the shortened base scenario, the sweep
(``run_sweep``, stored in ``sweep/``), and the grids of wear mass, traction and creep read from
its cases (``metrics``, ``peak_creep``) (:mod:`studies.sensitivity`). It never imports the
report (:mod:`studies.sensitivity.report`), nor matplotlib.

Example
-------
>>> GRID, THRESHOLDS, SPEEDS_KMH
(('creep_threshold', 'speed_kmh'), (0.02, 0.04, 0.06), (40, 55, 70))
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from exuloco.defaults import DEFAULT_STEP
from exuloco.inputs.scenario import scenario
from exuloco.sweeps.cases import cut
from exuloco.sweeps.runner import SweepTable, parse_value, sweep

DRIVES = ("dc", "ac")
THRESHOLDS = (0.02, 0.04, 0.06)  # creep_threshold [1]
#: km/h; notch 8 at 30 km/h has no quasi-static start (see the report's limits)
SPEEDS_KMH = (40, 55, 70)
BASE = "dry-wet-polach"
DURATION = 20.0  # s: the preset's wet change stays at 10 s
WET_PHASE = "wet transient"
#: the grid's two parameters: x (the columns, the lines' abscissa) and y (the rows)
GRID = ("creep_threshold", "speed_kmh")


def base_scenario(duration: float = DURATION):
    """dry-wet-polach (wet at 10 s) ended at ``duration``: phases clipped (cases.cut)."""
    return cut(scenario(BASE), duration)


def run_sweep(
    out: Path,
    base,
    xs,
    ys,
    drives=DRIVES,
    client=None,
    workers=None,
    step: float = DEFAULT_STEP,
    progress: bool = True,
    params=None,
    options: dict | None = None,
) -> SweepTable:
    """The sweep of ``base`` over thresholds ``xs`` x speeds ``ys`` [km/h] x ``drives``, stored
    in out/sweep/ (its finished cases read back): ``exuloco.sweeps.runner.sweep``'s table."""
    x, y = GRID
    return sweep(
        base,
        {x: xs, y: ys},
        drive=list(drives),
        client=client,
        out=Path(out) / "sweep",
        progress=progress,
        options={"step": step, **(options or {})},
        workers=workers,
        params=params,
    )


def stored_table(folder: Path) -> SweepTable:
    """The sweep stored in ``folder`` (``sweep.csv`` and ``cases/<case_id>/``), as written:
    nothing is run, and the cases' inputs are not compared with today's (a published sweep
    reads back even after the defaults changed). ``ran`` counts none, ``reused`` all."""
    folder = Path(folder)
    with open(folder / "sweep.csv", encoding="utf-8", newline="") as f:
        rows = [
            {k: None if v == "" else parse_value(v) for k, v in row.items()}
            for row in csv.DictReader(f)
        ]
    for row in rows:  # the text columns stay text
        row["error"] = row["error"] or ""
    order = list(dict.fromkeys(row["case_id"] for row in rows))
    cases, outcomes = [], {}
    for case_id in order:
        case_dir = folder / "cases" / case_id
        inputs = json.loads((case_dir / "case.json").read_text(encoding="utf-8"))
        cases.append(
            SimpleNamespace(
                case_id=case_id,
                overrides=inputs["overrides"],
                drive=inputs["drive"],
                fidelity=inputs["fidelity"],
            )
        )
        if (case_dir / "summary.json").exists():
            summary = json.loads((case_dir / "summary.json").read_text(encoding="utf-8"))
            outcomes[case_id] = {
                "case_id": case_id,
                "status": "ok",
                "error": "",
                "summary": summary,
                "wall_time_s": summary.get("case_wall_time_s", math.nan),
            }
        else:
            error = json.loads((case_dir / "error.json").read_text(encoding="utf-8"))
            outcomes[case_id] = {"status": "failed", "summary": None, **error}
    columns = list(rows[0]) if rows else []
    return SweepTable(rows, cases, outcomes, columns, ran=0, reused=len(cases))


def metrics(table, x: str, y: str, xs, ys, drives=DRIVES, phase: str = WET_PHASE) -> dict:
    """{drive: {"wear_mass_g": (len(ys), len(xs)), "traction_kN": ...}} from the case
    summaries: wear mass summed over the six axles after settling; mean traction of the
    locomotive (six axles) in ``phase``. NaN for a failed case."""
    out = {}
    for drive in drives:
        wear = np.full((len(ys), len(xs)), np.nan)
        traction = np.full_like(wear, np.nan)
        for case in table.cases:
            if case.drive != drive:
                continue
            outcome = table.outcomes[case.case_id]
            if outcome["status"] != "ok":
                continue
            i, j = ys.index(case.overrides[y]), xs.index(case.overrides[x])
            summary = outcome["summary"]
            wear[i, j] = sum(summary["wear_mass_g"])
            window = summary["phases"].get(phase)
            if window is not None:
                traction[i, j] = sum(window["traction_kN_mean"])
        out[drive] = {"wear_mass_g": wear, "traction_kN": traction}
    return out


def peak_creep(table, phase: str) -> dict:
    """{(drive, x, y): highest axle-mean creep [%] in ``phase``} from the tidy rows."""
    out = {}
    for row in table.select(phase=phase, status="ok"):
        key = (row["drive"], row["creep_threshold"], row["speed_kmh"])
        out[key] = max(out.get(key, -np.inf), row["creep_percent_mean"])
    return out
