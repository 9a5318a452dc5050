"""The AC-against-DC verdicts with their uncertainty: Morris screening over every assumed
parameter the headline runs use, then Sobol' indices on the most influential few, on Dask.

For each sample of the assumed parameters (their plausible ranges from the assumption
register, ``exuloco.inputs.assumptions``) the three circuits as locomotives are built (``dc-series``,
``ac`` per axle, ``ac-bogie``) run Polach's dry-wet-dry (cut to ``DWD_DURATION``) and the
4,500 t start on dry rail (``start-dry``); the verdicts (``OUTPUTS``) are computed from the
runs' measures (``measure``, applied in the worker):

- the wet-steady traction ratios ac-bogie/dc-series and ac/dc-series (mean 15-20 s);
- the dry-wet-dry wear-mass ratios (the whole run after settling) of the same pairs;
- the wet-to-dry peak wear index of dc-series and ac-bogie (the largest axle's, 20-22 s);
- the time to 20 km/h from standstill of each circuit.

A factor moves only the runs of the circuits that have it (the excitation only dc-series'),
so a Morris step that moves a circuit's own parameter reruns that circuit alone: the cases are
deduplicated by their overrides (``exuloco.sweeps.runner``'s case ids), and a rerun into the same
folder reuses every finished case (resume). The verdicts' bands are the 5-95 % percentiles
over the Sobol' design (a quasi-random sample of the ranges of the Sobol' factors, the others
at their defaults) together with the Morris design (every factor moving).

This module is the computation (``analyse`` returns the summary, the dict saved as
``summary.json``); it never imports the report (:mod:`studies.uncertainty.report`). Run it with
``exuloco study uncertainty --out DIR [--quick]`` or ``python -m studies.uncertainty``.

Example
-------
>>> sorted(OUTPUTS)[:2]
['peak_wear_index_ac-bogie', 'peak_wear_index_dc-series']
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from exuloco.sweeps.gsa import (
    band,
    factor,
    morris_design,
    morris_indices,
    sobol_design,
    sobol_indices,
)
from studies.start.analysis import UNGUARDED_CREEP

DRIVES = ("dc-series", "ac", "ac-bogie")
DWD = "dry-wet-dry-polach"
START = "start-dry"
#: the dry-wet-dry runs end here [s]: wet 10-20 s, 2 s of dry recovery (the wet-to-dry peak
#: comes within 1 s; every circuit's designed loop settles within 2 s, docs/reports/wear)
DWD_DURATION = 22.0
WET_STEADY = (15.0, 20.0)  #: the wet-steady window [s]
WET_TO_DRY = (20.0, 22.0)  #: the wet-to-dry peak window [s]
#: the owners whose fields no headline run reads, and why (the register keeps them)
NOT_SAMPLED = {
    "EnvelopeParameters": "the request at the rail, the same for every circuit (its ratings "
    "are the locomotive's fields)",
    "SandingParameters": "the headline runs do not sand",
    "PIControllerParameters": "the headline runs use the threshold law",
    "ReadhesionParameters": "the headline runs use the threshold law",
    "TrackingParameters": "the headline runs use the threshold law",
    "FuzzyParameters": "the headline runs use the threshold law",
    "SampledParameters": "the other laws' sampling (the threshold law has its own)",
    "DCDriveParameters": "the per-axle DC drive is not one of the three circuits compared",
    "DCMotorParameters": "the per-axle DC drive is not one of the three circuits compared",
}
#: single fields the headline runs do not read or that cannot act in them, and why
NOT_ACTING = {
    **{
        f"LocomotiveParameters.{name}": "a traction rating: the request at the rail, the same for "
        "every circuit (the motors follow it by their rules, drives.ratings)"
        for name in (
            "alternator_efficiency",
            "rectifier_efficiency",
            "inverter_efficiency",
            "motor_efficiency",
            "gear_efficiency",
            "starting_effort_speed",
            "fade_speed",
            "notch_power_exponent",
            "effort_ramp_rate",
            "max_motor_speed",
            "short_time_current_ratio",
            "short_time_duration",
        )
    },
    "InductionMotorParameters.pole_pairs": "an integer: another machine design, not a "
    "continuous uncertainty",
    "CreepControllerParameters.proportional_gain": "replaced by the circuit's designed gains",
    "CreepControllerParameters.integral_gain": "replaced by the circuit's designed gains",
    "SeriesMotorParameters.continuous_current": "a rating label (the excitation's current cap "
    "is MainAlternatorParameters.max_motor_current)",
    "SeriesMotorParameters.max_current": "a rating label (as continuous_current)",
    "FOCParameters.trip_current_ratio": "a protection trip no headline run reaches",
    "FOCParameters.min_flux_fraction": "a floor of the flux used in divisions, not reached",
    "FOCParameters.fw_voltage_target": "field weakening, from about 46 km/h: above every "
    "headline run (45 km/h and starts to 20 km/h)",
    "FOCParameters.fw_bandwidth": "field weakening (as fw_voltage_target)",
    "FOCParameters.fw_release_time": "field weakening (as fw_voltage_target)",
    "InverterParameters.switching_frequency": "the averaged inverter does not switch",
}
#: factors a circuit's components have but the circuit does not model, and the circuits that do
STUDY_DRIVES = {"InverterParameters.delay": ("ac",)}  # ac-bogie refuses a delay > 0
#: the study samples narrower ranges than the register's where the wider one leaves the
#: headline runs infeasible, and why: (low, high, reason)
STUDY_RANGES = {
    "InverterParameters.dc_link_voltage": (
        2800.0,
        3000.0,
        "below it, with a high V/Hz, the AC drive's steady start at 45 km/h "
        "needs more voltage than the link's linear range, and the start solver does not "
        "weaken the field (the register's 2400 V refuses the start)",
    ),
    "InductionMotorParameters.rated_voltage": (
        830.0,
        900.0,
        "the V/Hz: above it, with a 5 % flux reference, the same refusal at "
        "45 km/h (field weakening begins at about 46 km/h at the default)",
    ),
    "FOCParameters.flux_fraction": (0.9, 1.02, "the same voltage need as rated_voltage"),
}


@dataclass(frozen=True)
class Budget:
    """How many samples: Morris ``trajectories`` over every factor (``QUICK_KEYS`` only with
    ``quick``), Sobol' ``sobol_base`` on the ``sobol_factors`` most influential; the runs'
    length and steps [s]. The starts run at 4 ms: their time to 20 km/h is the 2 ms run's to
    0.01 s at a third of the cost (measured, all three circuits); the dry-wet-dry runs keep
    2 ms, at which the wet-to-dry peak wear index is resolved (4 ms: 8-12 % lower)."""

    trajectories: int
    sobol_base: int
    sobol_factors: int
    dwd_duration: float = DWD_DURATION
    dwd_step: float = 2e-3
    start_step: float = 4e-3
    quick: bool = False

    def __post_init__(self):
        """Refuse a budget below the methods' minimums before anything runs."""
        from exuloco.sweeps.gsa import MIN_SOBOL_BASE, MIN_TRAJECTORIES

        if not isinstance(self.trajectories, int) or self.trajectories < MIN_TRAJECTORIES:
            raise ValueError(
                f"Budget.trajectories = {self.trajectories!r}: at least "
                f"{MIN_TRAJECTORIES} (Morris's sigma needs two effects per factor)"
            )
        b = self.sobol_base
        if not isinstance(b, int) or b < MIN_SOBOL_BASE or b & (b - 1):
            raise ValueError(f"Budget.sobol_base = {b!r}: a power of two >= {MIN_SOBOL_BASE}")
        if not isinstance(self.sobol_factors, int) or self.sobol_factors < 2:
            raise ValueError(f"Budget.sobol_factors = {self.sobol_factors!r}: at least 2")
        if not WET_TO_DRY[1] <= self.dwd_duration:
            raise ValueError(
                f"Budget.dwd_duration = {self.dwd_duration!r} s must reach the "
                f"wet-to-dry window's end, {WET_TO_DRY[1]} s"
            )


