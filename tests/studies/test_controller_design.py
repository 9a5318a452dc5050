"""Controller design study: current loops, creep loop on both sides of the adhesion peak, report."""
import doctest
import math
import re

import control
import numpy as np
import pytest

import studies.controller_design as design
from drives import ACDrive, CreepController, DCDrive
from studies.controller_design import (AC_INVERTER_DELAY, DC_CONVERTER_DELAY, DRIVES, SPEED,
                                       ac_current_closed_loop, creep_controller_tf, creep_loop,
                                       creep_plant, current_loop, drive_torque_response,
                                       make_rig, operating_points, study_point)


@pytest.fixture(scope="module")
def creep_loops():
    out = {}
    for drive in DRIVES:
        rig = make_rig(drive)
        for point in operating_points(rig):
            out[(drive, point.condition, point.side)] = (rig, point, creep_loop(rig, point))
    return out


def test_docstring_examples():
    assert doctest.testmod(design, optionflags=doctest.ELLIPSIS).failed == 0


# --- current loops ---------------------------------------------------------------------------
@pytest.mark.parametrize("drive, bandwidth", [("dc", DCDrive().params.current_bandwidth),
                                              ("ac", ACDrive().controller.params.current_bandwidth)])
def test_current_loops_as_simulated_are_first_order(drive, bandwidth):
    """Pole-zero cancellation: L = wc/s, so PM = 90 deg, no phase crossover, bandwidth wc."""
    loop = current_loop(drive)
    assert loop.phase_margin == pytest.approx(90.0, abs=0.1)
    assert loop.gain_margin == math.inf
    assert loop.gain_crossover == pytest.approx(bandwidth, rel=1e-3)
    assert loop.bandwidth == pytest.approx(bandwidth, rel=1e-3)


@pytest.mark.parametrize("drive", DRIVES)
def test_current_loop_model_is_the_drives_own_torque_response(drive):
    """The PI x plant closed loop equals torque_reference -> torque of the drive's linearize."""
    t = np.linspace(0.0, 0.05, 501)
    closed = current_loop(drive).closed_loop
    if drive == "ac":  # the loop keeps the rotation w_e of its error (reference feed-forward)
        torque, speed = study_point()
        d = ACDrive()
        w_e = d.outputs(0.0, d.initial_state(torque, speed), [torque, speed, 3000.0])[6]
        closed = ac_current_closed_loop(w_e)
    _, model = control.step_response(closed, t)
    _, full = control.step_response(drive_torque_response(drive), t)
    full = np.ravel(full) / np.ravel(full)[-1]
    assert np.max(np.abs(np.ravel(model) - full)) < 0.02


def test_converter_delay_gives_finite_margins_and_costs_the_fast_ac_loop_more():
    dc, ac = current_loop("dc", DC_CONVERTER_DELAY), current_loop("ac", AC_INVERTER_DELAY)
    for loop in (dc, ac):
        assert 1 < loop.gain_margin < math.inf and 0 < loop.phase_margin < 90
        assert loop.closed_loop_stable
    # phase lost at crossover = wc x delay
    assert dc.phase_margin == pytest.approx(90 - math.degrees(dc.gain_crossover * DC_CONVERTER_DELAY),
                                            abs=0.5)
    assert ac.phase_margin == pytest.approx(90 - math.degrees(ac.gain_crossover * AC_INVERTER_DELAY),
                                            abs=0.5)
    assert ac.phase_margin < dc.phase_margin - 30


# --- creep loop ------------------------------------------------------------------------------
def test_operating_points_lie_on_both_sides_of_the_peak():
    rig = make_rig("dc")
    points = operating_points(rig)
    assert {(p.condition, p.side) for p in points} == {
        (c, s) for c in ("dry", "polach-wet", "wet") for s in ("stable", "falling")}
    for p in points:
        assert (p.slope > 0) == (p.side == "stable")
        if p.side == "stable":
            assert p.creep <= rig.controller.threshold + 1e-12 and p.equilibrium
    # Polach's wet curve cannot carry the request on the unloaded axle: held at the threshold
    held = [p for p in points if p.condition == "polach-wet" and p.side == "stable"][0]
    assert held.creep == pytest.approx(rig.controller.threshold)


