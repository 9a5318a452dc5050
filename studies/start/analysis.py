"""The start study's computation: the starts per circuit (``run_start``, one row each, SI
numbers), the speed map's runs, and the designed gains at standstill the findings quote
(:mod:`studies.start`). It never imports the report (:mod:`studies.start.report`).
"""

from __future__ import annotations

import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from drives.envelope import EnvelopeParameters
from exuloco.io import write_text
from studies.wear.analysis import PAPER_CONTROLLER

SCENARIOS = ("start-dry", "start-wet", "start-leaves")
#: the default locomotive's starting rating [N] (GT46C-ACe, 600 kN); a report on another set
#: uses that set's
REFERENCE_RATING = EnvelopeParameters().starting_tractive_effort
DRIVES = ("dc", "ac", "dc-series", "ac-bogie")
#: (label, drive, simulate options) of the study: each circuit with its own designed creep
#: controller and torque allocation (the defaults, ``drives.slip_gains``), and the
#: paper's controller (gains 20, 200 /s fixed, the request shared equally:
#: ``studies.wear.PAPER_CONTROLLER``) on the series circuit, whose one slow excitation
#: those gains were not made for, on the per-axle AC drive they were made for, and on the
#: per-bogie inverter, whose designed gains are the least like the paper's
PAPER = ", paper controller"  #: the label's suffix of the paper's controller
VARIANTS = tuple((d, d, {}) for d in DRIVES) + tuple(
    (d + PAPER, d, PAPER_CONTROLLER) for d in ("dc-series", "ac", "ac-bogie")
)
TARGET_KMH = 20.0
#: the speed map's grid: km/h and notches, every library condition (the sanded variants too)
MAP_SPEEDS_KMH = (0.0, 5.0, 10.0, 20.0, 45.0, 80.0, 115.0)
MAP_NOTCHES = tuple(range(9))
MAP_DURATION = 3.0


#: the creep guard [1] of the rerun of a start the default guard (``simulate``'s 0.5) stopped:
#: below 1 m/s the creep is a slip velocity per 1 m/s, so 0.5 is a wheel slipping at 0.5 m/s,
#: which a controller may yet bring back; the rerun shows whether it does
UNGUARDED_CREEP = 10.0
#: the effort's swing (``run_start``) is taken from this time on [s]: after the start's cut
SWING_FROM = 10.0


def run_start(
    name: str,
    drive: str,
    label: str | None = None,
    options: dict | None = None,
    duration: float | None = None,
) -> dict:
    """One start (SI numbers for the report). ``options`` are ``simulate`` keywords (here
    ``controller_params`` and ``weight_transfer``, e.g. ``PAPER_CONTROLLER``); ``duration``
    [s] cuts the run shorter (tests).

    A start stopped as diverged is run again with the guard at ``UNGUARDED_CREEP``: the row is
    that run's, with ``diverged`` the first run's message (None when it did not diverge) and
    ``peak_creep`` the largest |creep| of any axle [1]."""
    from exuloco import simulate
    from exuloco.inputs.scenario import scenario
    from exuloco.simulation.run import SimulationDiverged
    from exuloco.sweeps.cases import cut

    sc = scenario(name) if duration is None else cut(scenario(name), duration, 0.0)
    options = dict(options or {})
    diverged = None
    try:
        r = simulate(sc, drive=drive, **options)
    except SimulationDiverged as err:
        diverged = str(err)
        r = simulate(sc, drive=drive, max_creep=UNGUARDED_CREEP, **options)
    drive = label or drive
    t, v = r.t, r["vehicle_speed"]
    force = r["tangential_force"].sum(axis=1)
    reached = bool(v[-1] >= sc.stop_speed * (1 - 1e-9))
    p = r.params
    at_rail = p.gear_ratio / p.wheel_radius  # motor torque [N m] -> force at the rail [N]
    return {
        "scenario": name,
        "drive": drive,
        "reached": reached,
        "diverged": diverged,
        "gains": r.gains,
        "weight_transfer": bool(r.weight_transfer),
        "time": float(t[-1]),
        "distance": float(r["position"][-1, 0]),
        "final_speed": float(v[-1]),
        "peak_effort": float(force.max()),
        "mean_effort": float(force.mean()),
        # the effort's standard deviation once the start transient is over: hunting
        "effort_swing": float(force[t >= min(SWING_FROM, float(t[-1]) / 2)].std()),
        "adhesion_ceiling": adhesion_ceiling(r),
        "resistance_at_rest": sc.resistance.a,
        "peak_creep": float(np.abs(r["creep"]).max()),
        "creep_mean": r["creep"].mean(axis=0).tolist(),
        "axle_effort_mean": r["tangential_force"].mean(axis=0).tolist(),
        # the start per axle [N]: normal force, the command and the motor's torque at the
        # rail, the force the contact carries; and the largest motor torque of the run
        "start_normal_force": r["normal_force"][0].tolist(),
        "start_cut": r["creep_cut"][0].tolist(),
        "start_command": (r["torque_command"][0] * at_rail).tolist(),
        "start_motor": (r["motor_torque"][0] * at_rail).tolist(),
        "start_force": r["tangential_force"][0].tolist(),
        "motor_effort_max": (r["motor_torque"].max(axis=0) * at_rail).tolist(),
        "wear_mass": r.wear_mass(0.0, float(t[-1])).tolist(),
        "wear_mass_t_gamma": _integral(r, "wear_rate_t_gamma").tolist(),
        "wall": float(r.wall_time),
        "t": t[::50].tolist(),
        "v": v[::50].tolist(),
        "effort": force[::50].tolist(),
    }