#: about 18 minutes on 2 cores: 2 trajectories over the 42 factors (about 330 runs, a factor
#: moving only its circuit's), 4 x 7 Sobol' points on five factors
DEFAULT_BUDGET = Budget(trajectories=2, sobol_base=4, sobol_factors=5)
#: for a smoke test in minutes: two factors, the methods' minimums, short coarse runs
QUICK_BUDGET = Budget(
    trajectories=2, sobol_base=4, sobol_factors=2, dwd_duration=22.0, dwd_step=4e-3, quick=True
)
#: the factors of the quick budget: the rod height the audit named, and the excitation
QUICK_KEYS = (
    "LocomotiveParameters.traction_rod_height",
    "MainAlternatorParameters.excitation_time_constant",
)


#: output name -> (kind, drive(s)); "ratio" outputs are measure[a] / measure[b]
OUTPUTS = {
    "wet_traction_ratio_ac-bogie/dc-series": ("ratio", "wet_traction", "ac-bogie", "dc-series"),
    "wet_traction_ratio_ac/dc-series": ("ratio", "wet_traction", "ac", "dc-series"),
    "wear_mass_ratio_ac-bogie/dc-series": ("ratio", "wear_mass", "ac-bogie", "dc-series"),
    "wear_mass_ratio_ac/dc-series": ("ratio", "wear_mass", "ac", "dc-series"),
    "peak_wear_index_dc-series": ("value", "peak_wear_index", "dc-series"),
    "peak_wear_index_ac-bogie": ("value", "peak_wear_index", "ac-bogie"),
    "time_to_20kmh_dc-series": ("value", "time_to_stop", "dc-series"),
    "time_to_20kmh_ac": ("value", "time_to_stop", "ac"),
    "time_to_20kmh_ac-bogie": ("value", "time_to_stop", "ac-bogie"),
}
UNITS = {
    "wet_traction_ratio": "1",
    "wear_mass_ratio": "1",
    "peak_wear_index": "N/mm²",
    "time_to_20kmh": "s",
}