@pytest.mark.parametrize("drive", DRIVES)
@pytest.mark.parametrize("cond", ["dry", "polach-wet", "wet"])
def test_stable_side_margins_are_finite_and_positive(creep_loops, drive, cond):
    _, _, loop = creep_loops[(drive, cond, "stable")]
    assert loop.plant_rhp_poles == 0
    assert 1 < loop.gain_margin < math.inf
    assert 0 < loop.phase_margin < 180
    assert loop.closed_loop_stable
    assert 0 < loop.bandwidth < math.inf


@pytest.mark.parametrize("drive", DRIVES)
@pytest.mark.parametrize("cond", ["dry", "polach-wet", "wet"])
def test_falling_side_is_open_loop_unstable(creep_loops, drive, cond):
    """Beyond the adhesion peak dF/ds < 0: the wheel's creep mode -R^2 (dF/ds)/(J v) is in the
    right half plane, in the continuous plant and (|z| > 1) in the sampled one."""
    rig, point, loop = creep_loops[(drive, cond, "falling")]
    plant = creep_plant(rig, point)
    rhp = plant.poles()[plant.poles().real > 0]
    assert len(rhp) == 1 and loop.plant_rhp_poles == 1
    s = rig.setup
    expected = -s.wheel_radius ** 2 * point.slope / (s.spin_inertia * SPEED)
    # exact with the DC drive (its torque ignores speed); the induction motor's slip and flux
    # dynamics (a mode near -1.1 +- 2.4j /s) shift a slow wheel mode by up to ~20 %
    assert rhp[0].real == pytest.approx(expected, rel=0.25 if drive == "ac" else 1e-4)
    # the PI stabilises it, conditionally: there is a minimum loop gain
    assert loop.closed_loop_stable and 0 < loop.lower_gain_margin < 1


def test_margins_are_exact_at_their_crossovers(creep_loops):
    for _, _, loop in creep_loops.values():
        L, dt = loop.open_loop, loop.open_loop.dt
        at_gc = complex(np.ravel(L(np.exp(1j * loop.gain_crossover * dt)))[0])
        assert abs(at_gc) == pytest.approx(1.0, abs=1e-4)
        assert math.degrees(np.angle(at_gc)) + 180 == pytest.approx(loop.phase_margin, abs=1e-3)
        at_pc = complex(np.ravel(L(np.exp(1j * loop.phase_crossover * dt)))[0])
        assert 1 / abs(at_pc) == pytest.approx(loop.gain_margin, rel=1e-4)


def test_controller_transfer_function_is_the_creep_controller():
    """A constant excess above the threshold: the cut sequence of CreepController.step equals
    the step response of kp + ki dt z/(z - 1)."""
    ctrl = CreepController()
    p = ctrl.params
    excess = 0.001
    cuts = []
    for _ in range(20):
        ctrl.step(p.sample_period, p.threshold + excess, 1.0)
        cuts.append(ctrl.cut)
    _, y = control.step_response(creep_controller_tf(p), np.arange(20) * p.sample_period)
    assert np.allclose(np.ravel(y) * excess, cuts, rtol=1e-9)


def test_closed_loop_bandwidth_is_the_minus_3_db_point(creep_loops):
    _, _, loop = creep_loops[("dc", "polach-wet", "stable")]
    T, w = loop.closed_loop, loop.bandwidth
    gain = abs(complex(np.ravel(T(np.exp(1j * w * T.dt)))[0]))
    dc = abs(complex(np.ravel(T.dcgain())[0]))
    assert gain == pytest.approx(dc / math.sqrt(2), rel=1e-6)


# --- report ----------------------------------------------------------------------------------
def test_write_report_quick_links_its_figures(tmp_path):
    path = design.write_report(tmp_path, quick=True)
    text = path.read_text()
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(images) == 10
    for name in images:
        assert (tmp_path / name).stat().st_size > 10_000
    for heading in ("## 2. Current loops", "## 2b. The AC drive under field weakening",
                    "## 3. Creep loop", "Why the AC and DC torque",
                    "## 5. Does the paper's Table 3 wet set exceed 4 % creep?"):
        assert heading in text
    assert "nan" not in text.replace("nanc", "")


def test_command_line(tmp_path, capsys):
    assert design.main(["--out", str(tmp_path), "--quick"]) == 0
    assert "controller_report.md" in capsys.readouterr().out
    assert (tmp_path / "controller_report.md").exists()