def adhesion_ceiling(r) -> float:
    """The most the rails can carry at the start [N]: each axle's peak adhesion coefficient
    at standstill on its start condition, at its start wheel load, times its axle load. The
    coefficient's peak falls with slip velocity (Polach's falling friction), so standstill's
    is the largest of the start; with the start's normal forces, the load transfer counts."""
    from contact import hertz_patch, peak_adhesion
    from exuloco.simulation.results import condition_names

    p, names = r.params, condition_names()
    total = 0.0
    for normal, code in zip(r["normal_force"][0], r["friction_code"][0]):
        patch = hertz_patch(
            normal / 2, p.wheel_radius, p.rail_crown_radius, p.youngs_modulus, p.poisson_ratio
        )
        total += peak_adhesion(0.0, names[int(code)], patch)[1] * normal
    return float(total)


def _integral(r, name):
    from exuloco.simulation.results import integrate

    return integrate(r.t, r[name], 0.0, float(r.t[-1]))


def _map_case(args) -> dict:
    from exuloco import simulate
    from exuloco.inputs.scenario import KMH, Scenario, TimeSchedule

    condition, notch, speed_kmh = args
    sc = Scenario(
        "map",
        initial_speed=speed_kmh * KMH,
        duration=MAP_DURATION,
        notch=notch,
        settling_time=0.0,
        friction=TimeSchedule(condition),
        load_force=0.0,
        resistance=_resistance(),
    )
    try:
        r = simulate(sc, drive="dc")
        ok = bool(np.all(np.isfinite(r["tangential_force"])))
        return {
            "condition": condition,
            "notch": notch,
            "speed_kmh": speed_kmh,
            "status": "ok" if ok else "non-finite",
            "max_creep": float(np.abs(r["creep"]).max()),
        }
    except Exception as err:  # noqa: BLE001 - the map records every failure by name
        return {
            "condition": condition,
            "notch": notch,
            "speed_kmh": speed_kmh,
            "status": f"{type(err).__name__}: {err}"[:200],
            "max_creep": float("nan"),
        }


def _resistance():
    from exuloco.inputs.scenario import START_RESISTANCE

    return START_RESISTANCE


def map_conditions() -> list[str]:
    from contact.friction import LIBRARY_NAMES

    return sorted(LIBRARY_NAMES)


def speed_map(workers: int = 2) -> list[dict]:
    cases = [(c, n, s) for c in map_conditions() for n in MAP_NOTCHES for s in MAP_SPEEDS_KMH]
    with ProcessPoolExecutor(workers) as pool:
        return list(pool.map(_map_case, cases, chunksize=8))


def _standstill_gains(drive: str) -> tuple[float, float]:
    """The designed (kp [1], ki [1/s]) of ``drive`` as the chain schedules them at standstill
    at notch 8 (``drives.slip_gains.schedule_factor``, the request the rating's share)."""
    from drives.adhesion_control import CreepControllerParameters
    from drives.slip_gains import DESIGNED_GAINS, schedule_factor
    from exuloco import LocomotiveParameters

    p = LocomotiveParameters()
    gains = DESIGNED_GAINS[drive]
    request = EnvelopeParameters().starting_tractive_effort / 6 * p.wheel_radius / p.gear_ratio
    f = schedule_factor(gains, request, 0.0, CreepControllerParameters().crossover_speed)
    return gains.kp * f, gains.ki * f


def _locomotive(params: str):
    """The parameter set ``params`` names (a set name or a locomotive file)."""
    from exuloco.inputs.parameters import parameter_set

    return parameter_set(params)


def run_starts(variants=VARIANTS, params: str | None = None) -> tuple[list[dict], float]:
    """Every scenario of ``SCENARIOS`` with every variant (``VARIANTS``' (label, drive,
    options)), two at a time; ``params``: a parameter set's name or a locomotive file for
    every start (default the simulation's). Return the rows (``run_start``'s, in scenario then
    variant order) and the wall time of them all [s]."""
    begin = time.perf_counter()
    extra = {} if params is None else {"params": _locomotive(params)}
    jobs = [
        (s, d, label, {**extra, **options}) for s in SCENARIOS for label, d, options in variants
    ]
    with ProcessPoolExecutor(2) as pool:
        rows = list(pool.map(run_start, *zip(*jobs)))
    return rows, time.perf_counter() - begin


def map_cells(out, with_map: bool = False) -> tuple[list[dict] | None, float | None]:
    """The speed map's cells and wall time [s]: computed with ``with_map`` (and saved in
    ``out/map.json``), else read from ``out/map.json``; (None, None) where there is none."""
    map_file = Path(out) / "map.json"
    if with_map:
        t0 = time.perf_counter()
        cells = speed_map()
        map_wall = time.perf_counter() - t0
        write_text(map_file, json.dumps({"wall_s": map_wall, "cells": cells}, indent=1))
        return cells, map_wall
    if map_file.exists():
        saved = json.loads(map_file.read_text())
        return saved["cells"], saved["wall_s"]
    return None, None


#: the keys of a row kept only for the figure (``starts.json`` leaves them out)
TRACES = ("t", "v", "effort")


def stored_rows(rows: list[dict]) -> list[dict]:
    """The rows as ``starts.json`` stores them: without the traces (``TRACES``)."""
    return [{k: v for k, v in r.items() if k not in TRACES} for r in rows]