def unit_of(output: str) -> str:
    return next(u for prefix, u in UNITS.items() if output.startswith(prefix))


def measure(r) -> dict:
    """The verdicts' raw numbers of one run (SI): wet-steady traction [N], wear mass after
    settling [kg], the wet-to-dry peak wear index [N/mm²] (dry-wet-dry), the time to the stop
    speed [s] (a start; NaN where it was not reached)."""
    out = {}
    t = r.t
    if r.scenario.name.startswith("start"):
        reached = r["vehicle_speed"][-1] >= r.scenario.stop_speed * (1 - 1e-9)
        out["time_to_stop"] = float(t[-1]) if reached else math.nan
        return out
    force = r["tangential_force"].sum(axis=1)
    out["wet_traction"] = float(force[r.window(*WET_STEADY)].mean())
    out["wear_mass"] = float(r.wear_mass().sum())
    out["peak_wear_index"] = float(r["wear_index"][r.window(*WET_TO_DRY)].max() / 1e6)
    return out


def screened_factors(budget: Budget = DEFAULT_BUDGET) -> list:
    """Every register entry the headline runs read (``NOT_SAMPLED`` and the entries no run
    override reaches left out), each over its plausible range."""
    from exuloco.inputs.assumptions import register

    if budget.quick:
        return [factor(k) for k in QUICK_KEYS]
    out = []
    for row in register():
        if (
            row.owner in NOT_SAMPLED
            or row.key in NOT_ACTING
            or row.kind == "derived"
            or row.owner.startswith("FrictionCondition")
        ):
            continue  # a derived field follows its rule from the fields sampled
        try:
            low, high, _ = STUDY_RANGES.get(row.key, (None, None, ""))
            f = factor(row.key, low, high)
            if row.key in STUDY_DRIVES:
                f = dataclasses.replace(f, drives=STUDY_DRIVES[row.key])
        except ValueError:
            continue  # no run override reaches it (listed in the report)
        if f.drives is None or any(f.applies(d) for d in DRIVES):
            out.append(f)
    return out


