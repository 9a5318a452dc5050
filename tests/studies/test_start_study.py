"""The start study's numbers and findings (the full study: `exuloco study start`, 3-5 min on
2 cores; the speed map another 2.5-8 min)."""

import pytest

from studies.start_study import PAPER, VARIANTS, findings, run_start
from studies.wear import PAPER_CONTROLLER


def test_a_start_row_holds_the_reports_quantities_in_si():
    row = run_start("start-dry", "ac", duration=2.0)
    assert not row["reached"] and row["time"] == pytest.approx(2.0) and row["diverged"] is None
    assert row["gains"] == "designed" and row["weight_transfer"]
    assert 0.0 < row["distance"] < 2.0 and 0.0 < row["final_speed"] < 20 / 3.6
    assert 400e3 < row["mean_effort"] <= row["peak_effort"] < 600e3  # capped below the rating
    # the rails could carry more than the drive gives: dry peak adhesion ~0.55 x 1315 kN
    assert row["mean_effort"] < row["adhesion_ceiling"] == pytest.approx(0.546 * 1314.5e3, rel=0.01)
    for key in (
        "creep_mean",
        "wear_mass",
        "wear_mass_t_gamma",
        "start_normal_force",
        "start_cut",
        "start_command",
        "start_motor",
        "start_force",
        "motor_effort_max",
    ):
        assert len(row[key]) == 6, key
    # traction unloads the leading axle of each bogie and loads the trailing one
    n = row["start_normal_force"]
    assert n[0] < n[1] < n[2] and n[3] < n[4] < n[5]
    assert sum(n) == pytest.approx(134e3 * 9.81, rel=1e-3)
    # at standstill the paper's per-second law exceeds the distance-based T-gamma
    assert sum(row["wear_mass"]) > 10 * sum(row["wear_mass_t_gamma"]) > 0


def test_the_paper_controller_rows_pass_their_options_to_simulate():
    row = run_start("start-dry", "ac", "ac" + PAPER, PAPER_CONTROLLER, duration=0.5)
    assert row["drive"] == "ac, paper controller"
    assert row["gains"] == "paper" and not row["weight_transfer"]
    # the equal request: the middle and trailing axles get the same command
    assert row["start_command"][1] == pytest.approx(row["start_command"][2], rel=1e-6)
    labels = {label: (drive, options) for label, drive, options in VARIANTS}
    assert labels["dc-series" + PAPER] == ("dc-series", PAPER_CONTROLLER)
    assert labels["ac" + PAPER] == ("ac", PAPER_CONTROLLER)
    assert all(labels[d] == (d, {}) for d in ("dc", "ac", "dc-series", "ac-bogie"))


def _row(scenario, drive, reached, time, effort, speed=20 / 3.6, **extra):
    row = {
        "scenario": scenario,
        "drive": drive,
        "reached": reached,
        "time": time,
        "distance": 100.0,
        "final_speed": speed,
        "mean_effort": effort,
        "peak_effort": 1.1 * effort,
        "effort_swing": 5e3,
        "peak_creep": 0.05,
        "diverged": None,
        "adhesion_ceiling": 718e3,
        "resistance_at_rest": 45.25e3,
        "creep_mean": [0.02, 0.01, 0.005] * 2,
        "axle_effort_mean": [effort / 6] * 6,
        "start_normal_force": [76e3, 226e3, 376e3, 69e3, 212e3, 356e3],
        "start_cut": [0.0] * 6,
        "start_command": [36e3, 103e3, 170e3, 32e3, 97e3, 162e3],
        "start_motor": [36e3, 103e3, 107e3, 32e3, 97e3, 107e3],
        "start_force": [35e3, 103e3, 106e3, 31e3, 96e3, 106e3],
        "motor_effort_max": [36e3, 103e3, 107e3, 32e3, 97e3, 107e3],
        "wear_mass": [0.1] * 6,
        "wear_mass_t_gamma": [0.001] * 6,
    }
    row.update(extra)
    return row


