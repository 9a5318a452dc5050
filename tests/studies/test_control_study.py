"""The traction-against-wear study: its frontier from the contact model (equal and allocated
requests), its runs on that frontier, the cases per circuit, the findings from the numbers,
the equal-traction search, the summary schema."""

import json

import numpy as np
import pytest

from studies.control import (
    CASES,
    CHECK_CASES,
    DRIVES,
    EQUAL,
    LAW_DRIVES,
    PAPER,
    SANDING,
    SCENARIOS,
    THRESHOLD_CASES,
    cases_for,
    equal_traction,
    findings,
    frontier,
    metrics,
)
from studies.wear import PAPER_CONTROLLER


def test_frontier_rises_to_the_peak_and_costs_wear():
    run = {"wet_request": 40e3, "wet_normal_force": [150e3, 220e3, 240e3] * 2}
    traction, wear = frontier(run, creeps=np.linspace(0.002, 0.12, 40))
    assert np.all(np.diff(wear[:20]) > 0)  # more creep, more wear
    assert traction.max() <= 6 * 40e3 / 1e3 + 1e-9  # never more than the request
    assert traction[0] < traction[15]


def test_an_allocated_request_carries_what_the_equal_one_cannot():
    # at a 4 % cap on Polach's wet curve an axle carries about 0.2 of its load: the unloaded
    # leading axle (150 kN) cannot take an equal 40 kN, its share by load (27 kN) it can
    normal = [150e3, 220e3, 290e3] * 2
    equal = {"wet_request": 40e3, "wet_normal_force": normal}
    shares = 40e3 * np.array(normal) / np.mean(normal)
    allocated = dict(equal, wet_request_axles=shares.tolist())
    t_equal, _ = frontier(equal, creeps=np.array([0.04]))
    t_alloc, _ = frontier(allocated, creeps=np.array([0.04]))
    assert t_alloc[0] == pytest.approx(6 * 40.0, rel=1e-9)  # every share carried
    assert t_equal[0] < t_alloc[0] - 10.0  # the leading axles capped


def test_cases_per_circuit_and_scenario():
    labels = [label for label, _, _ in CASES]
    assert dict((c[0], c[2]) for c in CASES)[PAPER] == PAPER_CONTROLLER
    assert dict((c[0], c[2]) for c in CASES)[EQUAL] == {"weight_transfer": False}
    for d in DRIVES:
        polach = [c[0] for c in cases_for(d, SCENARIOS[0])]
        paper = [c[0] for c in cases_for(d, SCENARIOS[1])]
        if d in LAW_DRIVES:
            assert polach == [x for x in labels if not (d == "dc-series" and x == EQUAL)]
        else:
            assert polach == list(THRESHOLD_CASES)
        assert paper == [x for x in CHECK_CASES if not (d == "dc-series" and x == EQUAL)]
    # the series circuit cannot allocate: its equal request is its default, not run twice
    assert EQUAL not in [c[0] for c in cases_for("dc-series", SCENARIOS[0])]
    assert SANDING in [c[0] for c in cases_for("dc-series", SCENARIOS[0])]


def test_equal_traction_finds_the_weight_on_a_monotone_front():
    front = [
        {"weight": w, "traction_kN_mean": 220 - w, "wear_mass_g": 140 - 2 * w}
        for w in (1.0, 3.0, 10.0)
    ]
    best = equal_traction(front, {"traction_kN_mean": 218.0, "wear_mass_g": 130.0})
    assert best["weight"] == pytest.approx(2.0, rel=1e-6) or 1.0 < best["weight"] < 3.0
    assert 134.0 < best["wear_g"] < 138.0
    assert 214.0 < best["traction_at_equal_wear_kN"] < 216.0


def _run(drive, controller, traction, wear, scenario=SCENARIOS[0], **extra):
    run = {
        "scenario": scenario,
        "drive": drive,
        "controller": controller,
        "wet_traction_kN": traction,
        "wet_wear_rate_g_s": wear,
        "traction_kN_mean": traction,
        "wear_mass_g": 20 * wear,
        "wet_max_creep": 0.012,
        "slip_events": 0,
        "recovery_s": 9.0,
        "below_front_kN": 0.0,
        "above_equal_front_kN": float("nan"),
        "weight_transfer": drive != "dc-series",
    }
    run.update(extra)
    return run