def _cases(factors, X) -> dict:
    """{drive: [override dicts]}: per design row the overrides of the factors that apply to
    the drive, deduplicated (a row that moves another circuit's factor reuses the run)."""
    cases = {d: [] for d in DRIVES}
    seen = {d: set() for d in DRIVES}
    for row in X:
        for d in DRIVES:
            o = _overrides(factors, row, d)
            key = json.dumps(o, sort_keys=True)
            if key not in seen[d]:
                seen[d].add(key)
                cases[d].append(o)
    return cases


#: the starts' divergence guard [1]: below 1 m/s the creep is a slip velocity per 1 m/s, so the
#: default 0.5 stops a wheel slipping at 0.5 m/s, less than the slip a creep controller with a
#: crossover speed above 12.5 m/s holds (0.04 x crossover); a detuned FOC (rotor-resistance or
#: magnetising-inductance estimate low) delivers up to 1.2 x its command and slips the light
#: axles on dry rail until the controller cuts, and those starts then reach 20 km/h (measured:
#: all 26 the default guard stopped, peak slip 0.54-1.43 m/s). The start study's guard.
START_CREEP_GUARD = UNGUARDED_CREEP

#: how the fields that depend on sampled ones follow them, as the report states it
RULES = (
    "follow their rules; on 'dc-series' the series motor's K_s is fitted to each sampled knee "
    "(the same torque at the continuous current: drives.series_motor.fitted_flux_constant), "
    "and the sampled MainAlternatorParameters.max_emf is the default motor's ceiling: each run's "
    "ceiling keeps that margin over its own motor's top-speed need "
    "(drives.ratings.series_ceiling_ratio), as an alternator is sized for its motors"
)


def _overrides(factors, row, drive) -> dict:
    o = {f.override: float(v) for f, v in zip(factors, row) if f.applies(drive)}
    return follow_rules(o) if drive == "dc-series" else o


def follow_rules(overrides: dict) -> dict:
    """A dc-series case's overrides with the fields that follow sampled ones (``RULES``).

    >>> o = follow_rules({"drive.saturation_current": 525.0, "drive.max_emf": 1400.0})
    >>> round(o["drive.saturated_flux_constant"], 2), round(o["drive.max_emf"])
    (12.12, 1562)
    """
    from drives.ratings import series_ceiling_ratio
    from drives.series_motor import fitted_flux_constant

    o = dict(overrides)
    knee = o.get("drive.saturation_current")
    if knee is not None and "drive.saturated_flux_constant" not in o:
        o["drive.saturated_flux_constant"] = fitted_flux_constant(knee)
    if "drive.max_emf" in o:  # the circuit's other fields set the need the margin is kept over
        circuit = {
            k.removeprefix("drive."): v
            for k, v in o.items()
            if k.startswith("drive.") and k != "drive.max_emf"
        }
        o["drive.max_emf"] *= series_ceiling_ratio(circuit)
    return o


def _case_key(o: dict) -> str:
    return json.dumps(o, sort_keys=True)