def test_findings_follow_the_rows():
    ac_motor = [34e3, 103e3, 129e3, 30e3, 97e3, 129e3]
    rows = [
        _row("start-dry", "dc", True, 61.0, 468e3),
        _row(
            "start-dry",
            "ac",
            True,
            56.0,
            509e3,
            start_motor=ac_motor,
            motor_effort_max=ac_motor,
            start_command=[33e3, 103e3, 170e3, 29e3, 97e3, 162e3],
        ),
        _row("start-dry", "ac" + PAPER, True, 63.0, 459e3),
        _row(
            "start-wet",
            "ac",
            True,
            94.2,
            321e3,
            adhesion_ceiling=390e3,
            creep_mean=[0.0754, 0.0759, 0.0778, 0.0751, 0.0759, 0.0774],
        ),
        _row("start-wet", "ac" + PAPER, True, 94.2, 321e3, adhesion_ceiling=390e3),
        _row(
            "start-dry",
            "dc-series",
            True,
            100.0,
            306e3,
            peak_effort=339e3,
            start_force=[26e3, 34e3, 40e3, 33e3, 32e3, 40e3],
        ),
        _row(
            "start-dry", "dc-series" + PAPER, True, 114.0, 275e3, peak_creep=0.22, effort_swing=70e3
        ),
        _row("start-wet", "dc-series" + PAPER, False, 150.0, 157e3, 12.9 / 3.6),
        _row(
            "start-wet",
            "dc",
            True,
            94.0,
            321e3,
            peak_creep=0.81,
            diverged="creep on axle 6 = 0.5022 (limit 0.5) at t = 0.13 s: the run diverged",
            start_command=[32e3, 60e3, 125e3, 29e3, 57e3, 116e3],
            start_motor=[32e3, 60e3, 107e3, 29e3, 57e3, 107e3],
            start_force=[31e3, 60e3, 88e3, 29e3, 57e3, 84e3],
            start_cut=[0.4, 0.41, 1 - 88 / 107, 0.41, 0.41, 0.21],
        ),
        _row("start-leaves", "ac", False, 60.0, 64e3, 0.88 / 3.6, adhesion_ceiling=66e3),
        _row("start-leaves", "dc-series" + PAPER, False, 60.0, 47e3, 0.08 / 3.6),
    ]
    text = "\n".join(findings(rows))
    assert "**1 of the 11 starts stop at the divergence guard**" in text
    assert "start-wet, dc: creep on axle 6 = 0.5022 (limit 0.5) at t = 0.13 s" in text
    # the axle whose motor exceeds its contact most: 107 - 84 kN on axle 6
    assert (
        "leaves axle 6 (356 kN at the start) 116 kN of command after the start cut of "
        "0.21, its motor delivers 107 kN, its contact carries 84 kN (the cut is the one "
        "that would hold the motor's limited torque, 1 - 84/107"
    ) in text
    assert "DC averages 468 kN (78% of the rating, 65% of the 718 kN" in text
    assert "118 kN (DC) and 74 kN (AC) of the 600 kN request go undelivered" in text
    assert "worth +11 % of the dry start's effort and nothing on the wet set" in text
    assert "every axle runs at about the same creep (7.5-7.8 % mean)" in text
    assert "the effort begins at 205 kN and rises to 339 kN" in text
    assert "The rails carry at most 66 kN (mu 0.050)" in text
    assert "at 65% of the per-axle DC drive's effort**: dry 100 s at 306 kN" in text
    assert "20 km/h after 114 s (+14 % on the designed gains)" in text
    assert "an effort that swings 70 kN (standard deviation after 10 s) against 5 kN" in text
    assert "it does not start the train: 12.9 km/h after 150 s at 157 kN mean" in text
    assert "ac hold 64 kN and creep to 0.88 km/h" in text
    assert "dc-series (paper controller) 47 kN and 0.08 km/h" in text
    assert "differ by a factor of 100 to 100" in text
    # a row that did not diverge is not reported as stopped
    assert "start-dry, dc:" not in text


def test_a_study_runs_on_a_locomotive_of_ones_own_or_refuses_it_first(tmp_path, capsys):
    """``exuloco study start|wear --params NAME|FILE``: a known set reaches every start; an
    unknown one is refused before any run, naming the known sets; other studies refuse it."""
    from exuloco.cli import main as cli_main
    from exuloco.inputs.parameters import HIGH_ROD_SET
    from studies.start_study import _locomotive

    assert _locomotive(HIGH_ROD_SET).traction_rod_height == 1.5095
    out = tmp_path / "start"
    assert cli_main(["study", "start", "--out", str(out), "--params", "nope"]) == 2
    assert "known sets" in capsys.readouterr().err and not out.exists()
    assert cli_main(["study", "control", "--out", str(out), "--params", HIGH_ROD_SET]) == 2
    err = capsys.readouterr().err
    assert "does not apply to the 'control' study" in err and "start" in err and "wear" in err
    assert not out.exists()
    row = run_start("start-dry", "ac", options={"params": _locomotive(HIGH_ROD_SET)}, duration=0.5)
    # the high rod unloads the leading axle far more than the default's low link
    n = row["start_normal_force"]
    assert (n[2] - n[0]) / 2 > 100e3
