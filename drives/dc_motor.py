"""Separately excited (fixed-field) DC traction motor, sized for one GT46Ace-class axle.

Armature circuit and torque, SI units::

    L dIa/dt = Va - R Ia - k_phi omega_m          Te = k_phi Ia

Parameter set (``DCMotorParameters()``, illustrative, self-consistent): rated point at the
paper's scenario speed, 45 km/h = 130.4 rad/s (1245 rpm) at the motor (gear 90/17, wheels
1.016 m), rated armature current 800 A, k_phi = 5.13 V s/rad, so

* rated torque k_phi Ia = 4104 N m, rated power 535.2 kW (= 3207 kW / 6 axles);
* rated back-EMF 669.0 V, armature drop 24 V, rated voltage 693.0 V, copper efficiency 96.5 %.

With a fixed field the back-EMF is proportional to speed (no field weakening): 115 km/h is
333.6 rad/s and 1711 V, so the converter must supply about 1.8 kV at top speed, and the 600 kN
starting effort (9.6 kN m per motor) needs 1871 A, a short-time current (limit 2000 A).

Example
-------
>>> from drives.dc_motor import DCMotor, DCMotorParameters
>>> p = DCMotorParameters()
>>> round(p.rated_torque), round(p.rated_power / 1e3, 1), round(p.rated_voltage, 1)
(4104, 535.2, 693.0)
>>> DCMotor(p).derivatives(0.0, [800.0], [p.rated_voltage, p.rated_speed])
array([0.])
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drives._kernel import kernel
from drives._parameters import Parameters, param


@dataclass(frozen=True)
class DCMotorParameters(Parameters):
    """Fixed-field DC traction motor (one per axle), SI units."""

    armature_resistance: float = param(
        0.030, "ohm", "assumed: armature + interpole + brush resistance giving a 24 V (3.5 %) "
        "drop at rated current, typical of MW-class DC machines", 0.0, 10.0)
    armature_inductance: float = param(
        1.0e-3, "H", "assumed: armature time constant L/R = 33 ms, inside the 10-100 ms "
        "textbook range for large DC machines", 0.0, 1.0)
    flux_constant: float = param(
        5.13, "V s/rad", "assumed: k_phi = 535 kW / (800 A x 130.4 rad/s), fixed field "
        "(MODEL.md section 4: Te = k_phi Ia)", 0.0, 100.0)
    rated_current: float = param(
        800.0, "A", "assumed: continuous armature current of a 535 kW, ~700 V traction motor",
        0.0, 1e5)
    max_current: float = param(
        2000.0, "A", "assumed: short-time limit above the 1871 A the 600 kN starting effort "
        "needs (public data: starting TE 600 kN)", 0.0, 1e5)
    rated_speed: float = param(
        130.4, "rad/s", "public data: 45 km/h on 1.016 m wheels with gear 90/17 is 1245 rpm "
        "(MODEL.md section 4)", 0.0, 1e4)

    def _check(self) -> None:
        if self.max_current < self.rated_current:
            raise ValueError(f"DCMotorParameters.max_current = {self.max_current} A must be >= "
                             f"rated_current = {self.rated_current} A")

    @property
    def rated_torque(self) -> float:
        """k_phi x rated current [N m]."""
        return self.flux_constant * self.rated_current

    @property
    def rated_power(self) -> float:
        """Shaft power at the rated point [W]."""
        return self.rated_torque * self.rated_speed

    @property
    def rated_voltage(self) -> float:
        """Armature voltage at the rated point, R Ia + k_phi omega [V]."""
        return self.armature_resistance * self.rated_current + self.flux_constant * self.rated_speed

    @property
    def time_constant(self) -> float:
        """Armature time constant L/R [s]."""
        return self.armature_inductance / self.armature_resistance


@kernel
def back_emf(motor_speed, flux_constant):
    """k_phi omega [V]."""
    return flux_constant * motor_speed


@kernel
def armature_rate(current, voltage, emf, resistance, inductance):
    """dIa/dt = (Va - R Ia - E) / L [A/s]."""
    return (voltage - resistance * current - emf) / inductance


@kernel
def armature_torque(current, flux_constant):
    """Motor torque k_phi Ia [N m]."""
    return flux_constant * current


class DCMotor:
    """The armature circuit as a state-space block.

    States ``("armature_current",)`` [A]; inputs ``("armature_voltage", "motor_angular_speed")``
    [V, rad/s]; outputs ``("torque", "back_emf")`` [N m, V].
    """

    state_names = ("armature_current",)
    input_names = ("armature_voltage", "motor_angular_speed")
    output_names = ("torque", "back_emf")

    def __init__(self, params: DCMotorParameters | None = None):
        self.params = p = DCMotorParameters() if params is None else params
        self._r, self._l, self._k = p.armature_resistance, p.armature_inductance, p.flux_constant

    def back_emf(self, motor_speed):
        """k_phi omega [V]; any array shape."""
        return back_emf(motor_speed, self._k)

    def armature_rate(self, current, voltage, back_emf):
        """dIa/dt = (Va - R Ia - E) / L [A/s]; broadcasts over arrays of any shape."""
        return armature_rate(current, voltage, back_emf, self._r, self._l)

    def derivatives(self, t: float, x, u) -> np.ndarray:
        """dIa/dt [A/s] for armature voltage ``u[0]`` [V] and motor speed ``u[1]`` [rad/s].

        ``x`` of shape (1,) or (1, n) with ``u`` of shape (2,) or (2, n) (n axles).
        """
        return np.array([self.armature_rate(x[0], u[0], self.back_emf(u[1]))])

    def outputs(self, t: float, x, u) -> np.ndarray:
        """Torque k_phi Ia [N m] and back-EMF k_phi omega [V]."""
        return np.array([self.torque(x), self.back_emf(u[1])])

    def torque(self, x):
        """k_phi Ia [N m]; a float for x of shape (1,), shape (n,) for (1, n)."""
        return armature_torque(x[0], self._k)
