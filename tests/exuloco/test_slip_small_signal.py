"""The coupled 21-DOF run's creep loop against the linear loop it was designed on (issue 18).

``exuloco.simulate`` of the series circuit ("dc-series") on the wear study's dry -> Polach-wet
preset, shortened to 30 s, measured from 5 s after the change (the large-signal transient is
over) on the axle the controller holds at 4 % (axle 4, the rear bogie's leading axle). The
linear loop is the slip plant at ``loop_point("dc-series", "polach-wet", 12.5, "stable")``
(loads held), and the same with the axle loads following the traction
(``studies.controllers.load_transfer_plant``).

What the runs showed when these tests were written (40 s runs; 30 s within 0.5 %):

=========================  ===========  ==================  ====================
run                        coupled      linear, fixed loads linear, load transfer
=========================  ===========  ==================  ====================
paper: hunting             0.896 Hz     1.126 Hz            1.216 Hz
paper, restore unlimited   1.117 Hz     1.126 Hz            1.216 Hz
designed: creep decay      5.76 s       7.17 s              5.93 s
detuned (20, 100): ringing 1.136 Hz,    0.968 Hz,           1.067 Hz,
                           -0.46 /s     -0.73 /s            -0.43 /s
=========================  ===========  ==================  ====================

The paper's hunting is a limit cycle slowed by the restore-rate limit (0.2 /s: the cut's fall
is a ramp each cycle); the fixed-load model misses the load transfer, which near the adhesion
peak adds about 40 % to the loop's low-frequency gain. The two coupled runs of the default
suite take about 4 s each; the two of the investigation are marked slow.
"""

import math

import numpy as np
import pytest

from studies.controllers import (
    coupled_run,
    dominant_mode,
    linear_prediction,
    measure,
    slowest_mode,
)

DURATION = 30.0
THRESHOLD = 0.04


def _run(case):
    result = coupled_run(case, DURATION)
    return result, measure(case, result)


@pytest.fixture(scope="module")
def paper():
    return _run("paper")


@pytest.fixture(scope="module")
def designed():
    return _run("designed")


def _linear(case, kind, slowest=False):
    closed = linear_prediction(case, kind)
    return slowest_mode(closed) if slowest else dominant_mode(closed)


def test_the_controlled_axle_is_the_rear_bogies_leading_axle(paper, designed):
    """The body's pitch leaves axle 4 lighter than axle 1: it reaches 4 % first, and the
    excitation's cut follows it (the linear loop's two leading axles are alike)."""
    for result, m in (paper, designed):
        assert m["axle"] == 3
        loads = np.asarray(result["normal_force"])[np.asarray(result.t) >= m["start"]].mean(0)
        assert loads[3] < loads[0] < loads[1]


def test_paper_gains_hunt_below_the_linear_frequency(paper):
    """The linear loop's unstable pair at the wet point (1.13 Hz, +0.46 /s) is the hunting the
    coupled run shows, within 25 % (the issue's tolerance): the hunting is a limit cycle in
    which the cut falls to 0 at the restore-rate limit every cycle, a lag the linear loop has
    not, so the measured frequency lies below the prediction (0.90 Hz over 15-40 s; the
    issue's 0.90 against 1.11 Hz). The creep and the total traction hunt together."""
    result, m = paper
    linear = _linear("paper", "fixed loads")
    assert linear.pole.real > 0
    assert m["frequency"] < linear.frequency
    assert m["frequency"] == pytest.approx(linear.frequency, rel=0.25)
    assert m["traction_frequency"] == pytest.approx(m["frequency"], rel=0.01)
    # the limit cycle: the cut touches 0 within the window, and falls at the restore limit
    w = np.asarray(result.t) >= m["start"]
    cut = np.asarray(result["creep_cut"])[w, m["axle"]]
    fall = -np.diff(cut) / np.diff(np.asarray(result.t)[w])
    assert cut.min() == 0.0 and fall.max() == pytest.approx(0.2, rel=0.02)


def test_designed_gains_decay_as_the_slow_closed_loop_pole(designed):
    """The designed loop's creep settles to the threshold on its slow pole (the PI's zero at
    ki/kp = 0.32 rad/s pulled by the loop's low-frequency gain). With the load transfer the
    linear model predicts the decay to within 10 % (measured 3 %: the slow pole drifts as the
    creep nears 4 % and the adhesion slope changes, and the load transfer is static). The
    fixed-load model is 15-35 % slow (measured 25 %): near the peak a cut gives the leading
    axle back load, which the slip plant holds fixed."""
    _, m = designed
    assert m["final_creep"] == pytest.approx(THRESHOLD, abs=5e-4)
    transfer = _linear("designed", "load transfer", slowest=True)
    fixed = _linear("designed", "fixed loads", slowest=True)
    assert transfer.pole.imag == 0 and fixed.pole.imag == 0
    assert m["decay_time"] == pytest.approx(transfer.time_constant, rel=0.10)
    assert 1.15 < fixed.time_constant / m["decay_time"] < 1.35


@pytest.mark.slow
def test_without_the_restore_limit_the_hunting_is_the_linear_pole():
    """Lifting the restore-rate limit (500 /s) the paper's gains hunt at the linear pole's
    frequency to within 10 %: measured 0.8 %, partly by compensation: the cut still clips at
    0 every cycle (a limit cycle: it lowers the frequency) and the static load transfer would
    raise the linear one by 8 % (1.22 Hz); 10 % is the larger of the two."""
    _, m = _run("paper, restore unlimited")
    linear = _linear("paper, restore unlimited", "fixed loads")
    assert m["frequency"] == pytest.approx(linear.frequency, rel=0.10)


@pytest.mark.slow
def test_small_signal_ringing_near_one_hertz():
    """Detuned gains (20, 100 /s), stable and lightly damped: the ringing after dry -> wet
    decays into the linear range (over the window the cut never clips and falls slower than
    the restore limit), the small-signal test of the loop near the hunting frequency. Its
    frequency agrees with the load-transfer model to within 10 % (measured 6 %; the rest is
    the body and bogie pitch responding dynamically at 1 Hz, the bogie mode at 1.7 Hz) and its
    decay rate within 20 % (measured 8 %: the damping ratio is 0.06, the small difference of
    large terms); the fixed-load model rings lower (measured 14 %) and better damped."""
    _, m = _run("detuned")
    assert m["linear"]
    transfer = _linear("detuned", "load transfer")
    fixed = _linear("detuned", "fixed loads")
    assert m["frequency"] == pytest.approx(transfer.frequency, rel=0.10)
    assert m["sigma"] == pytest.approx(transfer.pole.real, rel=0.20)
    assert fixed.frequency < 0.95 * m["frequency"] and fixed.pole.real < m["sigma"]
    assert math.isfinite(m["sigma"]) and m["sigma"] < 0
