"""Traction against wear: every adhesion controller on dry-wet-dry, and the wear-aware front.

Runs each controller of ``drives.adhesion_control`` (``CASES``) on ``dry-wet-dry-polach`` and
``dry-wet-dry`` (Polach's and the paper's wet sets) with the AC and the DC drive, measures
traction, adhesion utilisation, slip energy, wear mass, slip events and the wet-to-dry
recovery, draws the traction-against-wear plane beside the steady frontier that a creep set
point reaches on the contact model, sweeps the wear-aware controller's weight on Dask
(``exuloco.sweep``) to trace the achievable front, and finds with scipy the weight that meets
the threshold controller's traction with the least wear. ``exuloco study control --out DIR``
writes ``control_report.md``, its figures and ``summary.json`` (one entry per run).

Example
-------
>>> [name for name, _ in CASES][:3]
['threshold', 'pi', 'readhesion']
"""
from __future__ import annotations

import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

from contact import hertz_patch, peak_adhesion, polach_force  # noqa: E402
from contact.wear import paper_wear_rate, wear_index  # noqa: E402
from exuloco.io import save_figure, write_text  # noqa: E402
from exuloco.results import condition_names  # noqa: E402

SCENARIOS = ("dry-wet-dry-polach", "dry-wet-dry")
DRIVES = ("ac", "dc")
#: (controller, parameter overrides) of the comparison; "+ weight transfer" entries run the
#: threshold law with the weight-transfer feedforward (each axle's request by its load)
CASES = (("threshold", {}), ("pi", {"set_point": 0.03}), ("readhesion", {}),
         ("fuzzy", {}), ("observer", {}), ("peak-seeking", {}),
         ("wear-aware", {"wear_weight": 10.0}), ("threshold + weight transfer", {}),
         ("threshold + sanding", {}))
WEIGHT_TRANSFER = " + weight transfer"
SANDING = " + sanding"
WEIGHTS = (1.0, 3.0, 6.0, 10.0, 15.0, 25.0)   #: wear-aware weights of the front
SLIP_EVENT_CREEP = 0.045                        #: an upward crossing counts as a slip event
WET_WINDOW = (14.0, 20.0)                       #: the wet points of the plane [s]


def metrics(r) -> dict:
    """The report's numbers of one run (SI inside, units in the keys)."""
    p = r.params
    settled = r.window(r.scenario.settling_time, r.t[-1] + 1.0)
    force = r["tangential_force"]
    total = force.sum(axis=1)
    speed = r["vehicle_speed"]
    # adhesion available: each axle's peak adhesion on its condition at its normal force
    patch = hertz_patch(p.static_axle_load / 2, p.wheel_radius, p.rail_crown_radius,
                        p.youngs_modulus, p.poisson_ratio)
    v = float(speed[settled].mean())
    mu_peak = np.array([peak_adhesion(v, name, patch)[1] for name in condition_names()])
    available = (mu_peak[np.asarray(r["friction_code"], int)] * r["normal_force"]).sum(axis=1)
    slip_power = (force * r["creep"] * speed[:, None]).sum(axis=1)
    creep = r["creep"][settled]
    events = int(np.sum((creep[1:] > SLIP_EVENT_CREEP) & (creep[:-1] <= SLIP_EVENT_CREEP)))
    from studies.wear_study import settling_time
    wet = r.window(*WET_WINDOW)
    return {"traction_kN_mean": float(total[settled].mean() / 1e3),
            "wear_mass_g": float(r.wear_mass().sum() * 1e3),
            "adhesion_utilisation": float(total[settled].mean() / available[settled].mean()),
            "slip_energy_kJ": float(np.trapezoid(slip_power[settled], r.t[settled]) / 1e3),
            "slip_events": events,
            "recovery_s": settling_time(r, 20.0, float(r.t[-1])),
            "wet_traction_kN": float(total[wet].mean() / 1e3),
            "wet_wear_rate_g_s": float(r["wear_rate"][wet].sum(axis=1).mean() * 1e3),
            "wet_normal_force": r["normal_force"][wet].mean(axis=0).tolist(),
            "wet_request": float(r["torque_request"][wet].mean() * p.gear_ratio / p.wheel_radius),
            "wall_time_s": float(r.wall_time)}


def _run(scenario_name: str, drive: str, controller: str, params: dict) -> dict:
    from exuloco import simulate
    from exuloco.scenario import scenario
    law = controller.replace(WEIGHT_TRANSFER, "").replace(SANDING, "")
    r = simulate(scenario(scenario_name), drive=drive, controller=law,
                 controller_params=params, weight_transfer=controller.endswith(WEIGHT_TRANSFER),
                 sanding=controller.endswith(SANDING))
    out = metrics(r)
    out.update(controller=controller, params=params, scenario=scenario_name, drive=drive)
    return out


