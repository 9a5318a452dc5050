"""The wear study's measuring functions on signals whose answer is known."""

import numpy as np

from exuloco.inputs.scenario import scenario
from exuloco.simulation.results import Results
from studies.wear import PAPER_TABLE4, dominant_frequency, settling_time


def synthetic(force):
    t = np.arange(0.0, 50.0, 2e-3)
    f = np.column_stack([force(t)] * 6)
    return Results(t, {"tangential_force": f}, scenario("dry-wet"), drive="dc")


def test_dominant_frequency_of_a_pure_oscillation():
    r = synthetic(lambda t: 40e3 + 2e3 * np.sin(2 * np.pi * 3.55 * t) + 50 * t)
    assert abs(dominant_frequency(r, (10.0, 18.0)) - 3.55) < 1 / 8.0  # the window's resolution


def test_settling_time_of_an_exponential_approach():
    tau, band = 2.0, 0.02
    r = synthetic(lambda t: np.where(t < 10, 60e3, 40e3 + 20e3 * np.exp(-(t - 10) / tau)))
    # 6 x 20 kN exp(-T/tau) = band x 6 x 40 kN  ->  T = tau ln(20 / (band 40))
    expected = tau * np.log(20 / (band * 40))
    assert abs(settling_time(r, 10.0, 50.0, band) - expected) < 5e-3


def test_settling_time_never_settles():
    r = synthetic(lambda t: 40e3 + 10e3 * np.sin(2 * np.pi * 0.1 * t))
    assert settling_time(r, 10.0, 50.0) == float("inf")


def test_paper_table4_pairs_follow_k0():
    """Every pair of the paper's Table 4 fits wear rate = k0 x index (dry 0.55, wet 0.16)."""
    for drive in PAPER_TABLE4.values():
        for phase, ((index, _), (rate, _)) in drive.items():
            k0 = 0.55 if phase.startswith("dry") else 0.16
            # the paper rounds to two digits: allow the rounding of rate and of index
            assert abs(rate - k0 * index) <= 0.005 + k0 * 0.05 * index, (phase, index, rate)


def test_discussion_formats_with_and_without_runs():
    """The discussion's numbers are filled from the runs; missing runs give '-', never an
    error (a brace in the text would raise here)."""
    from studies.wear import discussion

    text = discussion({}, 2e-3)
    assert "DC-SERIES" in text and "AC-BOGIE" in text
    assert "{common_gain}" not in text and "{series_gain}" not in text
