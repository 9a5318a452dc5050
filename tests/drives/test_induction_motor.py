"""Induction motor: dq model against the equivalent circuit; rated point; power balance."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from drives import (InductionMotor, InductionMotorParameters, breakdown,
                    equivalent_circuit_torque, rated_point, steady_state)

P = InductionMotorParameters()
WE = 2 * math.pi * P.rated_frequency
V_PEAK = math.sqrt(2) * P.rated_voltage / math.sqrt(3)

# the design targets, by hand from the public envelope figures and the assumed stage
# efficiencies (drives/envelope.py): rail power, corner, motor speed and torque there
GEAR, RADIUS, GEAR_EFFICIENCY = 90 / 17, 0.508, 0.98
RAIL_POWER = 3207e3 * 0.965 * 0.99 * 0.985 * 0.94 * 0.98          # 2780 kW
CORNER_SPEED = RAIL_POWER / 520e3                                  # 5.346 m/s
BASE_SPEED = CORNER_SPEED / RADIUS * GEAR                          # 55.72 rad/s
CONTINUOUS_TORQUE = 520e3 / 6 * RADIUS / GEAR / GEAR_EFFICIENCY    # 8486 N m per motor


def _settled_torque(slip, frame="synchronous"):
    """Voltage-fed at rated voltage and frequency, speed held, from zero state."""
    motor = InductionMotor(P)
    wm = (1 - slip) * WE / P.pole_pairs
    if frame == "synchronous":
        fun = lambda t, x: motor.derivatives(t, x, (V_PEAK, 0.0, wm, WE))
    else:  # stationary alpha-beta frame: sinusoidal voltages
        fun = lambda t, x: motor.derivatives(
            t, x, (V_PEAK * math.cos(WE * t), V_PEAK * math.sin(WE * t), wm, 0.0))
    # slowest electrical mode ~ sigma Ls / Rs = 175 ms: 7 s is 40 time constants (all time
    # constants of the per-unit machine scale as 1/frequency: 3 s at 42 Hz)
    t_end = 3.0 * 42.0 / P.rated_frequency
    sol = solve_ivp(fun, (0, t_end), np.zeros(4), method="LSODA", rtol=1e-10, atol=1e-9,
                    dense_output=True)
    assert sol.success
    if frame == "synchronous":
        return motor.torque(sol.y[:, -1])
    t = np.linspace(t_end - 1 / P.rated_frequency, t_end, 401)
    return np.mean([motor.torque(sol.sol(ti)) for ti in t])


@pytest.mark.parametrize("slip", [0.003, 0.0095, 0.03, 0.0507, 0.15, 0.4, -0.01])
def test_time_domain_settles_to_equivalent_circuit_torque(slip):
    # includes the breakdown slip (5.08 %), beyond breakdown (15 %, 40 %) and generating
    expected = float(equivalent_circuit_torque(P, slip))
    assert _settled_torque(slip) == pytest.approx(expected, rel=0.01)


def test_stationary_frame_gives_the_same_torque():
    slip = 0.02
    assert _settled_torque(slip, "stationary") == pytest.approx(
        float(equivalent_circuit_torque(P, slip)), rel=0.01)


def test_rated_point_matches_documented_figures():
    r = rated_point(P)
    # the design rule (drives/induction_motor.py): rated power = rail power / 6 / gear
    # efficiency at the corner's motor speed
    assert r.mechanical_power == pytest.approx(RAIL_POWER / 6 / GEAR_EFFICIENCY, rel=1e-3)
    assert r.mechanical_power == pytest.approx(P.rated_power, rel=1e-9)
    assert r.speed == pytest.approx(BASE_SPEED, rel=1e-3)
    assert r.torque == pytest.approx(CONTINUOUS_TORQUE, rel=1e-3)
    # documented in drives/induction_motor.py
    assert r.torque == pytest.approx(8488, abs=1)
    assert r.slip == pytest.approx(0.0095, abs=5e-5)
    assert r.current == pytest.approx(374.3, abs=0.1)
    assert r.power_factor == pytest.approx(0.874, abs=1e-3)
    assert r.speed * 30 / math.pi == pytest.approx(532, abs=1)
    assert r.efficiency == pytest.approx(0.979, abs=1e-3)
    assert r.rotor_flux == pytest.approx(5.84, abs=0.01)
    assert P.rotor_time_constant == pytest.approx(2.75, abs=0.01)
    assert 0.005 <= r.slip <= 0.02  # textbook range (MODEL.md 4)
    assert 2.0 <= r.breakdown_torque / r.torque <= 3.0
    # torque x speed = shaft power
    assert r.torque * r.speed == pytest.approx(r.mechanical_power, rel=1e-12)
    # synchronous speed = rated frequency / pole pairs, slip applied
    assert r.speed == pytest.approx((1 - r.slip) * WE / 2, rel=1e-12)


def test_rated_torque_covers_the_continuous_effort():
    """The continuous 520 kN at the corner, per motor through the gear with its loss, is within
    the continuous rating; and the rated speed is the corner's motor speed."""
    r = rated_point(P)
    assert r.torque >= CONTINUOUS_TORQUE
    assert r.speed == pytest.approx(BASE_SPEED, rel=5e-3)
    assert P.rated_power >= CONTINUOUS_TORQUE * BASE_SPEED


