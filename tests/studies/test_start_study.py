"""The start study's numbers and findings (the full study: `exuloco study start`, 45-70 s)."""
import pytest

from studies.start_study import SLOW_GAINS, VARIANTS, findings, run_start


def test_a_start_row_holds_the_reports_quantities_in_si():
    row = run_start("start-dry", "ac", duration=2.0)
    assert not row["reached"] and row["time"] == pytest.approx(2.0)
    assert 0.0 < row["distance"] < 2.0 and 0.0 < row["final_speed"] < 20 / 3.6
    assert 400e3 < row["mean_effort"] <= row["peak_effort"] < 600e3  # capped below the rating
    assert len(row["creep_mean"]) == len(row["wear_mass"]) == len(row["wear_mass_t_gamma"]) == 6
    # at standstill the paper's per-second law exceeds the distance-based T-gamma
    assert sum(row["wear_mass"]) > 10 * sum(row["wear_mass_t_gamma"]) > 0


def test_findings_follow_the_rows():
    def row(scenario, drive, reached, time, effort, speed=20 / 3.6):
        return {"scenario": scenario, "drive": drive, "reached": reached, "time": time,
                "distance": 100.0, "final_speed": speed, "mean_effort": effort}
    rows = [row("start-dry", "dc", True, 63.0, 454e3), row("start-wet", "dc", True, 103.0, 298e3),
            row("start-dry", "ac-bogie", True, 59.0, 483e3),
            row("start-dry", "dc-series", False, 120.0, 64e3, 0.5),
            row("start-dry", "dc-series, slow gains", True, 90.0, 334e3),
            row("start-wet", "dc-series, slow gains", False, 150.0, 219e3, 5.55),
            row("start-leaves", "ac", False, 60.0, 56e3, 0.15),
            row("start-leaves", "dc", False, 60.0, 18e3, 0.005)]
    text = "\n".join(findings(rows))
    assert "454 kN mean (76% of the rating)" in text
    assert "does not start the train with the paper's threshold law** (dry: 1.8 km/h" in text
    assert "reaches 20 km/h in 90 s on dry rail (334 kN mean, against 454 kN" in text
    assert "nearly reaches it on the wet set" in text
    assert "AC holds 56 kN" in text and "averages 18 kN" in text
    assert ("dc-series, slow gains", "dc-series", SLOW_GAINS) in VARIANTS
