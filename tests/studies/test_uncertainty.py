"""The uncertainty study's plumbing: the factors it screens, the cases it runs (a factor moves
only its circuit's runs), the summary's schema and the report, on a model of known answer in
place of the locomotive runs (the real runs: ``exuloco study uncertainty --quick``, about
3 minutes, and tests/exuloco/test_gsa.py for the methods)."""

import json
import math

import numpy as np
import pytest

import studies.uncertainty as u
from exuloco.inputs.assumptions import register


def test_screened_factors_are_register_entries_the_runs_read():
    factors = u.screened_factors()
    keys = [f.key for f in factors]
    rows = {r.key: r for r in register()}
    assert len(keys) == len(set(keys)) == 42
    assert all(k in rows for k in keys) and not set(keys) & set(u.NOT_ACTING)
    assert all(rows[k].kind != "derived" for k in keys)  # they follow their rules
    assert not any(rows[k].owner in u.NOT_SAMPLED for k in keys)
    for f in factors:
        narrower = u.STUDY_RANGES.get(f.key)
        assert (f.low, f.high) == (
            (rows[f.key].low, rows[f.key].high) if narrower is None else narrower[:2]
        )
        assert rows[f.key].low <= f.low < f.high <= rows[f.key].high
        assert f.drives is None or set(f.drives) & set(u.DRIVES)
    # the three the audit named are among them
    assert {
        "LocomotiveParameters.traction_rod_height",
        "InductionMotorParameters.rotor_resistance",
        "MainAlternatorParameters.excitation_time_constant",
    } <= set(keys)


def test_a_circuit_factor_moves_only_its_circuits_runs():
    fs = [
        u.factor("LocomotiveParameters.traction_rod_height"),
        u.factor("MainAlternatorParameters.excitation_time_constant"),
    ]
    X = np.array([[0.35, 0.3], [0.35, 0.6], [0.5, 0.6]])
    cases = u._cases(fs, X)
    assert len(cases["dc-series"]) == 3  # every row is new to the series circuit
    assert len(cases["ac"]) == len(cases["ac-bogie"]) == 2  # row 2 reuses row 1's AC runs
    assert cases["ac"][0] == {"traction_rod_height": 0.35}
    assert cases["dc-series"][1] == {
        "traction_rod_height": 0.35,
        "drive.excitation_time_constant": 0.6,
    }


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(trajectories=1), "trajectories"),
        (dict(sobol_base=6), "power of two"),
        (dict(sobol_factors=1), "at least 2"),
        (dict(dwd_duration=20.5), "wet-to-dry"),
    ],
)
def test_a_budget_below_the_methods_minimums_is_refused(changes, message):
    base = dict(trajectories=2, sobol_base=4, sobol_factors=2)
    with pytest.raises(ValueError, match=message):
        u.Budget(**{**base, **changes})


def fake_run_design(factors, X, out, budget, client=None, workers=None, progress=True):
    """Measures of known answer: the AC wear a linear function of the rod height alone, the
    series start slower with the excitation's time constant, everything else constant."""
    out = {}
    idx = {f.key: i for i, f in enumerate(factors)}
    for row in X:
        rod = row[idx["LocomotiveParameters.traction_rod_height"]]
        tau = row[idx["MainAlternatorParameters.excitation_time_constant"]]
        for d in u.DRIVES:
            key = u._case_key(u._overrides(factors, row, d))
            wear = (1.0 - 0.2 * rod) if d != "dc-series" else 1.0
            out[(u.DWD, d, key)] = {
                "wet_traction": 220e3,
                "wear_mass": wear,
                "peak_wear_index": 3.0,
            }
            out[(u.START, d, key)] = {"time_to_stop": 57.0 + 20 * tau if d == "dc-series" else 49.0}
    out["_failures"] = []
    return out


