"""Controller design study: current loops, creep loop on both sides of the adhesion peak, the
creep loop of every power circuit with its designed and the paper's gains, the measurements of
the coupled-run comparison (on signals of known answer), the command line (the report's
structure and numbers: test_controllers_report_template.py)."""

import doctest
import math
from pathlib import Path

import control
import numpy as np
import pytest

import studies.controllers as design
import studies.controllers.analysis as analysis
from drives import ACDrive, CreepController, DCDrive
from exuloco.inputs.parameters import parameter_set
from studies.controllers import (
    AC_INVERTER_DELAY,
    DC_CONVERTER_DELAY,
    DRIVES,
    SPEED,
    ac_current_closed_loop,
    creep_controller_tf,
    creep_loop,
    creep_plant,
    current_loop,
    drive_torque_response,
    make_rig,
    operating_points,
    study_point,
)


@pytest.fixture(scope="module")
def creep_loops():
    out = {}
    for drive in DRIVES:
        rig = make_rig(drive)
        for point in operating_points(rig):
            out[(drive, point.condition, point.side)] = (rig, point, creep_loop(rig, point))
    return out


@pytest.mark.parametrize("module", [design, analysis], ids=lambda m: m.__name__)
def test_docstring_examples(module):
    assert doctest.testmod(module, optionflags=doctest.ELLIPSIS).failed == 0


# --- current loops ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    "drive, bandwidth",
    [
        ("dc", DCDrive().params.current_bandwidth),
        ("ac", ACDrive().controller.params.current_bandwidth),
    ],
)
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
    assert dc.phase_margin == pytest.approx(
        90 - math.degrees(dc.gain_crossover * DC_CONVERTER_DELAY), abs=0.5
    )
    assert ac.phase_margin == pytest.approx(
        90 - math.degrees(ac.gain_crossover * AC_INVERTER_DELAY), abs=0.5
    )
    assert ac.phase_margin < dc.phase_margin - 30


# --- creep loop ------------------------------------------------------------------------------
def test_operating_points_lie_on_both_sides_of_the_peak():
    rig = make_rig("dc")
    points = operating_points(rig)
    assert {(p.condition, p.side) for p in points} == {
        (c, s) for c in ("dry", "polach-wet", "wet") for s in ("stable", "falling")
    }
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
    expected = -(s.wheel_radius**2) * point.slope / (s.spin_inertia * SPEED)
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


# --- the creep loop of every power circuit ---------------------------------------------------
def test_loop_helpers_are_written_once():
    """The study re-exports drives.loop_analysis's helpers rather than keeping copies."""
    import drives.loop_analysis as la

    for name in ("margins", "bandwidth", "LoopAnalysis", "analyse"):
        assert getattr(design, name) is getattr(la, name), name
    assert not hasattr(design, "_unstable")


def test_gain_sets():
    from drives.slip_gains import DESIGNED_GAINS, PAPER_GAINS

    g = DESIGNED_GAINS["dc-series"]
    assert design.circuit_gains("dc-series", "designed") == (g.kp, g.ki, g)
    assert design.circuit_gains("dc-series", "paper") == (*PAPER_GAINS, None)
    # at the design point the schedule is 1; at 115 km/h the plant's gain is lower: more gain
    pt = design.loop_point("dc", *design.DESIGN_POINT)
    assert design.point_gains("dc", "designed", pt) == pytest.approx(
        (DESIGNED_GAINS["dc"].kp, DESIGNED_GAINS["dc"].ki)
    )
    fast = design.loop_point("dc", "polach-wet", 115 / 3.6, "peak")
    assert design.point_gains("dc", "designed", fast)[0] > 2 * DESIGNED_GAINS["dc"].kp
    assert design.point_gains("dc", "paper", fast) == PAPER_GAINS
    with pytest.raises(ValueError, match="gain_set = 'fast'.*'designed', 'paper'"):
        design.circuit_gains("dc", "fast")
    with pytest.raises(ValueError, match="drive = 'steam'"):
        design.circuit_gains("steam", "paper")


