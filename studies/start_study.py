"""Starting a heavy train: 4,500 t from standstill to 20 km/h at notch 8, and the speed map.

Runs the ``start-dry``, ``start-wet`` and ``start-leaves`` presets (``exuloco.scenario``: the
modified Davis resistance of 50 x 90 t cars, level track; the run ends at 20 km/h) with each
power circuit and reports the time and distance to 20 km/h, the peak and mean tractive
effort against the 600 kN starting rating, and the creep and worn rail mass per axle. The
start is in equilibrium: an axle whose share of the request its adhesion cannot hold begins
with the adhesion controller's cut (``exuloco.simulation``), so nothing is refused.

The speed-range map (``--map``; about 6-8 minutes on 2 cores, kept in ``map.json`` beside
the report and reused) runs every library condition at every notch from 0 to 115 km/h for
3 s each and records whether the run stays finite within the creep limit.

``python -m studies.start_study --out DIR [--map]`` or ``exuloco study start --out DIR``.

Example
-------
>>> SCENARIOS
('start-dry', 'start-wet', 'start-leaves')
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drives.envelope import EnvelopeParameters  # noqa: E402
from exuloco.io import save_figure, write_text  # noqa: E402

SCENARIOS = ("start-dry", "start-wet", "start-leaves")
DRIVES = ("dc", "ac", "dc-series", "ac-bogie")
#: the threshold law's gains for the series circuit's one slow actuator (the main alternator's
#: excitation, 0.3 s): a tenth of the paper's per-axle tuning (assumed; proportional 2-5 and
#: integral 5-20 /s all start the train alike, docs/reports/start)
SLOW_GAINS = {"proportional_gain": 5.0, "integral_gain": 20.0}
#: (label, drive, controller_params) of the study
VARIANTS = tuple((d, d, {}) for d in DRIVES) + (("dc-series, slow gains", "dc-series",
                                                   SLOW_GAINS),)
TARGET_KMH = 20.0
#: the speed map's grid: km/h and notches, every library condition (the sanded variants too)
MAP_SPEEDS_KMH = (0.0, 5.0, 10.0, 20.0, 45.0, 80.0, 115.0)
MAP_NOTCHES = tuple(range(9))
MAP_DURATION = 3.0


def run_start(name: str, drive: str, label: str | None = None,
              controller_params: dict | None = None, duration: float | None = None) -> dict:
    """One start (SI numbers for the report); ``duration`` cuts it shorter (tests)."""
    from exuloco import simulate
    from exuloco.cases import cut
    from exuloco.scenario import scenario
    sc = scenario(name) if duration is None else cut(scenario(name), duration, 0.0)
    r = simulate(sc, drive=drive, controller_params=controller_params)
    drive = label or drive
    t, v = r.t, r["vehicle_speed"]
    force = r["tangential_force"].sum(axis=1)
    reached = bool(v[-1] >= sc.stop_speed * (1 - 1e-9))
    return {"scenario": name, "drive": drive, "reached": reached,
            "time": float(t[-1]), "distance": float(r["position"][-1, 0]),
            "final_speed": float(v[-1]),
            "peak_effort": float(force.max()), "mean_effort": float(force.mean()),
            "creep_mean": r["creep"].mean(axis=0).tolist(),
            "wear_mass": r.wear_mass(0.0, float(t[-1])).tolist(),
            "wear_mass_t_gamma": _integral(r, "wear_rate_t_gamma").tolist(),
            "wall": float(r.wall_time), "t": t[::50].tolist(), "v": v[::50].tolist(),
            "effort": force[::50].tolist()}


def _integral(r, name):
    from exuloco.results import integrate
    return integrate(r.t, r[name], 0.0, float(r.t[-1]))


def _map_case(args) -> dict:
    from exuloco import simulate
    from exuloco.scenario import KMH, Scenario, TimeSchedule
    condition, notch, speed_kmh = args
    sc = Scenario("map", initial_speed=speed_kmh * KMH, duration=MAP_DURATION, notch=notch,
                  settling_time=0.0, friction=TimeSchedule(condition), load_force=0.0,
                  resistance=_resistance())
    try:
        r = simulate(sc, drive="dc")
        ok = bool(np.all(np.isfinite(r["tangential_force"])))
        return {"condition": condition, "notch": notch, "speed_kmh": speed_kmh,
                "status": "ok" if ok else "non-finite", "max_creep": float(np.abs(r["creep"]).max())}
    except Exception as err:  # noqa: BLE001 - the map records every failure by name
        return {"condition": condition, "notch": notch, "speed_kmh": speed_kmh,
                "status": f"{type(err).__name__}: {err}"[:200], "max_creep": float("nan")}


def _resistance():
    from exuloco.scenario import START_RESISTANCE
    return START_RESISTANCE


def map_conditions() -> list[str]:
    from contact.friction import LIBRARY_NAMES
    return sorted(LIBRARY_NAMES)


def speed_map(workers: int = 2) -> list[dict]:
    cases = [(c, n, s) for c in map_conditions() for n in MAP_NOTCHES for s in MAP_SPEEDS_KMH]
    with ProcessPoolExecutor(workers) as pool:
        return list(pool.map(_map_case, cases, chunksize=8))


def fig_starts(rows: list[dict], out: Path) -> Path:
    fig, axes = plt.subplots(2, len(SCENARIOS), figsize=(13, 6.5), sharex="col")
    for j, name in enumerate(SCENARIOS):
        for r in (r for r in rows if r["scenario"] == name):
            axes[0, j].plot(r["t"], np.asarray(r["v"]) * 3.6, label=r["drive"])
            axes[1, j].plot(r["t"], np.asarray(r["effort"]) / 1e3, label=r["drive"])
        axes[0, j].set_title(name)
        axes[1, j].axhline(EnvelopeParameters().starting_tractive_effort / 1e3, color="k", ls=":", lw=1,
                           label="starting rating")
        axes[1, j].set_xlabel("time [s]")
    axes[0, 0].set_ylabel("speed [km/h]")
    axes[1, 0].set_ylabel("tractive effort at the rail [kN]")
    axes[0, 0].legend(fontsize=8)
    axes[1, 0].legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, out / "start_speed_effort.png")


def fig_map(cells: list[dict], out: Path) -> Path:
    conds = map_conditions()
    fig, axes = plt.subplots(3, (len(conds) + 2) // 3, figsize=(13, 8), sharex=True, sharey=True)
    for ax, cond in zip(axes.flat, conds):
        grid = np.zeros((len(MAP_NOTCHES), len(MAP_SPEEDS_KMH)))
        for c in cells:
            if c["condition"] == cond:
                grid[c["notch"], MAP_SPEEDS_KMH.index(c["speed_kmh"])] = c["status"] == "ok"
        ax.imshow(grid, origin="lower", cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
        ax.set_title(cond, fontsize=9)
        ax.set_xticks(range(len(MAP_SPEEDS_KMH)), [f"{s:g}" for s in MAP_SPEEDS_KMH], fontsize=7)
        ax.set_yticks(range(0, 9, 2))
    for ax in list(axes.flat)[len(conds):]:
        ax.axis("off")
    fig.supxlabel("start speed [km/h]")
    fig.supylabel("notch")
    fig.suptitle("runs without divergence (green) by condition, notch and speed, "
                 f"{MAP_DURATION:g} s each, DC")
    fig.tight_layout()
    return save_figure(fig, out / "speed_map.png")


def findings(rows: list[dict]) -> list[str]:
    """The report's findings, with the numbers of ``rows``."""
    get = {(r["scenario"], r["drive"]): r for r in rows}
    out = []
    dry, wet = get.get(("start-dry", "dc")), get.get(("start-wet", "dc"))
    if dry and wet:
        out.append(
            f"- **Adhesion, not the 600 kN rating, limits every start.** Dry rail: "
            f"{dry['mean_effort'] / 1e3:.0f} kN mean ({dry['mean_effort'] / 600e3:.0%} of the "
            f"rating), 20 km/h after {dry['time']:.0f} s and {dry['distance']:.0f} m; Polach's "
            f"wet set: {wet['mean_effort'] / 1e3:.0f} kN, {wet['time']:.0f} s. The leading axle of "
            "each bogie is unloaded by the traction (load transfer, no compensation in the "
            "paper's geometry) and runs capped at the 4 % threshold from the first step.")
    bogie = get.get(("start-dry", "ac-bogie"))
    if bogie and dry:
        out.append(
            f"- **An inverter per bogie starts faster on dry rail** ({bogie['time']:.0f} s, "
            f"{bogie['mean_effort'] / 1e3:.0f} kN mean): on one stator frequency an axle that "
            "speeds up sees less slip frequency and so less torque, so the unloaded leading "
            "axle sheds torque to the loaded trailing ones without a cut (mean creep above); "
            "on Polach's wet set every axle sits at the adhesion limit and the per-axle drives "
            "do as well.")
    series = get.get(("start-dry", "dc-series"))
    if series:
        out.append(
            f"- **The DC series circuit does not start the train with the paper's threshold "
            f"law** (dry: {series['final_speed'] * 3.6:.1f} km/h after {series['time']:.0f} s, "
            f"{series['mean_effort'] / 1e3:.0f} kN mean). Its one actuator is the main "
            "alternator's excitation (time constant 0.3 s, assumed): the worst axle's cut acts "
            "on all six motors, the integrator winds up while the excitation lags, the effort "
            "collapses to zero and is restored at 0.2 /s, and the cycle repeats (the effort "
            "trace above). This is the same mismatch of a fast law and a slow actuator that made "
            "the DC circuit hunt at 45 km/h (docs/reports/dc_circuit). It is a finding about the "
            "controller on this circuit, not a claim about DC locomotives.")
    slow = get.get(("start-dry", "dc-series, slow gains"))
    slow_wet = get.get(("start-wet", "dc-series, slow gains"))
    if slow and slow_wet and dry:
        reached = "reaches" if slow_wet["reached"] else "nearly reaches"
        out.append(
            f"- **With gains for its slow actuator the series circuit starts the train.** At a "
            f"tenth of the paper's gains (proportional 5, integral 20 /s; assumed: the three "
            "tried, proportional 2-5 and integral 5-20 /s, all reach 20 km/h on dry rail in "
            f"90-91 s) it reaches 20 km/h in {slow['time']:.0f} s on dry rail "
            f"({slow['mean_effort'] / 1e3:.0f} kN mean, against {dry['mean_effort'] / 1e3:.0f} "
            f"kN for the per-axle drives) and {reached} it on the wet set in "
            f"{slow_wet['time']:.0f} s ({slow_wet['mean_effort'] / 1e3:.0f} kN): the one "
            "excitation holds the worst axle at the threshold, so the loaded axles carry less "
            "than they could. An individual axle cut (per-axle drives, or the per-bogie "
            "inverter's natural sharing) is worth about a quarter of the starting effort here.")
    leaves_ac, leaves_dc = get.get(("start-leaves", "ac")), get.get(("start-leaves", "dc"))
    if leaves_ac and leaves_dc:
        out.append(
            f"- **On the leaf patch the train barely moves** (mu0 0.05: at most about 60 kN at "
            f"the rail against 45 kN of resistance). AC holds {leaves_ac['mean_effort'] / 1e3:.0f} "
            f"kN and creeps to {leaves_ac['final_speed'] * 3.6:.2f} km/h in "
            f"{leaves_ac['time']:.0f} s; DC's threshold law hunts (the bogies' axles in phase: "
            "the bogies' longitudinal mode on their traction rods, which Table 1 leaves "
            "undamped but for the creep, and the creep no longer damps past the peak) "
            f"and averages {leaves_dc['mean_effort'] / 1e3:.0f} kN, "
            "below the resistance: the train stays. Sanding (`simulate(sanding=True)`) has no "
            "leaf variant yet (no measured sanded-leaf level is public).")
    out.append(
        "- **Wear at low speed: the paper's law and T-gamma disagree by two orders of "
        "magnitude.** The paper's k0 x index is a rate per second calibrated while running; "
        "at a start the contact moves only V dt along the rail, which the T-gamma rate counts "
        "(floored at the creep law's 1 m/s, so a spinning wheel wears the rail it stands on). "
        "Both are shown; the T-gamma figure is the physically scaled one at low speed.")
    return out