def test_summary_and_report_on_a_model_of_known_answer(tmp_path, monkeypatch):
    monkeypatch.setattr(u.analysis, "run_design", fake_run_design)  # analyse calls it there
    budget = u.Budget(trajectories=4, sobol_base=16, sobol_factors=2, quick=True)
    summary = u.analyse(tmp_path, budget, client="serial", progress=False)
    out = summary["outputs"]
    assert set(out) == set(u.OUTPUTS)
    for e in out.values():
        assert {"median", "p05", "p95", "morris", "sobol"} <= set(e)
        assert set(e["morris"]) == set(u.QUICK_KEYS) and set(e["sobol"]) == set(u.QUICK_KEYS)
    rod, tau = u.QUICK_KEYS
    wear = out["wear_mass_ratio_ac/dc-series"]
    # the ratio is 1 - 0.2 h: its elementary effect over the range is 0.2 x 0.8 m
    assert wear["morris"][rod]["mu_star"] == pytest.approx(0.2 * 0.8, rel=1e-6)
    assert wear["morris"][tau]["mu_star"] == pytest.approx(0.0, abs=1e-12)
    assert wear["sobol"][rod]["ST"] == pytest.approx(1.0, abs=0.1)
    assert wear["default"] == pytest.approx(1 - 0.2 * 0.35)
    assert 1 - 0.2 * 1.0 <= wear["p05"] <= wear["median"] <= wear["p95"] <= 1 - 0.2 * 0.2
    start = out["time_to_20kmh_dc-series"]
    assert start["morris"][tau]["mu_star"] == pytest.approx(20 * 0.9, rel=1e-6)
    assert start["morris"][rod]["mu_star"] == pytest.approx(0.0, abs=1e-12)
    path = u.render_summary(summary, tmp_path)
    text = path.read_text()
    assert "| wear_mass_ratio_ac/dc-series [1] | 0.930 |" in text
    assert "`loco.traction_rod_height`" in text
    # a constant output is flat: no assumption decides it
    assert (
        "| wet_traction_ratio_ac/dc-series [1] | 1.000 | 1.000 | 1.000 – 1.000 | none: flat |"
        in text
    )
    assert (tmp_path / "morris.png").stat().st_size > 5000
    assert (tmp_path / "sobol.png").stat().st_size > 5000
    json.dumps(summary)  # plain data
    assert not math.isnan(summary["wall_time_s"])


def test_every_corner_of_the_series_circuits_sampled_box_carries_the_top_speed():
    """The dc-series factors that set the top-speed voltage, at every corner of their study
    ranges, give a circuit the ratings check accepts once the dependent fields follow their
    rules (K_s fitted to the knee, the ceiling's margin kept over the motor's need); without
    the rules the low-knee corners are refused."""
    import itertools

    from drives.circuits import make_circuit
    from drives.envelope import EnvelopeParameters
    from drives.ratings import check_top_speed
    from studies.uncertainty.analysis import follow_rules

    keys = (
        "SeriesMotorParameters.saturation_current",
        "SeriesMotorParameters.armature_resistance",
        "SeriesMotorParameters.field_resistance",
        "MainAlternatorParameters.commutation_resistance",
        "MainAlternatorParameters.max_emf",
    )
    factors = {f.key: f for f in u.screened_factors()}
    assert set(keys) <= set(factors)
    refused_without_rules = 0
    for corner in itertools.product(*((factors[k].low, factors[k].high) for k in keys)):
        o = {factors[k].override: v for k, v in zip(keys, corner)}
        options = {k.removeprefix("drive."): v for k, v in follow_rules(o).items()}
        check_top_speed(make_circuit("dc-series", options=options), EnvelopeParameters())
        raw = {k.removeprefix("drive."): v for k, v in o.items()}
        try:
            check_top_speed(make_circuit("dc-series", options=raw), EnvelopeParameters())
        except ValueError:
            refused_without_rules += 1
    assert refused_without_rules > 0


def test_a_detuned_fast_crossover_start_slips_and_is_caught_not_diverged():
    """A FOC whose rotor-resistance estimate is 0.8 x the machine's delivers about 1.19 x its
    command (textbook detuning); on dry rail from standstill the light axles slip, and a creep
    controller with a 15 m/s crossover holds slip at 0.04 x 15 = 0.6 m/s (below 1 m/s the
    model's creep is slip per 1 m/s). simulate's default guard (0.5) calls that a divergence;
    the study's starts run with ``START_CREEP_GUARD`` and the controller brings the wheel back."""
    from exuloco import SimulationDiverged, simulate
    from exuloco.defaults import DEFAULT_MIN_SPEED
    from exuloco.inputs.scenario import scenario
    from exuloco.sweeps.cases import cut
    from studies.uncertainty.analysis import START_CREEP_GUARD

    sc = cut(scenario("start-dry"), 2.5)
    options = dict(
        drive="ac",
        step=4e-3,
        drive_params={"rotor_resistance_ratio": 0.8},
        controller_params={"crossover_speed": 15.0},
    )
    with pytest.raises(SimulationDiverged, match="creep on axle"):
        simulate(sc, **options)
    r = simulate(sc, max_creep=START_CREEP_GUARD, **options)
    floor = np.maximum(r["vehicle_speed"], DEFAULT_MIN_SPEED)[:, None]
    slip = np.abs(r["creep"]) * floor  # slip velocity [m/s]
    assert 0.6 < slip.max() < 1.5  # past the 0.6 m/s hold point, caught well before a runaway
    assert r["creep_cut"].max() > 0.05  # the controller acted
    assert slip[-1].max() < 0.8 * slip.max()  # and brought back
    # the detuned drive's excess torque, built up over the rotor time constant (about 1 s)
    late = r.window(1.8, 2.5)
    excess = (r["motor_torque"][late] / r["torque_command"][late]).mean(axis=0)
    assert 1.1 < excess.max() < 1.3
    assert np.all(np.isfinite(r["creep"]))