def run_cases(workers: int | None = None, scenarios=SCENARIOS, drives=DRIVES,
              cases=CASES) -> list[dict]:
    """Every (scenario, drive, controller) run in parallel processes."""
    jobs = [(s, d, c, p) for s in scenarios for d in drives for c, p in cases]
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
        return list(pool.map(_run, *zip(*jobs)))


def weight_front(weights=WEIGHTS, scenario_name: str = SCENARIOS[0], drive: str = "ac",
                 client=None) -> list[dict]:
    """The wear-aware controller over ``weights`` on Dask (``exuloco.sweep``): per weight the
    locomotive's mean traction after settling [kN] and its wear mass [g]."""
    from exuloco import sweep
    table = sweep(scenario_name, [{"controller": "wear-aware", "controller.wear_weight": w}
                                  for w in weights], drive=drive, client=client)
    out = []
    for w in weights:
        rows = [row for row in table.rows if row["controller.wear_weight"] == w]
        by_phase = {}
        for row in rows:
            by_phase.setdefault(row["phase"], []).append(row)
        span = sum(ph[0]["t_end_s"] - ph[0]["t_start_s"] for ph in by_phase.values())
        traction = sum(sum(x["traction_kN_mean"] for x in ph) * (ph[0]["t_end_s"]
                       - ph[0]["t_start_s"]) for ph in by_phase.values()) / span
        # each row carries its axle's wear mass after settling (the same in every phase)
        first = next(iter(by_phase.values()))
        out.append({"weight": w, "traction_kN_mean": traction,
                    "wear_mass_g": sum(x["wear_mass_g"] for x in first)})
    return out


def frontier(run: dict, condition: str = "polach-wet", creeps=None) -> tuple:
    """(traction [kN], wear rate [g/s]) of a creep cap s on the contact model at the wet
    window's normal forces and request: each axle at min(the creep carrying its share of the
    request, s) on ``condition``'s curve; the steady front a set-point controller reaches."""
    from exuloco import LocomotiveParameters
    p = LocomotiveParameters()
    creeps = np.linspace(0.002, 0.12, 120) if creeps is None else creeps
    share = run["wet_request"]
    traction, wear = [], []
    for cap in creeps:
        t_sum = w_sum = 0.0
        for n_axle in run["wet_normal_force"]:
            q = n_axle / 2
            patch = hertz_patch(q, p.wheel_radius, p.rail_crown_radius, p.youngs_modulus,
                                p.poisson_ratio)
            f = lambda s: 2 * float(polach_force(q, s, 12.5, condition, patch))
            s = cap if f(cap) <= share else brentq(lambda x: f(x) - share, 0.0, cap)
            force = f(s)
            t_sum += force
            w_sum += 2 * float(paper_wear_rate(wear_index(force / 2, s, patch.area), condition))
        traction.append(t_sum / 1e3)
        wear.append(w_sum * 1e3)
    return np.array(traction), np.array(wear)


