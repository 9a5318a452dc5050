"""The DC locomotive's power circuit against closed forms: series motors in parallel on one
alternator (docs/references/POWER_CIRCUITS.md section 4), the excitation loop, the power
balance."""

import math

import numpy as np
import pytest

from drives.dc_series import MainAlternatorParameters, SeriesCircuit
from drives.series_motor import (
    SeriesMotorParameters,
    current_for_torque,
    flux_constant,
    steady_current,
    stiffness_index,
)

SPEED = 130.3  # motor speed at 45 km/h [rad/s]


def _settle(circuit, x, commands, speeds, seconds, dt=2e-3):
    for k in range(int(round(seconds / dt))):
        x, torque = circuit.step(k * dt, x, commands, speeds, dt)
    return x, torque


def test_rating_is_the_continuous_effort_at_the_continuous_current():
    p = SeriesMotorParameters()
    need = 520e3 / 6 * 0.508 / (90 / 17) / 0.98  # N m, the continuous effort incl. gear loss
    assert p.continuous_torque == pytest.approx(need, rel=1e-9)
    # the starting effort (600 kN) within the short-time current
    start = current_for_torque(p, 600e3 / 6 * 0.508 / (90 / 17) / 0.98)
    assert p.continuous_current < start < p.max_current
    # current_for_torque inverts K(beta i) i
    i = current_for_torque(p, 5000.0)
    assert float(
        flux_constant(i, p.saturated_flux_constant, p.saturation_current)
    ) * i == pytest.approx(5000.0, rel=1e-12)


def test_equal_speeds_share_the_current_equally():
    c = SeriesCircuit()
    commands = np.full(6, 3000.0)
    x = c.initial_state(commands, np.full(6, SPEED))
    x, torque = _settle(c, x, commands, np.full(6, SPEED), 0.5)
    currents = c.motor_current(x)
    # measured: spread 0, torque and bus current within 1.1e-16 (were 1e-9, 1e-6, 1e-9)
    assert np.ptp(currents) < 1e-13 * currents.mean()
    assert np.allclose(torque, 3000.0, rtol=1e-13, atol=0.0)
    assert currents.sum() == pytest.approx(c.current_reference(commands), rel=1e-13)


@pytest.mark.parametrize("faster", [0.01, 0.05, 0.10])
def test_unsaturated_motors_share_current_and_torque_as_the_closed_form(faster):
    """K = c i (knee far above the current): I_1/I_j = (R + c w_j)/(R + c w_1) exactly and
    T_1/T_j = (I_1/I_j)^2 ~ (w_j/w_1)^2 for small R, whether the bus holds V or the current."""
    motor = SeriesMotorParameters(saturation_current=1e7, saturated_flux_constant=1.78e5)
    c_lin = motor.saturated_flux_constant / motor.saturation_current  # 0.0178 V s/(rad A)
    circuit = SeriesCircuit(motor=motor, alternator=MainAlternatorParameters(max_emf=5000.0))
    speeds = np.full(6, 40.0)
    speeds[0] *= 1 + faster
    x = circuit.initial_state(np.full(6, 7480.0), np.full(6, 40.0))
    x, torque = _settle(circuit, x, np.full(6, 7480.0), speeds, 3.0)
    i = circuit.motor_current(x)
    r = motor.resistance
    assert i[0] / i[1] == pytest.approx(
        (r + c_lin * speeds[1]) / (r + c_lin * speeds[0]), rel=2e-5
    )  # 3 s = 10 excitation time constants
    assert torque[0] / torque[1] == pytest.approx((i[0] / i[1]) ** 2, rel=1e-3)  # K ~ c i
    # the worked case of docs/references/POWER_CIRCUITS.md 4.4 (R = 0.03 ohm, c w = 0.71 ohm):
    # T1/T_other
    expected = {0.01: 0.981, 0.05: 0.911, 0.10: 0.833}[faster]
    assert torque[0] / torque[1] == pytest.approx(expected, abs=1e-3)
    assert torque[0] / torque[1] == pytest.approx(1 / (1 + faster) ** 2, rel=0.01)