def test_volts_per_hertz_of_the_earlier_set_and_field_weakening_from_46_kmh():
    assert P.rated_voltage / P.rated_frequency == pytest.approx(2000 / 42, rel=1e-3)
    # full inverter voltage: 95 % of the 3000 V DC link's SVPWM linear range (phase peak
    # 3000/sqrt(3)), as line rms; reached at the V/Hz ratio's frequency
    v_line = 0.95 * 3000 / math.sqrt(3) * math.sqrt(3) / math.sqrt(2)
    f_full = v_line / (P.rated_voltage / P.rated_frequency)
    speed_kmh = 2 * math.pi * f_full / 2 / GEAR * RADIUS * 3.6
    assert 40.0 < speed_kmh < 50.0   # about 46 km/h: field weakening from there to 115 km/h


def test_breakdown_margin_in_field_weakening_at_top_speed():
    """At 115 km/h on the inverter's voltage limit the breakdown torque exceeds the
    constant-power torque P/w by more than 1.5."""
    v_line = 0.95 * 3000 / math.sqrt(3) * math.sqrt(3) / math.sqrt(2)   # 2015 V rms
    w_m = 115 / 3.6 / RADIUS * GEAR                                    # 332.9 rad/s
    t_need = P.rated_power / w_m                                       # 1420 N m
    f_sync = P.pole_pairs * w_m / (2 * math.pi)                        # 106.0 Hz
    t_bd, s_bd = breakdown(P, v_line, f_sync)
    assert t_bd / t_need > 1.5
    # at the operating frequency (the slip that gives t_need, a little above f_sync) too
    op = lambda f: float(equivalent_circuit_torque(P, 1 - f_sync / f, v_line, f)) - t_need
    f_op = brentq(op, f_sync * (1 + 1e-9), f_sync / (1 - s_bd))
    t_bd_op, _ = breakdown(P, v_line, f_op)
    assert t_bd_op / t_need == pytest.approx(2.65, abs=0.01)
    # independent check of the scaling: breakdown ~ (V/f)^2 for small Rs, against rated
    r = rated_point(P)
    ratio = (v_line / f_op) ** 2 / (P.rated_voltage / P.rated_frequency) ** 2
    assert t_bd_op == pytest.approx(r.breakdown_torque * ratio, rel=0.05)


def test_starting_current_at_rated_flux():
    """The 600 kN starting effort's torque (incl. gear loss) at rated rotor flux: i_d = psi/Lm,
    i_q = Te / (3/2 p Lm/Lr psi), |i| = 603 A peak, a short-time 1.14 x rated."""
    r = rated_point(P)
    t_start = 600e3 / 6 * RADIUS / GEAR / GEAR_EFFICIENCY   # 9791 N m
    i_d = r.rotor_flux / P.magnetizing_inductance
    i_q = t_start / (1.5 * P.pole_pairs * P.magnetizing_inductance / P.rotor_inductance
                     * r.rotor_flux)
    peak = math.hypot(i_d, i_q)
    assert peak == pytest.approx(603, abs=1)
    assert peak / (math.sqrt(2) * r.current) == pytest.approx(1.14, abs=0.01)
    # the rated point's own current is the same construction at the rated torque
    assert math.hypot(i_d, r.torque / (P.torque_constant * r.rotor_flux)) == pytest.approx(
        math.sqrt(2) * r.current, rel=0.01)


def test_per_unit_values_within_textbook_ranges():
    r = rated_point(P)
    z_base = P.rated_voltage / math.sqrt(3) / r.current
    pu = lambda ohm: ohm / z_base
    # the per-unit machine of the earlier set (drives/induction_motor.py), to 1 %
    for value, target in ((P.stator_resistance, 0.0098), (P.rotor_resistance, 0.0098),
                          (WE * P.stator_leakage_inductance, 0.098),
                          (WE * P.rotor_leakage_inductance, 0.098),
                          (WE * P.magnetizing_inductance, 2.93)):
        assert pu(value) == pytest.approx(target, rel=0.01)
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