def test_findings_follow_the_numbers():
    runs = [_run("ac", c, 220.9, 2.90) for c, _, _ in CASES[:7]]
    runs += [
        _run("ac", EQUAL, 216.3, 5.62, wet_max_creep=0.040, weight_transfer=False),
        _run("ac", PAPER, 216.3, 5.62, wet_max_creep=0.041, weight_transfer=False, slip_events=1),
    ]
    runs[0]["above_equal_front_kN"] = 15.7
    runs += [
        _run("dc-series", "threshold", 215.8, 5.43, wet_max_creep=0.043),
        _run("dc-series", "pi", 208.6, 4.39, below_front_kN=4.3),
        _run("dc-series", "peak-seeking", 216.7, 5.58, below_front_kN=-0.4),
    ]
    text = "\n".join(findings(runs, [], {}))
    assert "**On ac the 7 laws give the same numbers** (wet traction 220.9 kN" in text
    assert "(largest creep 1.2 %), so no law acts" in text
    assert "**On dc-series the laws differ** (its threshold law: largest wet creep 4.3 %" in text
    assert "pi changes the wet traction by -3.3 % for -19 % wet wear" in text
    assert "peak-seeking by +0.4 % for +3 %" in text and "-0.4 to 4.3 kN below" in text
    assert "Wet window: ac +2.1 % traction, -48 % wear." in text
    assert "15.7 kN (ac) above the equal-request front" in text
    assert "ac -2.1 % traction, +94 % wear mass, 1 slip events against 0" in text


def test_quick_report_runs_lie_on_or_below_the_contact_model_front(tmp_path):
    from studies.control import write_report

    path = write_report(tmp_path, quick=True)
    text = path.read_text()
    assert "Against the 4 % threshold" in text and "nan" not in text
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert {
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
        "below_front_kN",
    } <= set(summary[0])
    assert {s["drive"] for s in summary} == {"dc-series"}
    assert {s["gains"] for s in summary if s["controller"] == PAPER} == {"paper"}
    # a law cannot beat the set-point front: every wet point on or below it (the sanded
    # axles run on another friction set); the common cut keeps dc-series below it
    table = text.split("below its front [kN] |")[1].split("\n\n")[0]
    rows = [line.split("|") for line in table.strip().splitlines()[1:]]
    assert len(rows) == len(cases_for("dc-series", SCENARIOS[0])) == 9
    for cells in rows:
        if SANDING in cells[2]:
            assert "other friction" in cells[7]
            continue
        traction, distance = float(cells[3]), float(cells[7])
        assert distance > -0.005 * traction, cells


def test_metrics_of_a_short_run():
    from exuloco import simulate
    from exuloco.inputs.scenario import (
        PRESET_LOAD_FORCE,
        FrictionChange,
        Phase,
        Scenario,
        TimeSchedule,
    )

    sc = Scenario(
        "short",
        initial_speed=12.5,
        duration=22.0,
        load_force=PRESET_LOAD_FORCE,
        friction=TimeSchedule(
            "dry", (FrictionChange(14.0, "polach-wet"), FrictionChange(20.0, "dry"))
        ),
        settling_time=5.0,
        phases=(Phase("all", 5.0, 22.0),),
    )
    m = metrics(simulate(sc, drive="dc"))
    assert 0 < m["adhesion_utilisation"] < 1
    assert m["slip_energy_kJ"] > 0 and m["wear_mass_g"] > 0
    # the train near constant speed: the traction is about the load force (200 kN)
    assert m["traction_kN_mean"] == pytest.approx(PRESET_LOAD_FORCE / 1e3, rel=0.15)
    assert len(m["wet_normal_force"]) == 6
    # the default allocates by axle load: the leading axles asked for less, the total kept
    assert m["weight_transfer"] and m["gains"] == "designed"
    shares = np.array(m["wet_request_axles"]) / m["wet_request"]
    assert shares.sum() == pytest.approx(6.0, rel=1e-9)
    assert shares[0] < 1 < shares[2] and shares[3] < 1 < shares[5]
    assert 0 < m["wet_max_creep"] < 0.5