@pytest.mark.parametrize("current", [300.0, 1050.0, 3000.0])
def test_stiffness_index_on_a_stiff_bus_is_the_closed_form(current):
    """n = -(dT/T)/(dw/w) at fixed voltage = (1 + m)/(m + rho)
    (docs/references/POWER_CIRCUITS.md 4.2)."""
    p = SeriesMotorParameters()
    volts = p.flux_constant_at(current) * SPEED + p.resistance * current
    torque = lambda w: (lambda i: p.flux_constant_at(i) * i)(steady_current(p, volts, w))
    h = 1e-5
    n_fd = -(math.log(torque(SPEED * (1 + h))) - math.log(torque(SPEED * (1 - h)))) / (2 * h)
    assert n_fd == pytest.approx(stiffness_index(p, current, SPEED), rel=1e-6)
    # about 2 unsaturated (light load), rising with saturation: 2.2 / 2.8 / 4.0 here
    assert 1.9 < stiffness_index(p, 10.0, SPEED) < 2.0
    assert (
        stiffness_index(p, 300.0, SPEED)
        < stiffness_index(p, 1050.0, SPEED)
        < stiffness_index(p, 3000.0, SPEED)
    )


def test_bus_power_is_the_motors_mechanical_power_and_copper_loss():
    """Steady state with one axle 5 % fast: V_bus I_dc = sum (T w + R I^2) (the torque K I and
    the back-EMF K w from one flux constant), and the alternator EMF carries the rectifier's
    lossless commutation drop on top."""
    c = SeriesCircuit()
    speeds = np.full(6, SPEED)
    speeds[0] *= 1.05
    x = c.initial_state(np.full(6, 3557.0), speeds)
    x, torque = _settle(c, x, np.full(6, 3557.0), speeds, 2.0)
    i = c.motor_current(x)
    bus = float(c.bus_voltage(x)) * i.sum()
    motors = float(np.sum(torque * speeds + c.motor.resistance * i**2))
    assert bus == pytest.approx(motors, rel=1e-13)  # measured 0 (exact to round-off), was 1e-6
    emf = x[6]
    assert emf * i.sum() - bus == pytest.approx(
        c.alternator.commutation_resistance * i.sum() ** 2, rel=1e-12
    )  # measured 1e-16
    assert np.max(np.abs(c.derivatives(0.0, x, np.full(6, 3557.0), speeds))) < 1e-3


def test_excitation_step_follows_the_closed_loop_model():
    """A smaller torque command at fixed speeds: with the PI cancelling the field's time
    constant, the loop is 1/(tau_exc s (1 + tau_m s)), tau_m = L(I)/(R + w beta K' + n R_c)
    the motors' own current lag; the bus current follows 1/(tau_exc tau_m s^2 + tau_exc s + 1)
    (first order, 1 - exp(-t/tau_exc), when tau_m << tau_exc)."""
    from scipy.signal import lti, step

    for tau in (0.1, 0.3, 1.0):
        c = SeriesCircuit(alternator=MainAlternatorParameters(excitation_time_constant=tau))
        m = c.motor
        speeds = np.full(6, SPEED)
        x = c.initial_state(np.full(6, 3557.0), speeds)
        start = c.motor_current(x).sum()
        target = c.current_reference(np.full(6, 3000.0))
        dt, out = 2e-3, []
        for k in range(int(4 * tau / dt)):
            x, _ = c.step(k * dt, x, np.full(6, 3000.0), speeds, dt)
            out.append(c.motor_current(x).sum())
        t = dt * np.arange(1, len(out) + 1)
        response = (np.array(out) - start) / (target - start)
        i = 0.5 * (start + target) / 6  # the motors' lag at the middle of the step
        ratio = m.saturation_current / (m.saturation_current + m.field_fraction * i)
        inductance = m.armature_inductance + m.field_fraction * m.field_inductance * ratio**2
        slope = m.saturated_flux_constant * ratio**2 / m.saturation_current
        tau_m = inductance / (
            m.resistance
            + SPEED * m.field_fraction * slope
            + 6 * c.alternator.commutation_resistance
        )
        _, model = step(lti([1.0], [tau * tau_m, tau, 1.0]), T=np.concatenate([[0.0], t]))
        model = model[1:]
        assert np.max(np.abs(response - model)) < 0.01, tau
        # and the first-order model, off by the order of tau_m / tau (0.06 at 0.1 s)
        late = t > 0.3 * tau
        first = 1 - np.exp(-t / tau)
        assert np.max(np.abs(response[late] - first[late])) < tau_m / tau, tau