def write_report(out, with_map: bool = False, variants=VARIANTS) -> Path:
    """Run the starts (and the map with ``with_map``, else reuse ``out/map.json``) and write
    ``out/start_report.md`` with its figures."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    begin = time.perf_counter()
    jobs = [(s, d, label, params) for s in SCENARIOS for label, d, params in variants]
    with ProcessPoolExecutor(2) as pool:
        rows = list(pool.map(run_start, *zip(*jobs)))
    start_wall = time.perf_counter() - begin
    map_file = out / "map.json"
    cells, map_wall = None, None
    if with_map:
        t0 = time.perf_counter()
        cells = speed_map()
        map_wall = time.perf_counter() - t0
        write_text(map_file, json.dumps({"wall_s": map_wall, "cells": cells}, indent=1))
    elif map_file.exists():
        saved = json.loads(map_file.read_text())
        cells, map_wall = saved["cells"], saved["wall_s"]
    starting = EnvelopeParameters().starting_tractive_effort
    lines = ["# Starting a 4,500 t train from standstill", "",
             f"Generated by `python -m studies.start_study` (the starts in {start_wall:.0f} s "
             "on 2 cores). Presets `start-dry`, `start-wet` (Polach's wet set) and "
             "`start-leaves` (the train stands on a 100 m leaf patch, dry beyond): notch 8 from "
             "rest, 4,500 t of 90 t cars with the modified Davis resistance (45.3 kN at rest, "
             "AAR RP-548 in Szanto's metric form), level track; each run ends at 20 km/h or at "
             "its duration. The start is the quasi-static equilibrium of the request with each "
             "axle capped at the controller's threshold creep (the paper's threshold law, "
             "4 %): traction unloads the leading axle of each bogie by about 140 kN at this "
             "effort, so those axles begin with a cut of 60-70 %.", "",
             f"![speed and effort](start_speed_effort.png)", "",
             "| scenario | drive | reaches 20 km/h | time [s] | distance [m] | peak effort [kN] "
             "| mean effort [kN] | of the 600 kN rating | mean creep per axle [%] | worn rail "
             "mass per axle, paper k0 [g] | the same, T-gamma [g] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        reached = "yes" if r["reached"] else f"no: {r['final_speed'] * 3.6:.2f} km/h"
        lines.append(
            f"| {r['scenario']} | {r['drive']} | {reached} | {r['time']:.1f} | "
            f"{r['distance']:.1f} | {r['peak_effort'] / 1e3:.0f} | {r['mean_effort'] / 1e3:.0f} "
            f"| {r['mean_effort'] / starting:.2f} | "
            + ", ".join(f"{100 * c:.2f}" for c in r["creep_mean"]) + " | "
            + ", ".join(f"{1e3 * m:.1f}" for m in r["wear_mass"]) + " | "
            + ", ".join(f"{1e3 * m:.1f}" for m in r["wear_mass_t_gamma"]) + " |")
    lines += ["", "## Findings", ""] + findings(rows)
    lines += ["", "Solver wall time per run (two runs at a time on 2 cores; the real-time factor "
              "alone is in `benchmarks/bench_start.py`): " + ", ".join(
        f"{r['scenario']} {r['drive']} {r['wall']:.1f} s ({r['wall'] / r['time']:.3f} of real "
        "time)" for r in rows) + ".", ""]
    if cells is not None:
        bad = [c for c in cells if c["status"] != "ok"]
        fig_map(cells, out)
        lines += ["## The speed map", "",
                  f"{len(cells)} runs (every library condition, the sanded variants included, "
                  f"notches 0-8, {', '.join(f'{s:g}' for s in MAP_SPEEDS_KMH)} km/h, "
                  f"{MAP_DURATION:g} s each, DC drive, the start train) in {map_wall:.0f} s: "
                  f"{len(cells) - len(bad)} ran without divergence, {len(bad)} did not.", "",
                  "![speed map](speed_map.png)", ""]
        for c in bad[:40]:
            lines.append(f"- {c['condition']}, notch {c['notch']}, {c['speed_kmh']:g} km/h: "
                         f"{c['status']}")
    else:
        lines += ["The speed map was not computed (`--map`)."]
    path = out / "start_report.md"
    write_text(path, "\n".join(lines) + "\n")
    write_text(out / "starts.json", json.dumps(
        [{k: v for k, v in r.items() if k not in ("t", "v", "effort")} for r in rows], indent=1))
    fig_starts(rows, out)
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--map", action="store_true", help="compute the speed map (6-8 min)")
    args = parser.parse_args(argv)
    print(write_report(args.out, args.map))
    return 0


if __name__ == "__main__":
    sys.exit(main())
