"""Induction motor: dq model against the equivalent circuit; rated point; power balance."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from drives import (InductionMotor, InductionMotorParameters, breakdown,
                    equivalent_circuit_torque, rated_point, steady_state)

P = InductionMotorParameters()
WE = 2 * math.pi * P.rated_frequency
V_PEAK = math.sqrt(2) * P.rated_voltage / math.sqrt(3)


def _settled_torque(slip, frame="synchronous"):
    """Voltage-fed at rated voltage and frequency, speed held, from zero state."""
    motor = InductionMotor(P)
    wm = (1 - slip) * WE / P.pole_pairs
    if frame == "synchronous":
        fun = lambda t, x: motor.derivatives(t, x, (V_PEAK, 0.0, wm, WE))
    else:  # stationary alpha-beta frame: sinusoidal voltages
        fun = lambda t, x: motor.derivatives(
            t, x, (V_PEAK * math.cos(WE * t), V_PEAK * math.sin(WE * t), wm, 0.0))
    t_end = 3.0  # slowest electrical mode ~ sigma Ls / Rs = 75 ms: 40 time constants
    sol = solve_ivp(fun, (0, t_end), np.zeros(4), method="LSODA", rtol=1e-10, atol=1e-9,
                    dense_output=True)
    assert sol.success
    if frame == "synchronous":
        return motor.torque(sol.y[:, -1])
    t = np.linspace(t_end - 1 / P.rated_frequency, t_end, 401)
    return np.mean([motor.torque(sol.sol(ti)) for ti in t])


@pytest.mark.parametrize("slip", [0.003, 0.0095, 0.03, 0.0507, 0.15, 0.4, -0.01])
def test_time_domain_settles_to_equivalent_circuit_torque(slip):
    # includes the breakdown slip (5.07 %), beyond breakdown (15 %, 40 %) and generating
    expected = float(equivalent_circuit_torque(P, slip))
    assert _settled_torque(slip) == pytest.approx(expected, rel=0.01)


def test_stationary_frame_gives_the_same_torque():
    slip = 0.02
    assert _settled_torque(slip, "stationary") == pytest.approx(
        float(equivalent_circuit_torque(P, slip)), rel=0.01)


def test_rated_point_matches_documented_figures():
    r = rated_point(P)
    # documented in drives/induction_motor.py (and found independently by a hand design script)
    assert r.mechanical_power == pytest.approx(535e3, rel=1e-9)
    assert r.torque == pytest.approx(4094, abs=1)
    assert r.slip == pytest.approx(0.0095, abs=5e-5)
    assert r.current == pytest.approx(180.5, abs=0.1)
    assert r.power_factor == pytest.approx(0.874, abs=1e-3)
    assert r.speed * 30 / math.pi == pytest.approx(1248, abs=1)
    assert 0.005 <= r.slip <= 0.02  # textbook range (MODEL.md 4)
    assert 2.0 <= r.breakdown_torque / r.torque <= 3.0
    # torque x speed = shaft power
    assert r.torque * r.speed == pytest.approx(r.mechanical_power, rel=1e-12)
    # near 45 km/h at the motor: 1245 rpm
    assert abs(r.speed * 30 / math.pi - 1245) < 10


def test_per_unit_values_within_textbook_ranges():
    r = rated_point(P)
    z_base = P.rated_voltage / math.sqrt(3) / r.current
    pu = lambda ohm: ohm / z_base
    assert 0.005 <= pu(P.stator_resistance) <= 0.02
    assert 0.005 <= pu(P.rotor_resistance) <= 0.02
    assert 0.08 <= pu(WE * P.stator_leakage_inductance) <= 0.15
    assert 0.08 <= pu(WE * P.rotor_leakage_inductance) <= 0.15
    assert 2.5 <= pu(WE * P.magnetizing_inductance) <= 4.0


def test_breakdown_formula_is_the_torque_maximum():
    res = minimize_scalar(lambda s: -float(equivalent_circuit_torque(P, s)),
                          bounds=(1e-3, 0.5), method="bounded", options={"xatol": 1e-9})
    t_bd, s_bd = breakdown(P)
    assert -res.fun == pytest.approx(t_bd, rel=1e-6)
    assert res.x == pytest.approx(s_bd, rel=1e-3)


@pytest.mark.parametrize("slip", [0.005, 0.02, 0.2, -0.02])
def test_power_balance(slip):
    s = steady_state(P, slip)
    # air-gap power = torque x synchronous speed; mechanical = (1 - s) air-gap
    assert s.air_gap_power == pytest.approx(s.torque * WE / P.pole_pairs, rel=1e-12)
    assert s.mechanical_power == pytest.approx(s.torque * s.speed, rel=1e-12)
    # input = air gap + stator copper loss (no iron loss in the model)
    assert s.input_power == pytest.approx(
        s.air_gap_power + 3 * s.current ** 2 * P.stator_resistance, rel=1e-9)
    # input = 3 V I cos(phi)
    assert s.input_power == pytest.approx(
        3 * P.rated_voltage / math.sqrt(3) * s.current * s.power_factor, rel=1e-9)


def test_rotor_flux_matches_dq_steady_state():
    # |psi_r| from the equivalent circuit equals the dq steady state at the same slip
    slip = 0.0095
    motor = InductionMotor(P)
    wm = (1 - slip) * WE / P.pole_pairs
    # linear steady state of the synchronous-frame model: solve A x + b = 0 by least squares
    f = lambda x: motor.derivatives(0.0, x, (V_PEAK, 0.0, wm, WE))
    b = f(np.zeros(4))
    a = np.column_stack([f(e) - b for e in np.eye(4)])
    x = np.linalg.solve(a, -b)
    assert math.hypot(x[2], x[3]) == pytest.approx(float(steady_state(P, slip).rotor_flux), rel=1e-9)
    assert math.hypot(x[0], x[1]) / math.sqrt(2) == pytest.approx(
        float(steady_state(P, slip).current), rel=1e-9)
