"""The control study's computation: the cases per circuit and scenario, the runs and their
measures (``metrics``, ``run_cases``), the wear-aware weight swept on Dask (``weight_front``),
the set-point fronts from the contact model (``frontier``, ``fronts``) and each run's distance
to them (``place_on_fronts``), and the equal-traction search (``equal_traction``)
(:mod:`studies.control`). It never imports the report (:mod:`studies.control.report`), nor
matplotlib.

Example
-------
>>> [label for label, _, _ in CASES][:3]
['threshold', 'pi', 'readhesion']
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from scipy.optimize import brentq

from contact import hertz_patch, peak_adhesion, polach_force
from contact.wear import paper_wear_rate, wear_index
from exuloco.simulation.results import condition_names
from studies.wear.analysis import PAPER_CONTROLLER

SCENARIOS = ("dry-wet-dry-polach", "dry-wet-dry")
DRIVES = ("dc", "ac", "dc-series", "ac-bogie")
EQUAL = "threshold, equal request"
SANDING = "threshold + sanding"
PAPER = "paper controller"
#: (label, law, simulate options) of the comparison. Every law runs on every circuit through
#: the chain with the circuit's defaults: its designed gains where the law has a PI
#: (``drives.slip_gains``), its allocation by axle load where it can allocate (dc, ac per axle;
#: ac-bogie per bogie; dc-series cannot: one excitation, the worst axle's cut for all six).
#: Then the supervisory variants of the threshold law: the request shared equally
#: (allocation off), sanding on slip, and the paper's controller (gains 20, 200 /s fixed and
#: the equal request: ``studies.wear.PAPER_CONTROLLER``)
CASES = (
    ("threshold", "threshold", {}),
    ("pi", "pi", {"controller_params": {"set_point": 0.03}}),
    ("readhesion", "readhesion", {}),
    ("fuzzy", "fuzzy", {}),
    ("observer", "observer", {}),
    ("peak-seeking", "peak-seeking", {}),
    ("wear-aware", "wear-aware", {"controller_params": {"wear_weight": 10.0}}),
    (EQUAL, "threshold", {"weight_transfer": False}),
    (SANDING, "threshold", {"sanding": True}),
    (PAPER, "threshold", PAPER_CONTROLLER),
)
#: the circuits that run every law: the per-axle inverter (allocating) and the series
#: circuit (one excitation, no allocation); dc and ac-bogie run the threshold law with and
#: without allocation and the paper's controller (``THRESHOLD_CASES``), to keep the study
#: near 2.5 minutes on 2 cores. With the allocation no axle of a per-axle drive reaches its
#: creep limit at 45 km/h on Polach's wet set, so no law (nor sanding) acts and they
#: coincide there (the ac rows show it)
LAW_DRIVES = ("ac", "dc-series")
THRESHOLD_CASES = ("threshold", EQUAL, PAPER)
#: the cases on the paper's own wet set (``dry-wet-dry``), which no axle's creep limit
#: reaches: the laws coincide there, so only the defaults and the paper's set-up (its gains
#: and its equal request) are compared
CHECK_CASES = ("threshold", PAPER)
#: every run is cut to this [s]: the dry-to-wet-to-dry change at 10 and 20 s and 15 s of dry
#: recovery (it settles within 10 s on every circuit), not the presets' 50 s
DURATION = 35.0
#: the circuit of the wear-aware weight sweep and of the equal-traction search: the one whose
#: default leaves an axle at its creep limit in the wet (no allocation), so the weight acts
SWEEP_DRIVE = "dc-series"
WEIGHTS = (1.0, 3.0, 6.0, 15.0)  #: wear-aware weights of the front
SLIP_EVENT_CREEP = 0.045  #: an upward crossing counts as a slip event
WET_WINDOW = (14.0, 20.0)  #: the wet points of the plane [s]


def cases_for(drive: str, scenario_name: str) -> tuple:
    """The ``CASES`` run on ``drive`` in ``scenario_name``: on Polach's wet set all of them on
    ``LAW_DRIVES``, the ``THRESHOLD_CASES`` elsewhere; the ``CHECK_CASES`` on the paper's;
    never the equal request on dc-series, whose default it is."""
    if scenario_name != SCENARIOS[0]:
        names = CHECK_CASES
    else:
        names = [c[0] for c in CASES] if drive in LAW_DRIVES else THRESHOLD_CASES
    return tuple(c for c in CASES if c[0] in names and not (drive == "dc-series" and c[0] == EQUAL))


def study_scenario(name: str):
    """The preset ``name`` cut to ``DURATION``."""
    from exuloco.inputs.scenario import scenario
    from exuloco.sweeps.cases import cut

    return cut(scenario(name), DURATION)


def request_shares(r) -> np.ndarray:
    """Each axle's share [1] of the request, mean 1: its normal force at the start over the
    mean where the run allocates by axle load (``TractionChain.set_load_shares``), per bogie
    (the bogie's mean) on ac-bogie, whose three motors split a bogie's torque by their slips;
    1 elsewhere."""
    shares = np.ones(6)
    if r.weight_transfer:
        n = np.asarray(r["normal_force"][0], float)
        shares = n / n.mean()
        if r.drive == "ac-bogie":
            shares = np.repeat([shares[:3].mean(), shares[3:].mean()], 3)
    return shares


def metrics(r) -> dict:
    """The report's numbers of one run (SI inside, units in the keys)."""
    p = r.params
    settled = r.window(r.scenario.settling_time, r.t[-1] + 1.0)
    force = r["tangential_force"]
    total = force.sum(axis=1)
    speed = r["vehicle_speed"]
    # adhesion available: each axle's peak adhesion on its condition at its normal force
    patch = hertz_patch(
        p.static_axle_load / 2,
        p.wheel_radius,
        p.rail_crown_radius,
        p.youngs_modulus,
        p.poisson_ratio,
    )
    v = float(speed[settled].mean())
    mu_peak = np.array([peak_adhesion(v, name, patch)[1] for name in condition_names()])
    available = (mu_peak[np.asarray(r["friction_code"], int)] * r["normal_force"]).sum(axis=1)
    slip_power = (force * r["creep"] * speed[:, None]).sum(axis=1)
    creep = r["creep"][settled]
    events = int(np.sum((creep[1:] > SLIP_EVENT_CREEP) & (creep[:-1] <= SLIP_EVENT_CREEP)))
    from studies.wear.analysis import settling_time

    wet = r.window(*WET_WINDOW)
    request = float(r["torque_request"][wet].mean() * p.gear_ratio / p.wheel_radius)
    return {
        "traction_kN_mean": float(total[settled].mean() / 1e3),
        "wear_mass_g": float(r.wear_mass().sum() * 1e3),
        "adhesion_utilisation": float(total[settled].mean() / available[settled].mean()),
        "slip_energy_kJ": float(np.trapezoid(slip_power[settled], r.t[settled]) / 1e3),
        "slip_events": events,
        "recovery_s": settling_time(r, 20.0, float(r.t[-1])),
        "wet_traction_kN": float(total[wet].mean() / 1e3),
        "wet_wear_rate_g_s": float(r["wear_rate"][wet].sum(axis=1).mean() * 1e3),
        "wet_max_creep": float(np.abs(r["creep"][wet]).max()),
        "wet_normal_force": r["normal_force"][wet].mean(axis=0).tolist(),
        "wet_request": request,
        "wet_request_axles": (request * request_shares(r)).tolist(),
        "weight_transfer": bool(r.weight_transfer),
        "gains": r.gains,
        "wall_time_s": float(r.wall_time),
    }


def _run(scenario_name: str, drive: str, label: str, law: str, options: dict) -> dict:
    from exuloco import simulate

    r = simulate(study_scenario(scenario_name), drive=drive, controller=law, **options)
    out = metrics(r)
    params = {k: v for k, v in options.get("controller_params", {}).items() if k != "gains"}
    out.update(controller=label, params=params, scenario=scenario_name, drive=drive)
    return out


def run_cases(
    workers: int | None = None, scenarios=SCENARIOS, drives=DRIVES, cases=None
) -> list[dict]:
    """Every (scenario, drive, case) run in parallel processes; ``cases`` (labels) limits the
    ``cases_for`` each pair."""
    jobs = [
        (s, d, label, law, options)
        for s in scenarios
        for d in drives
        for label, law, options in cases_for(d, s)
        if cases is None or label in cases
    ]
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
        return list(pool.map(_run, *zip(*jobs)))


def weight_front(
    weights=WEIGHTS, scenario_name: str = SCENARIOS[0], drive: str = SWEEP_DRIVE, client=None
) -> list[dict]:
    """The wear-aware controller over ``weights`` on Dask (``exuloco.sweeps.runner``): per weight the
    locomotive's mean traction after settling [kN] and its wear mass [g]."""
    from exuloco import sweep

    table = sweep(
        study_scenario(scenario_name),
        [{"controller": "wear-aware", "controller.wear_weight": w} for w in weights],
        drive=drive,
        client=client,
    )
    out = []
    for w in weights:
        rows = [row for row in table.rows if row["controller.wear_weight"] == w]
        by_phase = {}
        for row in rows:
            by_phase.setdefault(row["phase"], []).append(row)
        span = sum(ph[0]["t_end_s"] - ph[0]["t_start_s"] for ph in by_phase.values())
        traction = (
            sum(
                sum(x["traction_kN_mean"] for x in ph) * (ph[0]["t_end_s"] - ph[0]["t_start_s"])
                for ph in by_phase.values()
            )
            / span
        )
        # each row carries its axle's wear mass after settling (the same in every phase)
        first = next(iter(by_phase.values()))
        out.append(
            {
                "weight": w,
                "traction_kN_mean": traction,
                "wear_mass_g": sum(x["wear_mass_g"] for x in first),
            }
        )
    return out


def frontier(run: dict, condition: str = "polach-wet", creeps=None) -> tuple:
    """(traction [kN], wear rate [g/s]) of a creep cap s on the contact model at the wet
    window's normal forces and request: each axle at min(the creep carrying its share of the
    request, s) on ``condition``'s curve; the steady front a set-point controller reaches.
    The shares are ``run["wet_request_axles"]`` [N] (the allocation's), else
    ``run["wet_request"]`` on every axle (the equal request)."""
    from exuloco import LocomotiveParameters

    p = LocomotiveParameters()
    creeps = np.linspace(0.002, 0.12, 120) if creeps is None else creeps
    normal = run["wet_normal_force"]
    shares = np.broadcast_to(
        np.asarray(run.get("wet_request_axles", run["wet_request"]), float), (len(normal),)
    )
    traction, wear = [], []
    for cap in creeps:
        t_sum = w_sum = 0.0
        for n_axle, share in zip(normal, shares):
            q = n_axle / 2
            patch = hertz_patch(
                q, p.wheel_radius, p.rail_crown_radius, p.youngs_modulus, p.poisson_ratio
            )
            f = lambda s: 2 * float(polach_force(q, s, 12.5, condition, patch))
            s = cap if f(cap) <= share else brentq(lambda x: f(x) - share, 0.0, cap)
            force = f(s)
            t_sum += force
            w_sum += 2 * float(paper_wear_rate(wear_index(force / 2, s, patch.area), condition))
        traction.append(t_sum / 1e3)
        wear.append(w_sum * 1e3)
    return np.array(traction), np.array(wear)


def front_key(run: dict) -> tuple:
    """The front a run is measured against: its circuit and whether it allocates."""
    return run["drive"], bool(run["weight_transfer"])


def fronts(runs: list) -> dict:
    """``frontier`` per (circuit, allocation) of the Polach runs, from the group's threshold
    run (its wet normal forces and request shares): the sanded runs' friction differs, so they
    give no front."""
    out = {}
    for label in ("threshold", EQUAL, PAPER):
        for r in runs:
            if (
                r["scenario"] == SCENARIOS[0]
                and r["controller"] == label
                and front_key(r) not in out
            ):
                out[front_key(r)] = frontier(r)
    return out


def below_front(run: dict, front: tuple) -> float:
    """How far the run's wet traction lies below ``front`` at its wet wear rate [kN]
    (negative: above it)."""
    return float(np.interp(run["wet_wear_rate_g_s"], front[1], front[0])) - run["wet_traction_kN"]


def place_on_fronts(runs: list) -> dict:
    """Each Polach run's distance to its set-point front (``below_front_kN``) and, where it
    allocates, how far it lies above its circuit's equal-request front
    (``above_equal_front_kN``; NaN where there is none), set on the runs; return the fronts
    (``fronts``)."""
    front_of = fronts(runs)
    for r in runs:
        key = front_key(r)
        r["below_front_kN"] = (
            below_front(r, front_of[key])
            if r["scenario"] == SCENARIOS[0] and key in front_of
            else math.nan
        )
        equal = front_of.get((r["drive"], False))
        r["above_equal_front_kN"] = (
            -below_front(r, equal)
            if r["scenario"] == SCENARIOS[0] and equal is not None and r["weight_transfer"]
            else math.nan
        )
    return front_of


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
        out["traction_at_equal_wear_kN"] = float(
            np.interp(reference["wear_mass_g"], m[order], t[order])
        )
    return out


def find(runs: list, scenario_name: str, drive: str, label: str) -> dict | None:
    """The run of controller ``label`` on ``drive`` in ``scenario_name`` (None: not run)."""
    return next(
        (
            r
            for r in runs
            if (r["scenario"], r["drive"], r["controller"]) == (scenario_name, drive, label)
        ),
        None,
    )


def spread(rs: list, key: str) -> float:
    """The largest relative difference of ``key`` among the runs ``rs`` [1]."""
    v = [r[key] for r in rs]
    return max(v) / min(v) - 1 if min(v) > 0 else math.inf


def sweep_reference(runs: list) -> dict | None:
    """The run the weight sweep is measured against: ``SWEEP_DRIVE``'s threshold law on
    Polach's wet set (its defaults)."""
    return find(runs, SCENARIOS[0], SWEEP_DRIVE, "threshold")


#: the keys of a run that ``summary.json`` keeps
SUMMARY_KEYS = (
    "controller",
    "params",
    "scenario",
    "drive",
    "gains",
    "weight_transfer",
    "traction_kN_mean",
    "wear_mass_g",
    "adhesion_utilisation",
    "slip_energy_kJ",
    "slip_events",
    "wet_traction_kN",
    "wet_wear_rate_g_s",
    "below_front_kN",
)


def summary(runs: list) -> list[dict]:
    """``summary.json``'s entries: per run its ``SUMMARY_KEYS``."""
    return [{k: r[k] for k in SUMMARY_KEYS} for r in runs]