def fig_plane(runs: list, front: tuple, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(front[1], front[0], "k-", lw=1.2, label="steady front of a creep set point "
            "(contact model, Polach wet)")
    for r in runs:
        if r["scenario"] != SCENARIOS[0]:
            continue
        ax.plot(r["wet_wear_rate_g_s"], r["wet_traction_kN"], "o" if r["drive"] == "ac" else "s",
                label=f"{r['controller']} ({r['drive']})")
    ax.set_xlabel("locomotive wear rate, wet 14-20 s [g/s]")
    ax.set_ylabel("locomotive traction, wet 14-20 s [kN]")
    ax.set_title("Traction against wear in the wet (dry-wet-dry-polach)", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "traction_wear_plane.png")


def fig_front(front_runs: list, reference: dict, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot([f["wear_mass_g"] for f in front_runs], [f["traction_kN_mean"] for f in front_runs],
            "o-", label="wear-aware, weight swept")
    for f in front_runs:
        ax.annotate(f"w={f['weight']:g}", (f["wear_mass_g"], f["traction_kN_mean"]),
                    fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.plot(reference["wear_mass_g"], reference["traction_kN_mean"], "r*", ms=12,
            label="threshold 4 % (the paper's)")
    ax.set_xlabel("wear mass after settling, locomotive [g]")
    ax.set_ylabel("mean traction after settling [kN]")
    ax.set_title("dry-wet-dry-polach, AC", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "wear_aware_front.png")


def equal_traction(front_runs: list, reference: dict) -> dict:
    """With scipy (brentq on the front interpolated in log weight): the weight whose traction
    equals the reference's and the wear there; the traction where the wear equals it."""
    w = np.log([f["weight"] for f in front_runs])
    t = np.array([f["traction_kN_mean"] for f in front_runs])
    m = np.array([f["wear_mass_g"] for f in front_runs])
    out = {"weight": math.nan, "wear_g": math.nan, "traction_at_equal_wear_kN": math.nan}
    g = lambda x: float(np.interp(x, w, t)) - reference["traction_kN_mean"]
    if g(w[0]) * g(w[-1]) < 0:
        x = brentq(g, w[0], w[-1], xtol=1e-9)
        out.update(weight=float(math.exp(x)), wear_g=float(np.interp(x, w, m)))
    order = np.argsort(m)
    if m.min() <= reference["wear_mass_g"] <= m.max():
        out["traction_at_equal_wear_kN"] = float(np.interp(reference["wear_mass_g"], m[order],
                                                           t[order]))
    return out


def write_report(out, client=None, quick: bool = False) -> Path:
    """Run the study and write ``out/control_report.md``, figures and ``summary.json``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    runs = run_cases(scenarios=SCENARIOS[:1] if quick else SCENARIOS,
                     drives=("ac",) if quick else DRIVES)
    front_runs = weight_front(WEIGHTS[::2] if quick else WEIGHTS,
                              client=(client or "serial") if quick else client)
    reference = next(r for r in runs if r["controller"] == "threshold"
                     and r["scenario"] == SCENARIOS[0] and r["drive"] == "ac")
    front = frontier(reference)
    figures = [fig_plane(runs, front, out), fig_front(front_runs, reference, out)]
    best = equal_traction(front_runs, reference)
    summary = [{k: r[k] for k in ("controller", "params", "scenario", "drive",
                                  "traction_kN_mean", "wear_mass_g", "adhesion_utilisation",
                                  "slip_energy_kJ")} for r in runs]
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    lines = [
        "# Traction against wear: the adhesion controllers", "",
        f"Generated by `exuloco study control` in {time.perf_counter() - start:.0f} s"
        + (" (**quick mode**)" if quick else "") + ". Locomotive: GT46Ace, 45 km/h, notch 8; "
        "scenarios `dry-wet-dry-polach` (Polach's wet set from 10 to 20 s) and `dry-wet-dry` "
        "(the paper's Table 3 wet set); means after the 5 s settling. Controllers: "
        "`drives/adhesion_control.py`.", "",
        "| scenario | drive | controller | traction [kN] | adhesion utilisation | slip energy "
        "[kJ] | wear mass [g] | slip events (> 4.5 %) | wet -> dry recovery [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        params = ", ".join(f"{k} = {v:g}" for k, v in r["params"].items())
        name = r["controller"] + (f" ({params})" if params else "")
        rec = "not within the run" if not math.isfinite(r["recovery_s"]) else \
            f"{r['recovery_s']:.1f}"
        lines.append(f"| {r['scenario']} | {r['drive'].upper()} | {name} | "
                     f"{r['traction_kN_mean']:.1f} | {r['adhesion_utilisation']:.3f} | "
                     f"{r['slip_energy_kJ']:.0f} | {r['wear_mass_g']:.1f} | {r['slip_events']} | "
                     f"{rec} |")
    lines += [
        "", "Adhesion utilisation: traction / the sum of each axle's peak adhesion on its "
        "condition at its normal force. Slip energy: the contact's slip power F v s "
        "integrated. The wet-to-dry recovery: total traction within 2 % of its final value.",
        "", "![traction-wear plane](traction_wear_plane.png)", "",
        "The black line is what a creep set point can reach in the wet steady state on the "
        "contact model (each axle at the smaller of the creep carrying its share of the request "
        "and the set point): the controllers' points should lie on or below it. In the wet "
        "window, against the threshold (AC, dry-wet-dry-polach):", "",
        "| controller | wet traction [kN] | change | wet wear rate [g/s] | change | distance "
        "below the front [kN] |", "|---|---|---|---|---|---|",
    ]
    for r in runs:
        if r["scenario"] != SCENARIOS[0] or r["drive"] != "ac":
            continue
        on_front = float(np.interp(r["wet_wear_rate_g_s"], front[1], front[0]))
        lines.append(f"| {r['controller']} | {r['wet_traction_kN']:.1f} | "
                     f"{100 * (r['wet_traction_kN'] / reference['wet_traction_kN'] - 1):+.1f} % | "
                     f"{r['wet_wear_rate_g_s']:.2f} | "
                     f"{100 * (r['wet_wear_rate_g_s'] / reference['wet_wear_rate_g_s'] - 1):+.0f} % "
                     f"| {on_front - r['wet_traction_kN']:.1f} |")
    wet = [r for r in runs if r["scenario"] == SCENARIOS[0] and r["drive"] == "ac"
           and not r["controller"].endswith((WEIGHT_TRANSFER, SANDING))]
    sand = next((r for r in runs if r["scenario"] == SCENARIOS[0] and r["drive"] == "ac"
                 and r["controller"].endswith(SANDING)), None)
    wt = next((r for r in runs if r["scenario"] == SCENARIOS[0] and r["drive"] == "ac"
               and r["controller"].endswith(WEIGHT_TRANSFER)), None)
    gap = max(abs(float(np.interp(r["wet_wear_rate_g_s"], front[1], front[0]))
                  - r["wet_traction_kN"]) for r in wet)
    low = min(wet, key=lambda r: r["wet_wear_rate_g_s"])
    high = max(wet, key=lambda r: r["wet_traction_kN"])
    ref_wet_t, ref_wet_w = reference["wet_traction_kN"], reference["wet_wear_rate_g_s"]
    lines += [
        "",
        f"**Reading the plane.** Every controller's wet point lies on the contact model's "
        f"set-point front (within {gap:.1f} kN): a controller cannot beat the front, it can "
        "only choose where on it the axles run. The paper's 4 % threshold is already on it, "
        "so at equal traction no controller saves wear here. Down the front, "
        f"{low['controller']} trades {100 * (1 - low['wet_traction_kN'] / ref_wet_t):.1f} % of "
        f"the wet traction for {100 * (1 - low['wet_wear_rate_g_s'] / ref_wet_w):.0f} % less "
        f"wet wear; up it, {high['controller']} gains "
        f"{100 * (high['wet_traction_kN'] / ref_wet_t - 1):.1f} % traction for "
        f"{100 * (high['wet_wear_rate_g_s'] / ref_wet_w - 1):+.0f} % wear. On the paper's own "
        "wet set (`dry-wet-dry`) no axle reaches any set point and all controllers coincide. "
        + ("" if wt is None else
           "Weight-transfer feedforward (the request shared by each axle's load at the start) "
           "moves the locomotive above this front (which assumes an equal request per axle): "
           "with the same 4 % threshold, the unloaded leading axles are asked for less, no axle "
           f"is held at the threshold, and the wet traction is "
           f"{100 * (wt['wet_traction_kN'] / ref_wet_t - 1):+.1f} % with "
           f"{100 * (wt['wet_wear_rate_g_s'] / ref_wet_w - 1):+.0f} % wear: more traction and "
           "less wear at once, the largest gain of the study. ")
        + ("" if sand is None else
           f"Sanding on slip changes the wet traction by "
           f"{100 * (sand['wet_traction_kN'] / ref_wet_t - 1):+.1f} % and the wet wear by "
           f"{100 * (sand['wet_wear_rate_g_s'] / ref_wet_w - 1):+.0f} % in this window "
           f"({100 * (sand['traction_kN_mean'] / reference['traction_kN_mean'] - 1):+.1f} % and "
           f"{100 * (sand['wear_mass_g'] / reference['wear_mass_g'] - 1):+.0f} % over the run): "
           "it cycles (the sand brings the creep below the trigger, the hold time ends, the "
           "wheel slips again), and the sanded contact is given the dry wear coefficient "
           "(assumed: no measured one is public), so its wear cost rests on that assumption. ")
        + "The trackers (peak-seeking, wear-aware) learn the curve only while traction is "
        "limited, here 10 s of wet rail; the weight sweep below saturates above w = 10 for "
        "that reason (the set point cannot move further in ten dither periods).",
        "",
        "## The wear-aware weight swept (Dask)", "",
        "| weight w | traction [kN] | wear mass [g] |", "|---|---|---|",
    ]
    for f in front_runs:
        lines.append(f"| {f['weight']:g} | {f['traction_kN_mean']:.1f} | {f['wear_mass_g']:.1f} |")
    ref_t, ref_m = reference["traction_kN_mean"], reference["wear_mass_g"]
    change = 100 * (best["wear_g"] / ref_m - 1) if math.isfinite(best["wear_g"]) else math.nan
    saved = "no weight on the swept range" if not math.isfinite(change) else \
        f"{abs(change):.0f} % {'less' if change < 0 else 'more'} wear (weight {best['weight']:.1f})"
    gained = "no weight on the swept range" if not math.isfinite(
        best["traction_at_equal_wear_kN"]) else \
        f"{100 * (best['traction_at_equal_wear_kN'] / ref_t - 1):+.1f} % traction"
    lines += [
        "", "![front](wear_aware_front.png)", "",
        f"**Against the 4 % threshold** (AC, dry-wet-dry-polach: {ref_t:.1f} kN, {ref_m:.1f} g): "
        f"at equal traction the wear-aware controller gives {saved}; at equal wear, {gained}. "
        "(scipy's brentq on the front, interpolated in log weight.)", "",
    ]
    return write_text(out / "control_report.md", "\n".join(lines))


def main(argv=None) -> int:
    import argparse
    parser = argparse.ArgumentParser(prog="python -m studies.control_study",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    print(write_report(args.out, quick=args.quick))
    return 0


if __name__ == "__main__":
    import sys
    sys.exit(main())