def run_design(
    factors, X, out: Path, budget: Budget, client=None, workers=None, progress=True
) -> dict:
    """Run every case of design X on Dask (resuming from ``out``): {(scenario, drive,
    overrides key): measures}, plus "_failures" (one line per failed run, whose measures are
    then empty: NaN outputs). The six (scenario, circuit) sweeps are submitted together from
    threads on one client, so the workers never wait for a sweep's slowest case."""
    from concurrent.futures import ThreadPoolExecutor

    from exuloco.inputs.scenario import scenario
    from exuloco.sweeps.cases import cut
    from exuloco.sweeps.runner import sweep

    bases = {DWD: cut(scenario(DWD), budget.dwd_duration), START: scenario(START)}
    cases = _cases(factors, X)
    jobs = [(name, d) for name in bases for d in DRIVES]
    total = sum(len(cases[d]) for _, d in jobs)
    t0 = time.perf_counter()

    def one(job):
        name, d = job
        step = budget.start_step if name == START else budget.dwd_step
        table = sweep(
            bases[name],
            [dict(o, drive=d) for o in cases[d]],
            client=client,
            out=out / name / d,
            progress=False,
            workers=workers,
            # the package's name for this module's measure: part of every case's inputs
            # (its id), so the published runs resume under it
            measure="studies.uncertainty:measure",
            options={"step": step, **({"max_creep": START_CREEP_GUARD} if name == START else {})},
        )
        if progress:
            print(
                f"  {out.name}: {name} {d}: {len(cases[d])} cases ({table.reused} read back)"
                f" after {time.perf_counter() - t0:.0f} s",
                file=sys.stderr,
                flush=True,
            )
        return job, table

    from exuloco.sweeps.cases import plan

    for name, d in jobs:  # every case validated before any runs (a bad one names its field)
        plan(bases[name], [dict(o, drive=d) for o in cases[d]])
    if progress:
        print(f"{out.name}: {len(X)} design points, {total} runs", file=sys.stderr, flush=True)
    results, failures = {}, []
    with ThreadPoolExecutor(max_workers=len(jobs)) as pool:
        for (name, d), table in pool.map(one, jobs):
            for case in table.cases:
                outcome = table.outcomes[case.case_id]
                o = {k: v for k, v in case.overrides.items() if k != "drive"}
                ok = outcome["status"] == "ok"
                results[(name, d, _case_key(o))] = outcome["summary"]["measures"] if ok else {}
                if not ok:
                    failures.append(f"{name} {d} {o}: {outcome['error']}")
    results["_failures"] = failures
    return results


def outputs_of(factors, X, results) -> dict:
    """{output: array over the rows of X}."""
    out = {}
    for name, spec in OUTPUTS.items():
        values = []
        for row in X:

            def get(drive, what):
                scen = START if what == "time_to_stop" else DWD
                m = results.get((scen, drive, _case_key(_overrides(factors, row, drive))), {})
                return m.get(what, math.nan)

            if spec[0] == "ratio":
                values.append(get(spec[2], spec[1]) / get(spec[3], spec[1]))
            else:
                values.append(get(spec[2], spec[1]))
        out[name] = np.asarray(values, float)
    return out


def _finite_or_fill(y):
    """Morris and Sobol' need every value: a failed run's NaN is replaced by the median of
    the others (counted and reported)."""
    y = np.asarray(y, float)
    bad = ~np.isfinite(y)
    if bad.all():
        return np.zeros_like(y), int(bad.sum())
    y = y.copy()
    y[bad] = np.median(y[~bad])
    return y, int(bad.sum())