@pytest.mark.parametrize("gain_set", ["designed", "paper"])
def test_the_studys_loops_are_the_checks(gain_set):
    """circuit_loop / circuit_closed_loop rebuild the loop check() analyses (same schedule):
    equal margins, and check's dominant pole is one of the closed loop's poles."""
    cond, v, side = "polach-wet", 80 / 3.6, "peak"  # off the design point: the schedule acts
    row = design.circuit_check("dc-series", gain_set, (v,), (cond,), (side,))[0]
    loop = design.circuit_loop("dc-series", gain_set, cond, v, side)
    assert loop.phase_margin == pytest.approx(row.phase_margin, abs=1e-9)
    assert loop.gain_crossover == pytest.approx(row.crossover, rel=1e-9)
    assert loop.closed_loop_stable == row.stable
    closed = design.circuit_closed_loop("dc-series", gain_set, cond, v, side)
    poles = np.log(closed.poles().astype(complex)) / closed.dt
    assert np.min(np.abs(poles - row.dominant_pole)) < 1e-6 * abs(row.dominant_pole)


def test_loop_modes_weigh_what_the_loop_sees():
    """T = 9/((s + 1)(s + 10)) sampled, with a slow state (-0.1 /s) the output does not see:
    the modes are -1 and -10 /s with |R|/|Re p| = 1 and 0.1, and the unseen one weighs
    nothing, though it is the nearest the imaginary axis."""
    dt = 1e-3
    seen = control.ss(control.tf([9.0], [1.0, 11.0, 10.0]))
    a = np.zeros((3, 3))
    a[:2, :2] = seen.A
    a[2, 2] = -0.1
    b = np.vstack([seen.B, [[1.0]]])
    c = np.hstack([seen.C, [[0.0]]])
    closed = control.sample_system(control.ss(a, b, c, 0.0), dt, "zoh")
    modes = design.loop_modes(closed)
    by_pole = {round(m.pole.real, 6): m.weight for m in modes}
    assert set(by_pole) == {-1.0, -10.0, -0.1}
    # ZOH residues equal the continuous ones to O(p dt)
    assert by_pole[-1.0] == pytest.approx(1.0, rel=0.01)
    assert by_pole[-10.0] == pytest.approx(0.1, rel=0.01)
    assert by_pole[-0.1] < 1e-12
    assert design.dominant_mode(closed).pole.real == pytest.approx(-1.0, abs=1e-6)
    assert design.slowest_mode(closed, share=0.05).pole.real == pytest.approx(-1.0, abs=1e-6)
    assert design.slowest_mode(closed, share=0.5).pole.real == pytest.approx(-1.0, abs=1e-6)
    m = design.Mode(complex(-3.0, 4.0), 1.0)
    assert (m.frequency, m.damping, m.time_constant) == pytest.approx(
        (4 / (2 * math.pi), 0.6, 1 / 3)
    )


def test_dominant_mode_of_the_ac_loop_is_not_the_flux_mode():
    """LoopAnalysis.dominant_pole (nearest the axis) names the AC motor's flux mode, which the
    creep loop neither sees nor moves (the same with both gain sets); dominant_mode names the
    loop's own pair, which the gains do move."""
    loops = {gs: design.circuit_loop("ac", gs, *design.DESIGN_POINT) for gs in design.GAIN_SETS}
    nearest = [loops[gs].dominant_pole() for gs in design.GAIN_SETS]
    assert nearest[0] == pytest.approx(nearest[1], rel=1e-6)
    modes = [design.dominant_mode(loops[gs].closed_loop) for gs in design.GAIN_SETS]
    assert abs(modes[0].pole - modes[1].pole) > 1.0
    assert all(m.pole.real < 2 * nearest[0].real for m in modes)


