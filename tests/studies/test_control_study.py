"""The traction-against-wear study: its frontier from the contact model, its runs on that
frontier, the equal-traction search, the summary schema."""
import json

import numpy as np
import pytest

from studies.control_study import equal_traction, frontier, metrics


def test_frontier_rises_to_the_peak_and_costs_wear():
    run = {"wet_request": 40e3, "wet_normal_force": [150e3, 220e3, 240e3] * 2}
    traction, wear = frontier(run, creeps=np.linspace(0.002, 0.12, 40))
    assert np.all(np.diff(wear[:20]) > 0)           # more creep, more wear
    assert traction.max() <= 6 * 40e3 / 1e3 + 1e-9  # never more than the request
    assert traction[0] < traction[15]


def test_equal_traction_finds_the_weight_on_a_monotone_front():
    front = [{"weight": w, "traction_kN_mean": 220 - w, "wear_mass_g": 140 - 2 * w}
             for w in (1.0, 3.0, 10.0)]
    best = equal_traction(front, {"traction_kN_mean": 218.0, "wear_mass_g": 130.0})
    assert best["weight"] == pytest.approx(2.0, rel=1e-6) or 1.0 < best["weight"] < 3.0
    assert 134.0 < best["wear_g"] < 138.0
    assert 214.0 < best["traction_at_equal_wear_kN"] < 216.0


def test_quick_report_runs_lie_on_the_contact_model_front(tmp_path):
    from studies.control_study import write_report
    path = write_report(tmp_path, quick=True)
    text = path.read_text()
    assert "Against the 4 % threshold" in text and "nan" not in text
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert {"controller", "params", "scenario", "drive", "traction_kN_mean", "wear_mass_g",
            "adhesion_utilisation", "slip_energy_kJ"} <= set(summary[0])
    # every controller's wet point within 2 % of the set-point front (the distance column)
    table = text.split("distance below the front [kN] |")[1].split("\n\n")[0]
    rows = [line.split("|") for line in table.strip().splitlines()[1:]]
    assert len(rows) == 9
    for cells in rows:
        traction, distance = float(cells[2]), float(cells[6])
        if "weight transfer" in cells[1]:  # unequal requests: above the equal-request front
            assert distance < 0
        elif "sanding" in cells[1]:  # another friction set under the sanded axles
            continue
        else:
            assert abs(distance) < 0.02 * traction


def test_metrics_of_a_short_run():
    from exuloco import simulate
    from exuloco.scenario import (PRESET_LOAD_FORCE, FrictionChange, Phase, Scenario,
                                  TimeSchedule)
    sc = Scenario("short", initial_speed=12.5, duration=22.0, load_force=PRESET_LOAD_FORCE,
                  friction=TimeSchedule("dry", (FrictionChange(14.0, "polach-wet"),
                                                FrictionChange(20.0, "dry"))),
                  settling_time=5.0, phases=(Phase("all", 5.0, 22.0),))
    m = metrics(simulate(sc, drive="dc"))
    assert 0 < m["adhesion_utilisation"] < 1
    assert m["slip_energy_kJ"] > 0 and m["wear_mass_g"] > 0
    # the train near constant speed: the traction is about the load force (200 kN)
    assert m["traction_kN_mean"] == pytest.approx(PRESET_LOAD_FORCE / 1e3, rel=0.15)
    assert len(m["wet_normal_force"]) == 6
