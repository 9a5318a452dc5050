"""The DC-circuit sweep's computation (:mod:`studies.dc_circuit`): the cases, the PI
re-designed on each case's own loop, and the runs' rows with the AC reference. It never imports
the report (:mod:`studies.dc_circuit.report`).

Example
-------
>>> [label for label, _ in CASES[:2]]
['defaults', 'excitation 0.1 s']
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

from drives.series_motor import fitted_flux_constant
from exuloco import simulate
from exuloco.inputs.scenario import scenario
from studies.wear.analysis import dominant_frequency, settling_time

SCENARIO = "dry-wet-polach"
#: (label, drive_params) of the one-at-a-time sweep (ranges: docs/references/POWER_CIRCUITS.md 5)
CASES = (
    ("defaults", {}),
    ("excitation 0.1 s", {"excitation_time_constant": 0.1}),
    ("excitation 1 s", {"excitation_time_constant": 1.0}),
    (
        "knee 525 A (more saturated)",
        {"saturation_current": 525.0, "saturated_flux_constant": fitted_flux_constant(525.0)},
    ),
    ("motor R 0.04 ohm", {"armature_resistance": 0.027, "field_resistance": 0.013}),
    ("motor R 0.02 ohm", {"armature_resistance": 0.013, "field_resistance": 0.007}),
    ("field inductance 30 mH", {"field_inductance": 0.03}),
    ("field shunted to 0.7", {"field_fraction": 0.7}),
)


def redesigned_gains(params: dict) -> dict:
    """The PI re-designed on the case's own plant: {kp, ki, crossover [rad/s]}."""
    from drives.slip_gains import DESIGNED_GAINS
    from drives.slip_loop import max_crossover
    from exuloco.simulation.slip_design import DESIGN_POINT, design, loop_point, plant

    target = DESIGNED_GAINS["dc-series"]
    top = max_crossover(
        plant("dc-series", loop_point("dc-series", *DESIGN_POINT), params), target.phase_margin
    )
    crossover = min(target.crossover, 0.7 * top)
    while True:  # the slowest wheel may allow less than the design point: back off by 20 %
        try:
            g = design("dc-series", crossover, target.phase_margin, drive_params=params)
            break
        except ValueError:
            if crossover < 0.05:
                raise
            crossover *= 0.8
    return {"kp": g.kp, "ki": g.ki, "crossover": crossover}


def _run(label: str, params: dict, redesign: bool = False) -> dict:
    """One case in a worker: the numbers of the report (SI)."""
    gains = redesigned_gains(params) if redesign else None
    controller = (
        {} if gains is None else {"proportional_gain": gains["kp"], "integral_gain": gains["ki"]}
    )
    r = simulate(
        scenario(SCENARIO), drive="dc-series", drive_params=params, controller_params=controller
    )
    wet = r.phase_statistics()["wet steady"]
    late = r.window(30.0, 50.0)
    creep = r["creep"][late]
    return {
        "label": label,
        "params": params,
        "gains": gains,
        "traction": float(wet["tangential_force_mean"].sum()),
        "wear_mass": float(r.wear_mass().sum()),
        "settle": settling_time(r, 10.0, 50.0),
        "hunt_hz": dominant_frequency(r, (20.0, 50.0), axle=3),
        "creep_max": float(creep.max()),
        "creep_min_leading": float(creep[:, [0, 3]].min()),
        "t": r.t,
        "creep4": r["creep"][:, 3],
        "wall": r.wall_time,
    }


def run_cases(cases=CASES, workers: int = 2) -> tuple[list, dict]:
    """(per-case rows, the AC reference row) with the cases in parallel processes."""
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [
            pool.submit(_run, label, params, redesign)
            for label, params in cases
            for redesign in (False, True)
        ]
        ac = simulate(scenario(SCENARIO), drive="ac")
        rows = [f.result() for f in futures]
    wet = ac.phase_statistics()["wet steady"]
    reference = {
        "traction": float(wet["tangential_force_mean"].sum()),
        "wear_mass": float(ac.wear_mass().sum()),
        "settle": settling_time(ac, 10.0, 50.0),
    }
    return rows, reference