def test_paper_gains_on_the_series_circuit_are_unstable_at_the_wet_point():
    closed = design.linear_prediction("paper", "fixed loads")
    mode = design.dominant_mode(closed)
    assert mode.pole.real > 0 and 0.9 < mode.frequency < 1.4
    assert design.dominant_mode(design.linear_prediction("designed")).pole.real < 0


def test_load_transfer_plant():
    """Without transfer it is the slip plant; with the load pattern's, a cut that lowers the
    traction gives the leading axle back load and lowers its creep further: a larger gain
    at zero frequency (near the peak the contact barely resists a creep change)."""
    pt = design.wet_point()
    base = design.slip_plant("dc-series", pt)
    same = design.load_transfer_plant("dc-series", "polach-wet", pt, transfer=np.zeros(6))
    assert np.allclose(same.A, base.A, rtol=1e-12, atol=0)
    lt = design.load_transfer_plant(
        "dc-series", "polach-wet", pt, params=parameter_set(design.COUPLED_PARAMS)
    )
    g0, g1 = (float(np.real(np.ravel(s.dcgain())[0])) for s in (base, lt))
    assert g0 < 0 and g1 < 1.2 * g0
    with pytest.raises(ValueError, match="needs all six"):
        design.load_transfer_plant("dc", "polach-wet", design.loop_point("dc", "polach-wet", 12.5))


# --- measurements of the coupled run, on signals of known answer ------------------------------
T = np.arange(0.0, 20.0, 2e-3)


def test_oscillation_frequency_of_a_sine_on_a_trend():
    y = 0.04 + 1e-3 * T + 3e-3 * np.sin(2 * math.pi * 0.9 * T + 0.3)
    assert design.oscillation_frequency(T, y) == pytest.approx(0.9, rel=3e-3)
    assert math.isnan(design.oscillation_frequency(T, T))


def test_decay_time_with_a_free_final_value():
    y = 0.0398 + 4e-3 * np.exp(-T / 5.7)
    tau, final = design.decay_time(T, y)
    assert tau == pytest.approx(5.7, rel=1e-4) and final == pytest.approx(0.0398, rel=1e-6)


def test_damped_oscillation_fit():
    y = 0.04 + 1e-5 * T + 2e-3 * np.exp(-0.46 * T) * np.cos(2 * math.pi * 1.13 * T + 1.0)
    sigma, f = design.damped_oscillation(T, y)
    assert sigma == pytest.approx(-0.46, rel=1e-3) and f == pytest.approx(1.13, rel=1e-4)


def test_law_is_linear():
    smooth = 0.03 + 0.005 * np.sin(2 * math.pi * T)  # falls at most 0.031 /s
    assert design.law_is_linear(T, smooth)
    assert not design.law_is_linear(T, np.maximum(smooth - 0.03, 0.0))  # clips at 0
    fast = 0.05 + 0.04 * np.sin(2 * math.pi * T)  # falls at up to 0.25 /s
    assert not design.law_is_linear(T, fast)  # beyond the 0.2 /s restore limit
    assert design.law_is_linear(T, fast, restore_rate=1.0)


# --- the command line ----------------------------------------------------------------------
def test_command_line(tmp_path, capsys, monkeypatch):
    """The command line passes its directory and --quick to ``write_report`` (the quick report
    itself is built once, by tests/studies/test_controllers_report_template.py)."""
    calls = []

    def write(out, quick=False):
        calls.append((Path(out), quick))
        return Path(out) / "controller_report.md"

    monkeypatch.setattr(design, "write_report", write)
    assert design.main(["--out", str(tmp_path), "--quick"]) == 0
    assert calls == [(tmp_path, True)]
    assert str(tmp_path / "controller_report.md") in capsys.readouterr().out
    assert design.main(["--out", str(tmp_path)]) == 0
    assert calls[-1] == (tmp_path, False)
