"""The wear study's computation: the variants and scenarios, the runs (``run_all``, saved and
reloaded), and the measures the claims read (``settling_time``, ``dominant_frequency``,
``bogie_pitch_frequencies``) (:mod:`studies.wear`). It never imports the report
(:mod:`studies.wear.report`), nor matplotlib: the worker processes that simulate import only
this module.

Example
-------
>>> DEFAULT_VARIANTS[:3]
('dc', 'ac', 'dc-common')
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from exuloco import simulate
from exuloco.defaults import DEFAULT_STEP
from exuloco.inputs.parameters import HIGH_ROD_SET, parameter_set
from exuloco.inputs.scenario import scenario
from exuloco.simulation.results import Results

DRIVES = ("dc", "ac")
#: run variants: label -> (drive, slip control, simulate options). Every circuit runs its own
#: designed creep controller and torque allocation (``drives.slip_gains``) unless
#: the label says "paper": the paper's controller gains (20, 200 /s) and no allocation by
#: axle load, the paper's own set-up. "dc": the paper's fixed-field DC motor with a current
#: loop per axle; "ac": an inverter per axle; "dc-common": the per-axle DC drive with the
#: worst axle's cut on all six (the earlier approximation of one main generator);
#: "dc-series": six series motors on one main alternator, the DC locomotive's circuit itself
#: (its one excitation is the slip-control actuator); "ac-bogie": an inverter per bogie,
#: three induction motors on its voltage and frequency
PAPER_CONTROLLER = {"controller_params": {"gains": "paper"}, "weight_transfer": False}
#: the rod at the bogie frame's mass centre (the default until 2026-12): the leading axles
#: lose 68 kN at 45 km/h and reach the creep threshold on Polach's wet rail, so the rows
#: "-high-rod" show the circuits where their creep loops act
HIGH_ROD = {"params": parameter_set(HIGH_ROD_SET)}


def high_rod(params):
    """``params`` with its traction rod at the bogie frame's mass centre (as ``HIGH_ROD_SET``
    for the GT46C-ACe): the variant of another locomotive whose leading axles slip."""
    return params.replace(
        name=f"{params.name}-high-rod", traction_rod_height=params.bogie_cg_height
    )


VARIANTS = {
    "dc": ("dc", "axle", {}),
    "ac": ("ac", "axle", {}),
    "dc-common": ("dc", "common", {}),
    "dc-series": ("dc-series", None, {}),
    "ac-bogie": ("ac-bogie", None, {}),
    "ac-paper": ("ac", "axle", PAPER_CONTROLLER),
    "dc-series-paper": ("dc-series", None, PAPER_CONTROLLER),
    "dc-series-high-rod": ("dc-series", None, HIGH_ROD),
    "ac-bogie-high-rod": ("ac-bogie", None, HIGH_ROD),
    "dc-series-paper-high-rod": ("dc-series", None, {**PAPER_CONTROLLER, **HIGH_ROD}),
}
DEFAULT_VARIANTS = (
    "dc",
    "ac",
    "dc-common",
    "dc-series",
    "ac-bogie",
    "ac-paper",
    "dc-series-paper",
    "dc-series-high-rod",
    "ac-bogie-high-rod",
    "dc-series-paper-high-rod",
)
#: main comparison: Polach's wet set (it reaches the 4 % limit as the paper's DC model does);
#: the paper's own Table 3 wet set as a check of what that set does
SCENARIOS = ("dry-wet-polach", "dry-wet-dry-polach", "dry-wet-dry")

#: the paper's Table 4 (per contact): (mean, std) of wear index [N/mm^2] and wear rate [g/s]
PAPER_TABLE4 = {
    "dc": {
        "dry steady": ((1.1, 0.3), (0.61, 0.17)),
        "wet transient": ((13.0, 0.1), (2.08, 0.16)),
        "wet steady": ((0.2, 0.02), (0.032, 0.003)),
    },
    "ac": {
        "dry steady": ((1.0, 0.5), (0.55, 0.28)),
        "wet transient": ((8.8, 3.1), (1.41, 0.49)),
        "wet steady": ((0.9, 0.3), (0.14, 0.048)),
    },
}
PAPER_TRACTION_WET_KN = {"dc": 48.5, "ac": 57.4}  # per axle, wet steady (paper section 3)
PAPER_WET_DRY_PEAK = {"dc": 7.8, "ac": 22.8}  # N/mm^2 right after wet -> dry
PAPER_BOGIE_PITCH_HZ = 3.55


def _run_case(
    name: str, variant: str, step: float, folder: str, params: str | None = None
) -> tuple[float, float]:
    """Simulate one case and save it (in a worker process); return (wall, solver wall) [s].
    ``params``: a parameter set's name or a locomotive file for the variants that do not name
    their own (the ``-high-rod`` rows keep theirs)."""
    t0 = time.perf_counter()
    drive, slip_control, options = VARIANTS[variant]
    if params is not None:  # the -high-rod rows: that locomotive with its rod raised so
        mine = parameter_set(params)
        options = dict(options, params=high_rod(mine) if "params" in options else mine)
    r = simulate(scenario(name), drive=drive, step=step, slip_control=slip_control, **options)
    r.save(folder)
    return time.perf_counter() - t0, r.wall_time


def run_all(
    out: Path,
    drives=DEFAULT_VARIANTS,
    scenarios=SCENARIOS,
    step: float = DEFAULT_STEP,
    log=print,
    reuse: bool = False,
    workers: int | None = None,
    params: str | None = None,
) -> dict:
    """Simulate every (scenario, variant) in ``workers`` processes (default: one per core) and
    save each under out/runs/<scenario>-<variant>/; return {(scenario, variant): Results}.
    ``drives`` are keys of ``VARIANTS`` ("dc", "ac", "dc-common").

    With ``reuse`` a run already saved there (complete: its summary.json exists) is loaded
    instead of simulated again."""
    cases = [
        (name, drive, out / "runs" / f"{name}-{drive}") for name in scenarios for drive in drives
    ]
    todo = [c for c in cases if not (reuse and (c[2] / "summary.json").exists())]
    for name, drive, folder in cases:
        if (name, drive, folder) not in todo:
            log(f"{name:>20s} {drive.upper()}: reused {folder}")
    workers = max(1, min(workers or os.cpu_count() or 1, len(todo) or 1))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {
            pool.submit(_run_case, name, drive, step, str(folder), params): (name, drive)
            for name, drive, folder in todo
        }
        for future in as_completed(futures):
            name, drive = futures[future]
            wall, solver = future.result()
            log(
                f"{name:>20s} {drive.upper()}: {scenario(name).duration:g} s simulated in "
                f"{wall:.1f} s (solver {solver:.1f} s)"
            )
    runs = {}
    for name, drive, folder in cases:
        runs[(name, drive)] = Results.load(folder)
        runs[(name, drive)].reused = (name, drive, folder) not in todo
    return runs


def stored_runs(out: Path, drives=DEFAULT_VARIANTS, scenarios=SCENARIOS) -> dict:
    """The runs a study saved under out/runs/<scenario>-<variant>/, loaded (none simulated:
    a missing one raises): {(scenario, variant): Results}, each marked as not reused, as
    they were when the report was written."""
    runs = {}
    for name in scenarios:
        for drive in drives:
            runs[(name, drive)] = Results.load(Path(out) / "runs" / f"{name}-{drive}")
            runs[(name, drive)].reused = False
    return runs


# ---------------------------------------------------------------------------------------------
# the measures the paper's claims are checked with
# ---------------------------------------------------------------------------------------------
def settling_time(r, t_change: float, t_end: float, band: float = 0.02) -> float:
    """Time after ``t_change`` [s] from which the total traction stays within ``band`` of its
    mean over the last 5 s before ``t_end`` (np.inf if it never settles)."""
    total = r["tangential_force"].sum(axis=1)
    final = total[r.window(t_end - 5.0, t_end)].mean()
    inside = r.window(t_change, t_end)
    t, y = r.t[inside], total[inside]
    outside = np.flatnonzero(np.abs(y - final) > band * abs(final))
    if len(outside) == 0:
        return 0.0
    if outside[-1] == len(y) - 1:
        return float("inf")
    return float(t[outside[-1] + 1] - t_change)


def dominant_frequency(r, window: tuple, axle: int = 0, low_hz: float = 0.5) -> float:
    """Frequency [Hz] of the largest spectral peak of one axle's tangential force above low_hz."""
    # exuloco.plotting.results holds the spectrum beside the figures (it imports matplotlib):
    # imported here, on the first measure, not with the module
    from exuloco.plotting.results import spectrum

    f, amp = spectrum(r.t, r["tangential_force"][:, axle], window)
    keep = f >= low_hz
    return float(f[keep][np.argmax(amp[keep])])


def bogie_pitch_frequencies(params) -> dict:
    """Undamped bogie pitch mode frequencies [Hz] of the model at rest, by label."""
    from exuloco.locomotive.model import build_locomotive, modes

    model = build_locomotive(params, friction="dry", torque=0.0, initial_speed=12.5)
    return {
        m["label"]: m["frequency"]
        for m in modes(model)
        if "pitch" in m["label"] and "bogie" in m["label"]
    }
