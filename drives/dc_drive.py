"""DC traction drive: fixed-field motor + armature-current PI regulator with voltage limit.

Design rule (pole-zero cancellation): the plant from voltage to current is 1/(L s + R) once the
back-EMF k_phi omega is fed forward. The PI ``Kp + Ki/s`` with ``Kp = wc L`` and ``Ki = wc R``
puts its zero on the plant pole -R/L, so the closed current loop is exactly first order,
``Ia/Ia_ref = wc/(s + wc)``: time constant 1/wc, bandwidth wc. Default ``wc = 2 pi 20 Hz``
(8.0 ms). The output is clipped to ``[-V_dc, V_dc]``; back-calculation anti-windup with tracking
time ``Tt = Ti = kp/ki = L/R`` (the integral time) relaxes the integrator towards the value
the limit voltage needs, so the loop leaves the limit without overshoot. The torque reference becomes the current
reference ``Te_ref / k_phi`` clipped to the motor's ``max_current``.

Example
-------
>>> import numpy as np
>>> from drives import DCDrive
>>> drive = DCDrive()
>>> x = drive.initial_state(4104.0, 130.4)
>>> round(drive.torque(x))
4104
>>> drive.gains.kp, round(drive.gains.ki, 3)
(0.12566370614359174, 3.77)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drives._parameters import Parameters, param
from drives.base import TractionDrive
from drives.dc_motor import DCMotor, DCMotorParameters


@dataclass(frozen=True)
class DCDriveParameters(Parameters):
    """Converter and current-regulator settings of the DC drive."""

    current_bandwidth: float = param(
        2 * math.pi * 20.0, "rad/s", "assumed: crossover about 1/18 of the 360 Hz ripple of a "
        "6-pulse phase-controlled rectifier on a 60 Hz alternator", 0.0, 1e5)
    dc_link_voltage: float = param(
        1800.0, "V", "assumed: nominal converter voltage; with a fixed field, 115 km/h needs "
        "k_phi x 333.6 rad/s = 1711 V plus the armature drop", 0.0, 1e5)


@dataclass(frozen=True)
class CurrentRegulatorGains:
    """PI gains: ``kp`` [V/A], ``ki`` [V/(A s)], back-calculation ``tracking_time`` [s]."""

    kp: float
    ki: float
    tracking_time: float


def design_current_regulator(motor: DCMotorParameters, bandwidth: float) -> CurrentRegulatorGains:
    """PI gains by pole-zero cancellation: ``kp = wc L``, ``ki = wc R``, ``Tt = L/R``.

    Parameters
    ----------
    motor : DCMotorParameters
    bandwidth : float
        Closed-loop bandwidth wc [rad/s] (the loop becomes ``wc/(s + wc)``).

    Returns
    -------
    CurrentRegulatorGains

    Example
    -------
    >>> g = design_current_regulator(DCMotorParameters(), 100.0)
    >>> g.kp, g.ki, g.tracking_time
    (0.1, 3.0, 0.0333...)
    """
    if not bandwidth > 0:
        raise ValueError(f"bandwidth = {bandwidth!r} rad/s is outside the allowed range (0, inf)")
    return CurrentRegulatorGains(bandwidth * motor.armature_inductance,
                                 bandwidth * motor.armature_resistance,
                                 motor.time_constant)


class DCDrive(TractionDrive):
    """Fixed-field DC motor with its current regulator, as one state-space block.

    States ``("armature_current", "current_integrator")`` [A, V]; inputs
    ``(torque_reference, motor_angular_speed, dc_link_voltage)`` [N m, rad/s, V]; outputs
    ``("torque", "armature_current", "armature_voltage", "current_reference")``.
    """

    state_names = ("armature_current", "current_integrator")
    output_names = ("torque", "armature_current", "armature_voltage", "current_reference")

    def __init__(self, motor: DCMotorParameters | None = None,
                 params: DCDriveParameters | None = None):
        self.motor = DCMotor(motor)
        self.params = DCDriveParameters() if params is None else params
        self.gains = design_current_regulator(self.motor.params, self.params.current_bandwidth)
        self.nominal_dc_link_voltage = self.params.dc_link_voltage

    def current_reference(self, torque_reference: float) -> float:
        """Torque reference / k_phi, clipped to +-max_current [A]."""
        m = self.motor.params
        return float(np.clip(torque_reference / m.flux_constant, -m.max_current, m.max_current))

    def _voltage(self, x, u) -> tuple[float, float, float]:
        m, g = self.motor.params, self.gains
        error = self.current_reference(u[0]) - x[0]
        unsat = g.kp * error + x[1] + m.flux_constant * u[1]
        return error, unsat, float(np.clip(unsat, -u[2], u[2]))

    def derivatives(self, t: float, x, u) -> np.ndarray:
        """Time derivatives of (armature current [A/s], integrator [V/s])."""
        error, unsat, volts = self._voltage(x, u)
        g = self.gains
        return np.array([self.motor.derivatives(t, x[:1], (volts, u[1]))[0],
                         g.ki * error + (volts - unsat) / g.tracking_time])

    def outputs(self, t: float, x, u) -> np.ndarray:
        """(torque [N m], armature current [A], armature voltage [V], current reference [A])."""
        volts = self._voltage(x, u)[2]
        return np.array([self.torque(x), x[0], volts, self.current_reference(u[0])])

    def torque(self, x) -> float:
        """Motor torque k_phi Ia [N m]."""
        return self.motor.params.flux_constant * x[0]

    def initial_state(self, torque: float, motor_speed: float,
                      dc_link_voltage: float | None = None) -> np.ndarray:
        """Steady state for ``torque`` [N m] at ``motor_speed`` [rad/s] (integrator = R Ia).

        Raises ValueError if that point needs more than the DC-link voltage.
        """
        m = self.motor.params
        vdc = self.nominal_dc_link_voltage if dc_link_voltage is None else dc_link_voltage
        current = self.current_reference(torque)
        volts = m.armature_resistance * current + m.flux_constant * motor_speed
        if abs(volts) > vdc:
            raise ValueError(f"steady state needs {volts:.1f} V, beyond dc_link_voltage = {vdc} V")
        return np.array([current, m.armature_resistance * current])
