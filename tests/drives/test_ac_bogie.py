"""The AC inverter per bogie: three induction motors in parallel on one voltage and frequency,
against the single-motor drive and the closed forms of POWER_CIRCUITS.md (2.2, 4.3, 4.8)."""
import numpy as np
import pytest

from drives import ACDrive, InductionMotorParameters
from drives.ac_bogie import BogieInverterCircuit, parallel_machine
from drives.foc import OverCurrentTrip

SPEED = 130.3


def _settle(c, x, commands, speeds, seconds, dt=2e-3):
    for k in range(int(round(seconds / dt))):
        x, torque = c.step(k * dt, x, commands, speeds, dt)
    return x, torque


def test_parallel_machine_is_the_three_motors_at_one_speed():
    m = InductionMotorParameters()
    eq = parallel_machine(m, 3)
    assert eq.torque_constant == pytest.approx(m.torque_constant)      # Lm/Lr kept
    assert eq.rotor_time_constant == pytest.approx(m.rotor_time_constant)
    assert eq.leakage_factor == pytest.approx(m.leakage_factor)


def test_a_bogie_at_equal_speeds_follows_the_per_axle_drive():
    """Identical motors at one speed: the bogie inverter designed on the parallel machine gives
    each motor the per-axle drive's torque response to a step (same loops, scaled)."""
    c = BogieInverterCircuit()
    x = c.initial_state(np.full(6, 2000.0), np.full(6, SPEED))
    drive = ACDrive()
    xa = drive.initial_state(2000.0, SPEED)[:, None]
    u = np.array([[3500.0], [SPEED], [drive.nominal_dc_link_voltage]])
    from drives import compiled
    for k in range(30):
        x, torque = c.step(k * 1e-3, x, np.full(6, 3500.0), np.full(6, SPEED), 1e-3)
        xa, single = compiled.step(drive, k * 1e-3, xa, u, 1e-3, 1, "rk4")
        # the same loops, scaled: measured 1.3e-15 relative (was rtol 1e-6)
        assert np.allclose(torque, single[0], rtol=1e-13, atol=0.0)


def test_diameter_mismatch_splits_the_torque_as_mismatch_over_slip():
    """Axle 1's wheel 0.1 % smaller spins 0.1 % faster at one ground speed: at one stator
    frequency its slip is smaller, (T_other - T_1)/T = (dr/r)/s (POWER_CIRCUITS.md 2.2)."""
    c = BogieInverterCircuit()
    speeds = np.full(6, SPEED)
    x = c.initial_state(np.full(6, 3557.0), speeds)
    series = c.series(x[None], speeds[None], np.full((1, 6), 3557.0))
    slip = 1 - c.motor.params.pole_pairs * SPEED / (2 * np.pi * series["stator_frequency"][0, 0])
    mismatch = 1e-3
    speeds[0] *= 1 + mismatch
    x, torque = _settle(c, x, np.full(6, 3557.0), speeds, 6.0)
    imbalance = (torque[1] - torque[0]) / torque[:3].mean()
    assert imbalance == pytest.approx(mismatch / slip, rel=0.10)
    # the other bogie does not see it: measured 5.5e-14 (was rtol 1e-6)
    assert np.allclose(torque[3:], 3557.0, rtol=1e-11, atol=0.0)


def test_a_slipping_axle_loses_torque_by_itself_and_the_others_take_it():
    """One axle faster by half the slip: at the shared frequency (set from the mean speed) its
    slip is s - 2 d/3 and the others' s + d/3; torque ~ slip near the operating point and the
    inverter regulates the sum, so T_1/T_0 = 1 - 2 d/(3 s), T_other/T_0 = 1 + d/(3 s): the
    slipping axle unloads itself without any cut (stiffness about 1/s)."""
    c = BogieInverterCircuit()
    speeds = np.full(6, SPEED)
    x = c.initial_state(np.full(6, 3557.0), speeds)
    series = c.series(x[None], speeds[None], np.full((1, 6), 3557.0))
    slip = 1 - c.motor.params.pole_pairs * SPEED / (2 * np.pi * series["stator_frequency"][0, 0])
    d = slip / 2
    speeds[0] *= 1 + d
    x, torque = _settle(c, x, np.full(6, 3557.0), speeds, 6.0)
    assert torque[0] / 3557.0 == pytest.approx(1 - 2 * d / (3 * slip), rel=0.02)
    assert torque[1] / 3557.0 == pytest.approx(1 + d / (3 * slip), rel=0.02)
    assert torque[:3].sum() == pytest.approx(3 * 3557.0, rel=0.01)


def test_inverter_trips_on_the_sum_of_its_motors_currents():
    c = BogieInverterCircuit()
    x = c.initial_state(np.full(6, 3557.0), np.full(6, SPEED))
    c.protect(0.0, x)
    x[0] += 3 * c.controller.trip_current
    with pytest.raises(OverCurrentTrip, match="axle 1"):
        c.protect(0.5, x)
    with pytest.raises(ValueError, match="speed_reference"):
        BogieInverterCircuit(speed_reference="max")


def test_min_speed_reference_runs_the_bogie_controller_on_its_slowest_axle():
    """speed_reference='min' (the conventional choice, module docstring): the bogie's
    controller sees the slowest of its three motor speeds. Its state derivatives (the kernel)
    are those of a 'mean' controller whose three motors all run at that slowest speed, and
    its frame speed is p x that speed plus the slip frequency; the recorded stator frequency
    (numpy path, ``series``) is that frame speed / 2 pi."""
    from drives.ac_bogie import MOTORS_PER_BOGIE, bogie_rates
    lowest, mean = BogieInverterCircuit(speed_reference="min"), BogieInverterCircuit()
    speeds = np.array([131.0, 129.5, 130.2, 120.0, 121.5, 119.0])
    commands = np.full(6, 3557.0)
    x = lowest.initial_state(commands, speeds)
    block = 4 * MOTORS_PER_BOGIE + 5

    def rates(circuit, motor_speeds):
        dx, torque = np.empty(len(x)), np.empty(6)
        bogie_rates(0.0, x, circuit.hold(commands, motor_speeds).copy(), circuit.constants, dx,
                    torque)
        return dx

    dx_min = rates(lowest, speeds)
    slowest = np.repeat([speeds[:3].min(), speeds[3:].min()], 3)
    dx_ref = rates(mean, slowest)
    dx_mean = rates(mean, speeds)
    freq = lowest.series(x[None], speeds[None], commands[None])["stator_frequency"][0]
    for b in range(2):
        ctl = slice(b * block + 4 * MOTORS_PER_BOGIE, (b + 1) * block)
        assert np.allclose(dx_min[ctl], dx_ref[ctl], rtol=1e-14, atol=1e-12)
        w_e = dx_min[ctl][2]
        group = speeds[3 * b:3 * b + 3]
        assert w_e - dx_mean[ctl][2] == pytest.approx(
            lowest.motor.params.pole_pairs * (group.min() - group.mean()), rel=1e-9)
        assert np.allclose(freq[3 * b:3 * b + 3], w_e / (2 * np.pi), rtol=1e-12)
