"""AC drive: FOC torque step with the averaged inverter; carrier ripple with the switching one."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from drives import ACDrive, InverterParameters, voltage_limit
from drives.simulate import integrate_fixed_step

VDC = 3000.0


def _averaged_step(drive, torque_from, torque_to, speed, t_end):
    x0 = drive.initial_state(torque_from, speed, VDC)
    u = np.array([torque_to, speed, VDC])
    sol = solve_ivp(lambda t, x: drive.derivatives(t, x, u), (0, t_end), x0, method="LSODA",
                    rtol=1e-9, atol=1e-9, dense_output=True, max_step=1e-4)
    assert sol.success
    t = np.linspace(0, t_end, 4001)
    return t, np.array([drive.outputs(ti, sol.sol(ti), u) for ti in t]), sol


def test_torque_step_is_first_order_and_settles_in_a_few_ms():
    drive = ACDrive()
    wc = drive.controller.params.current_bandwidth
    t0, t1, speed = 2000.0, 4000.0, 50.0
    t, y, sol = _averaged_step(drive, t0, t1, speed, 0.03)
    torque = y[:, 0]
    # design (pole-zero cancellation, flux held): first order with time constant 1/wc
    assert np.max(np.abs(torque - (t1 + (t0 - t1) * np.exp(-wc * t)))) < 0.01 * (t1 - t0)
    outside = np.abs(torque - t1) > 0.02 * (t1 - t0)
    settling = t[np.nonzero(outside)[0][-1] + 1]
    assert settling == pytest.approx(4 / wc, rel=0.05)  # 2 % settling 6.2-6.4 ms
    assert settling < 7e-3
    assert torque[-1] == pytest.approx(t1, rel=1e-4)
    # the rotor flux stays at its reference through the step (orientation holds)
    assert np.ptp(y[:, 3]) < 1e-3 * y[0, 3]


def test_steady_torque_equals_reference_over_rotor_time_constants():
    drive = ACDrive()
    t, y, _ = _averaged_step(drive, 1000.0, 3000.0, 80.0, 3.0)  # 2.5 rotor time constants
    assert y[-1, 0] == pytest.approx(3000.0, rel=1e-4)


def test_rated_speed_step_respects_voltage_limit():
    drive = ACDrive()
    t, y, _ = _averaged_step(drive, 2000.0, 4094.0, 130.7, 0.05)
    magnitude = np.hypot(y[:, 4], y[:, 5])
    assert np.max(magnitude) == pytest.approx(voltage_limit(VDC))  # limit reached ...
    assert np.all(magnitude <= voltage_limit(VDC) * (1 + 1e-12))  # ... never exceeded
    assert y[-1, 0] == pytest.approx(4094.0, rel=1e-3)            # anti-windup: no long tail
    assert np.max(y[:, 0]) < 4094.0 * 1.01


def test_inverter_delay_keeps_the_loop_stable_and_accurate():
    drive = ACDrive(inverter=InverterParameters(delay=1.5e-3))
    assert drive.state_names[-2:] == ("inverter_voltage_d", "inverter_voltage_q")
    t, y, _ = _averaged_step(drive, 2000.0, 4000.0, 50.0, 0.1)
    assert y[-1, 0] == pytest.approx(4000.0, rel=1e-3)
    assert np.max(y[:, 0]) < 4000.0 * 1.25


def test_starting_torque_fits_current_limit():
    drive = ACDrive()
    start = 600e3 / 6 * 0.508 / (90 / 17)  # 9.6 kN m per motor for 600 kN
    x = drive.initial_state(start, 0.5)
    assert drive.torque(x) == pytest.approx(start, rel=1e-9)
    assert math.hypot(x[0], x[1]) <= drive.controller.params.max_current


def test_linearization_has_current_loop_poles_at_bandwidth():
    drive = ACDrive()
    wc = drive.controller.params.current_bandwidth
    sys = drive.linearize(3000.0, 100.0)
    assert list(sys.state_labels) == list(drive.state_names)
    poles = np.linalg.eigvals(sys.A)
    # field angle: a pure integrator (0); all others stable; the current-loop pair at -wc
    assert np.sum(np.abs(poles) < 1e-6) == 1
    assert np.all(poles.real[np.abs(poles) >= 1e-6] < 0)
    assert np.sum(np.isclose(poles, -wc, rtol=1e-3)) == 2


def test_switching_drive_cannot_be_linearized():
    with pytest.raises(ValueError, match="averaged"):
        ACDrive(fidelity="switching").linearize(3000.0, 100.0)


def _switching_run(carrier, torque=4000.0, speed=100.0, t_end=0.1, dt=1e-5):
    drive = ACDrive(fidelity="switching", inverter=InverterParameters(switching_frequency=carrier))
    x0 = drive.initial_state(torque, speed, VDC)
    u = np.array([torque, speed, VDC])
    t, x = integrate_fixed_step(lambda t, x: drive.derivatives(t, x, u), (0, t_end), x0, dt)
    keep = t >= 0.02
    y = np.array([drive.torque(xi) for xi in x[keep]])
    f_e = drive.outputs(0.0, x0, u)[6] / (2 * math.pi)
    return y, dt, f_e


def _band_amplitude(y, dt, centre, half_width):
    spec = 2 * np.abs(np.fft.rfft(y - y.mean())) / len(y)
    f = np.fft.rfftfreq(len(y), dt)
    band = np.abs(f - centre) <= half_width
    return np.sqrt(np.sum(spec[band] ** 2)), f[band][np.argmax(spec[band])]


def test_switching_inverter_torque_ripple_at_carrier_harmonics():
    carrier = 1000.0
    y, dt, f_e = _switching_run(carrier)
    assert y.mean() == pytest.approx(4000.0, rel=0.01)  # mean torque right
    # SVPWM torque ripple sits at 2 f_c and at f_c +- 3 f_e (f_e = 32 Hz here)
    a2, f2 = _band_amplitude(y, dt, 2 * carrier, 4 * f_e)
    a1, _ = _band_amplitude(y, dt, carrier, 4 * f_e)
    low, _ = _band_amplitude(y, dt, 250.0, 200.0)  # 50-450 Hz, no carrier content
    assert f2 == pytest.approx(2 * carrier, abs=15)
    assert a2 > 0.03 * y.mean()      # measured ~7 % (280 N m) of the mean
    assert a1 > 0.005 * y.mean()     # sidebands ~1.5 %
    assert a2 > 5 * low
    assert np.ptp(y) > 0.1 * y.mean()


def test_ripple_follows_the_carrier_frequency():
    carrier = 750.0
    y, dt, f_e = _switching_run(carrier, t_end=0.08)
    _, f2 = _band_amplitude(y, dt, 2 * carrier, 4 * f_e)
    a_old, _ = _band_amplitude(y, dt, 2000.0, 2 * f_e)
    a_new, _ = _band_amplitude(y, dt, 1500.0, 2 * f_e)
    assert f2 == pytest.approx(2 * carrier, abs=20)
    assert a_new > 10 * a_old
    assert y.mean() == pytest.approx(4000.0, rel=0.01)