def analyse(
    out: Path,
    budget: Budget = DEFAULT_BUDGET,
    client=None,
    workers=None,
    progress=True,
    seed: int = 20261224,
) -> dict:
    """Morris on every screened factor, Sobol' on the most influential, the bands; the
    summary dict (``summary.json``)."""
    t0 = time.perf_counter()
    factors = screened_factors(budget)
    if budget.sobol_factors > len(factors):
        raise ValueError(
            f"Budget.sobol_factors = {budget.sobol_factors} exceeds the "
            f"{len(factors)} factors screened"
        )
    defaults = _defaults(factors)
    Xm = morris_design(factors, budget.trajectories, seed=seed)
    own = None
    if client is None:
        from exuloco.sweeps.runner import local_cluster

        own, cluster = local_cluster(workers)
        client = own
    try:
        # the defaults' row first: the project's published numbers, beside the bands
        X0 = np.array([[defaults[f.key] for f in factors]])
        results = run_design(
            factors, np.r_[X0, Xm], out / "morris", budget, client, workers, progress
        )
        summary = _analyse(
            factors, defaults, X0, Xm, results, budget, client, workers, progress, seed, out
        )
    finally:
        if own is not None:
            own.close()
            cluster.close()
    summary["wall_time_s"] = time.perf_counter() - t0
    return summary


def _analyse(
    factors, defaults, X0, Xm, results, budget, client, workers, progress, seed, out
) -> dict:
    Ym = outputs_of(factors, Xm, results)
    morris, filled = {}, {}
    for name, y in Ym.items():
        y, filled[name] = _finite_or_fill(y)
        morris[name] = morris_indices(factors, Xm, y, seed=seed)
    # the most influential: the largest mu* scaled by each output's own spread, summed
    score = {f.key: 0.0 for f in factors}
    for idx in morris.values():
        top = max(v["mu_star"] for v in idx.values()) or 1.0
        for k, v in idx.items():
            score[k] += v["mu_star"] / top
    chosen = sorted(score, key=score.get, reverse=True)[: budget.sobol_factors]
    sobol_fs = [f for f in factors if f.key in chosen]
    Xs_own = sobol_design(sobol_fs, budget.sobol_base, seed=seed)
    # the Sobol' rows in the full factor space: the others at their defaults
    Xs = np.tile([defaults[f.key] for f in factors], (len(Xs_own), 1))
    for j, f in enumerate(sobol_fs):
        Xs[:, factors.index(f)] = Xs_own[:, j]
    results_s = run_design(factors, Xs, out / "sobol", budget, client, workers, progress)
    Ys = outputs_of(factors, Xs, results_s)
    summary = {
        "budget": budget.__dict__,
        "start_creep_guard": START_CREEP_GUARD,
        "seed": seed,
        "factors": [
            {
                "key": f.key,
                "low": f.low,
                "high": f.high,
                "unit": f.unit,
                "default": defaults[f.key],
                "override": f.override,
                "drives": list(f.drives) if f.drives else "all",
            }
            for f in factors
        ],
        "sobol_factors": chosen,
        "morris_runs": len(Xm),
        "sobol_runs": len(Xs),
        "not_sampled": {
            **{f"{k}.*": v for k, v in NOT_SAMPLED.items()},
            **NOT_ACTING,
            "derived fields": RULES,
        },
        "study_ranges": {
            k: {"low": lo, "high": hi, "why": why} for k, (lo, hi, why) in STUDY_RANGES.items()
        },
        "failures": results["_failures"] + results_s["_failures"],
        "outputs": {},
    }
    for name in OUTPUTS:
        ys, n_bad = _finite_or_fill(Ys[name])
        sob = sobol_indices(sobol_fs, Xs_own, ys, seed=seed)
        both = np.r_[Ym[name], Ys[name]]
        summary["outputs"][name] = dict(
            band(both),
            unit=unit_of(name),
            default=float(outputs_of(factors, X0, results)[name][0]),
            morris={
                k: {"mu_star": v["mu_star"], "sigma": v["sigma"]} for k, v in morris[name].items()
            },
            sobol={
                k: {"S1": v["S1"], "ST": v["ST"], "S1_conf": v["S1_conf"], "ST_conf": v["ST_conf"]}
                for k, v in sob.items()
            },
            filled=filled[name] + n_bad,
        )
    return summary


def _defaults(factors) -> dict:
    from exuloco.inputs.assumptions import register

    values = {r.key: r.value for r in register()}
    return {f.key: values[f.key] for f in factors}