def test_a_common_cut_reduces_all_six_currents_with_the_excitation():
    """The common actuator (docs/references/POWER_CIRCUITS.md 1.4): a cut of the excitation
    demand lowers every motor's current, not only the slipping axle's."""
    c = SeriesCircuit()
    speeds = np.full(6, SPEED)
    speeds[0] *= 1.02
    x = c.initial_state(np.full(6, 3557.0), speeds)
    before = c.motor_current(x)
    x, _ = _settle(c, x, np.full(6, 0.7 * 3557.0), speeds, 1.5)
    after = c.motor_current(x)
    assert np.all(after < 0.9 * before)


def test_bad_parameters_and_infeasible_points_are_refused():
    with pytest.raises(
        ValueError,
        match=r"SeriesMotorParameters.field_fraction = 1.5 \(a fraction: 1.5 = 150 %\) is "
        r"outside the allowed range \(0.0, 1.0\]",
    ):
        SeriesMotorParameters(field_fraction=1.5)
    with pytest.raises(ValueError, match="max_current"):
        SeriesMotorParameters(max_current=500.0)
    with pytest.raises(ValueError, match="excitation_time_constant"):
        MainAlternatorParameters(excitation_time_constant=0.0)
    with pytest.raises(ValueError, match="max_emf"):
        SeriesCircuit().initial_state(np.full(6, 3557.0), np.full(6, 600.0))


@pytest.mark.parametrize("current", [1.0, 300.0, 1050.0, 2500.0])
def test_froehlich_flux_is_odd_so_the_series_torque_does_not_reverse(current):
    """K(i_f) = K_s i_f/(I_k + |i_f|) is odd (drives/series_motor.py: 'the flux follows the
    field current'): a series motor whose current reverses reverses its field too, so its
    torque K(beta i) i keeps its sign and its back-EMF K w reverses (the textbook reason a
    series motor runs on AC), at any saturation; the closed form by hand."""
    from drives.series_motor import series_motor

    p = SeriesMotorParameters()
    ks, knee, beta = p.saturated_flux_constant, p.saturation_current, p.field_fraction
    hand = ks * beta * current / (knee + beta * current)
    assert float(flux_constant(beta * current, ks, knee)) == pytest.approx(hand, rel=1e-14)
    assert float(flux_constant(-beta * current, ks, knee)) == pytest.approx(-hand, rel=1e-14)
    forward = series_motor(current, 500.0, SPEED, *p.kernel_constants)
    backward = series_motor(-current, 500.0, SPEED, *p.kernel_constants)
    assert backward[1] == pytest.approx(forward[1], rel=1e-14) and forward[1] > 0  # torque
    assert backward[2] == pytest.approx(-forward[2], rel=1e-14)  # back-EMF
    c = SeriesCircuit()
    x = np.zeros(len(c.state_names))
    x[:6] = current
    assert np.allclose(c.torque(-x), c.torque(x), rtol=1e-14)


def test_a_standstill_start_has_its_steady_state_for_any_resistance():
    """At standstill the back-EMF is nil and the steady current is V/R exactly; the root finder
    used to be handed the bracket [0, V/R], whose end is zero to rounding of either sign, and
    refused some resistances ("f(a) and f(b) must have different signs": a register sample,
    R_a 0.0187 ohm, beta 0.833, R_f 0.008 ohm, stopped the uncertainty study's start)."""
    from drives.series_motor import SeriesMotorParameters

    rng = np.random.default_rng(7)
    for _ in range(200):
        p = SeriesMotorParameters(
            armature_resistance=float(rng.uniform(0.014, 0.028)),
            field_resistance=float(rng.uniform(0.006, 0.012)),
            field_fraction=float(rng.uniform(0.5, 1.0)),
        )
        volts = float(rng.uniform(1.0, 60.0))
        assert steady_current(p, volts, 0.0) == pytest.approx(volts / p.resistance, rel=1e-12)
        backward = steady_current(p, volts, -1.0)  # rolling back: more current than V/R
        assert backward > volts / p.resistance
        assert p.flux_constant_at(backward) * -1.0 + p.resistance * backward == pytest.approx(
            volts, rel=1e-9
        )
    failing = SeriesMotorParameters(
        armature_resistance=0.018666666666666668,
        field_resistance=0.008,
        field_fraction=0.8333333333333333,
    )
    circuit = SeriesCircuit(motor=failing)
    x = circuit.initial_state(np.full(6, 9000.0), np.zeros(6))
    assert np.allclose(circuit.torque(x), 9000.0, rtol=1e-6)
