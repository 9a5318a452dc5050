"""Series-wound DC traction motor (EMD D87 class) with a saturating field and optional shunting.

The field winding carries the armature current, or the fraction ``field_fraction`` beta of it
when a diverter (shunt) is closed across it; the flux constant K = k Phi [V s/rad] follows the
field current i_f = beta i through Froehlich's magnetisation curve (a documented textbook form;
no measured curve of a North American traction motor is public):

    K(i_f) = K_s i_f / (I_k + |i_f|)            (odd: the flux follows the field current)
    L(i) di/dt = v - K(beta i) w - R i           R = R_a + beta R_f (shunt in parallel)
    T = K(beta i) i                               L(i) = L_a + beta L_f0 (I_k / (I_k + |beta i|))^2

The incremental inductance falls with saturation as dK/di_f does
(``docs/references/POWER_CIRCUITS.md`` section 4). The local saturation exponent
m = d ln K / d ln i_f = I_k/(I_k + i_f) runs from 1 (unsaturated) to 0 (saturated); at fixed
voltage the stiffness n = -(dT/T)/(dw/w) = (1 + m)/(m + rho), rho = R i / E (section 4,
item 2).

Parameter set (``SeriesMotorParameters()``): ILLUSTRATIVE, D87-class (no public resistance,
inductance or magnetisation data exists for the D77-D90 motors). Rating rule: the same
continuous duty as the AC motor (``drives.induction_motor``): the continuous effort's motor
torque including the gear loss, 520 kN / 6 x 0.508 m / (90/17) / 0.98 = 8486 N m, at the
envelope's corner speed 55.72 rad/s (19.2 km/h), carried at the continuous current 1050 A
(assumed inside the 800-1100 A range of EMD/GE DC motors), so K(1050 A) = 8.082 V s/rad and,
with the knee I_k = 1050 A (m = 0.5 at the rating), K_s = 16.16 V s/rad. Then at the rating
E = 450 V, IR = 31.5 V (7 %), V = 482 V, 506 kW electrical, 93.5 % copper efficiency; the
600 kN starting effort (9791 N m per motor with the gear loss) needs 1156 A, inside the
short-time 1300 A.

Example
-------
>>> p = SeriesMotorParameters()
>>> round(p.flux_constant_at(p.continuous_current), 3), round(p.continuous_torque)
(8.082, 8486)
>>> i = steady_current(p, rated_voltage(p, 55.72), 55.72)
>>> round(i)
1050
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from drives._kernel import kernel
from drives._parameters import Parameters, param

ILLUSTRATIVE = "illustrative: "
#: motor torque [N m] of the continuous effort incl. the gear loss, and the corner's motor
#: speed [rad/s] (``drives.envelope``: 520 kN, 2780 kW at the rail, 0.508 m, 90/17, 0.98)
CONTINUOUS_TORQUE = 520e3 / 6 * 0.508 / (90 / 17) / 0.98
CONTINUOUS_CURRENT = 1050.0
SATURATION_CURRENT = 1050.0


def fitted_flux_constant(
    saturation_current: float,
    continuous_current: float = CONTINUOUS_CURRENT,
    continuous_torque: float = CONTINUOUS_TORQUE,
) -> float:
    """Froehlich's K_s [V s/rad] that gives ``continuous_torque`` [N m] at
    ``continuous_current`` [A] with the knee ``saturation_current`` [A]:
    K_s = (T_c / I_c)(1 + I_k / I_c). The rule of ``saturated_flux_constant``'s default: a
    knee moved this way changes the curve's shape, not the motor's rating.

    >>> round(fitted_flux_constant(1050.0), 2), round(fitted_flux_constant(525.0), 2)
    (16.16, 12.12)
    """
    return continuous_torque / continuous_current * (1.0 + saturation_current / continuous_current)


@dataclass(frozen=True)
class SeriesMotorParameters(Parameters):
    """Series-wound DC traction motor (one per axle), SI units."""

    saturated_flux_constant: float = param(
        fitted_flux_constant(SATURATION_CURRENT),
        "V s/rad",
        "derived: Froehlich K_s with K(1050 A) = 8486 N m / 1050 A = 8.082 V s/rad "
        "(the continuous effort's motor torque at the continuous current)",
        0.0,
        1e7,
        plausible=(11.1, 21.2),
        evidence="derived: K_s = (8486 N m / I_c)(1 + I_k/I_c) over the continuous current's "
        "800-1150 A and the knee's 0.5-1 x I_c [I]; the D77 class's K(I_c) 6.5-8.3 V s/rad "
        "(derived from the SD40-2's 82 100 lbf at 11 mph, thedieselshop.us data sheet) brackets "
        "K(1050 A) = 8.08",
        affects="torque per ampere K(i) i and back-EMF: every motor's current at a speed, the bus "
        "voltage the excitation must give, the stiffness a slipping axle sees",
    )
    saturation_current: float = param(
        SATURATION_CURRENT,
        "A",
        ILLUSTRATIVE + "Froehlich knee I_k, assumed = the continuous "
        "current (judgement: I_k about 0.5-1 x I_cont; local exponent m = 0.5 there; a "
        "very large knee gives the unsaturated K = (K_s/I_k) i)",
        0.0,
        1e9,
        plausible=(400.0, 1150.0),
        evidence="no measured curve of a North American motor is public; Froehlich with I_k about "
        "0.5-1 x the continuous 800-1150 A [I] (m = 0.33-0.5 at the rating)",
        affects="the magnetisation's saturation: the exponent m and so the stiffness n = (1 + "
        "m)/(m + rho) a slipping axle sees (2.7 at m = 0.5), the inductance's fall with current",
    )
    continuous_current: float = param(
        CONTINUOUS_CURRENT,
        "A",
        "assumed: inside the 800-1100 A continuous rating of EMD/GE DC "
        "traction motors (trains.com forum; no D87 figure is public)",
        0.0,
        1e5,
        plausible=(800.0, 1150.0),
        evidence="DC traction motors' continuous rating 'between say 800 and 1100 amps' (forum, "
        "cs.trains.com/trn/f/741/p/287070), picked 900-1150 A [I]; Hitachi HS15250A (WAG-7) "
        "900 A continuous (its technical specification)",
        affects="the rating labels (continuous_torque, rated_voltage) and the max_current check; "
        "K_s is fitted at the module's 1050 A, so alone it moves no dynamics",
    )
    max_current: float = param(
        1300.0,
        "A",
        "assumed: short-time rating (forum figures 1300 A for 5 min); the 600 kN "
        "starting effort needs 1156 A",
        0.0,
        1e5,
        plausible=(1200.0, 1500.0),
        evidence="short-time ratings: 1100 A for 15 min to 1300 A for 5 min (forum, "
        "cs.trains.com/trn/f/741/p/287070), GE 726 1100-1500 A for 4 min (railroad.net, PA-1 "
        "traction motors); the 600 kN start needs 1156 A",
        affects="only the max_current >= continuous_current check (the excitation's cap is "
        "MainAlternatorParameters.max_motor_current)",
    )
    armature_resistance: float = param(
        0.020,
        "ohm",
        ILLUSTRATIVE + "armature + interpole + brushes, hot; with the field 0.03 "
        "ohm, a 7 % IR drop at the rating (scaled from a 0.0725 ohm / 600 A / 640 V motor, "
        "US Army TM 55-2210-223-34)",
        0.0,
        10.0,
        plausible=(0.014, 0.028),
        evidence="no public D87 data; R_total 0.02-0.04 ohm hot (IR/E 5-15 % [I]), of which "
        "armature + interpole take 71 % in the army RS-4 motor (0.0515 of 0.0725 ohm, US Army "
        "TM 55-2210-223-34)",
        affects="the IR drop rho = R i / E: the stiffness n = (1 + m)/(m + rho) at low speed, the "
        "current sharing of slipping and gripping axles, the bus voltage needed",
    )
    field_resistance: float = param(
        0.010,
        "ohm",
        ILLUSTRATIVE + "series field, about 30 % of the motor's resistance as in "
        "the same 640 V motor (0.021 of 0.0725 ohm)",
        0.0,
        10.0,
        plausible=(0.006, 0.012),
        evidence="no public D87 data; the series field's 29 % of the motor resistance in the army "
        "RS-4 motor (0.021 of 0.0725 ohm, TM 55-2210-223-34) of R_total 0.02-0.04 ohm",
        affects="as armature_resistance (R = R_a + beta R_f): stiffness, current sharing, and the "
        "shunted motor's resistance",
    )
    armature_inductance: float = param(
        1.5e-3,
        "H",
        ILLUSTRATIVE + "armature + interpole (a few mH, judgement)",
        0.0,
        1.0,
        plausible=(5e-4, 5e-3),
        evidence="no public value; a series motor's incremental inductance 'a few mH to a few "
        "tens of mH', falling with saturation (judgement [I]), armature + interpole the "
        "smaller part",
        affects="the motors' fastest electrical mode (about 2.5 ms at top speed) and di/dt: "
        "current transients at a slip, the RK4 sub-step needed; little on the slip loop",
    )
    field_inductance: float = param(
        10e-3,
        "H",
        ILLUSTRATIVE + "unsaturated series-field inductance; falls as dK/di_f with "
        "saturation (4 mH in all at the rating)",
        0.0,
        1.0,
        low_open=False,
        plausible=(3e-3, 3e-2),
        evidence="no public value (judgement: a few to a few tens of mH in all [I]); "
        "falls with saturation as dK/di_f",
        affects="the unsaturated inductance: the current response to bus-voltage changes at light "
        "load; at the rating it has fallen to a quarter",
    )
    field_fraction: float = param(
        1.0,
        "1",
        "assumed: 1 = full field; a diverter across the field gives beta = "
        "R_sh/(R_f + R_sh) = 0.5-0.8 (field shunting; the values judgement)",
        0.0,
        1.0,
        high_open=False,
        plausible=(0.5, 1.0),
        evidence="1 is full field; a diverter across the field gives 10-15 % more speed "
        "(transtutors.com, control of traction motors), beta = 0.5-0.8 [I]; whether GT46C-class "
        "units shunt is unknown [I]",
        affects="field current per armature ampere: torque per ampere, top-speed voltage, "
        "saturation and stiffness (studies.dc_circuit's 'field shunted to 0.7')",
    )

    def _check(self) -> None:
        if self.max_current < self.continuous_current:
            raise ValueError(
                f"SeriesMotorParameters.max_current = {self.max_current} A must be "
                f">= continuous_current = {self.continuous_current} A"
            )

    def flux_constant_at(self, current: float) -> float:
        """K(beta i) [V s/rad] at armature current ``current`` [A]."""
        return float(
            flux_constant(
                self.field_fraction * current, self.saturated_flux_constant, self.saturation_current
            )
        )

    @property
    def continuous_torque(self) -> float:
        """K(beta I_cont) I_cont [N m]."""
        return self.flux_constant_at(self.continuous_current) * self.continuous_current

    @property
    def resistance(self) -> float:
        """R_a + beta R_f [ohm] (the field in parallel with its shunt)."""
        return self.armature_resistance + self.field_fraction * self.field_resistance

    @property
    def kernel_constants(self) -> tuple:
        """(beta, K_s, I_k, R, L_a, beta L_f0): the constants of ``series_motor``."""
        return (
            self.field_fraction,
            self.saturated_flux_constant,
            self.saturation_current,
            self.resistance,
            self.armature_inductance,
            self.field_fraction * self.field_inductance,
        )


@kernel
def flux_constant(field_current, saturated, knee):
    """Froehlich K(i_f) = K_s i_f / (I_k + |i_f|) [V s/rad]."""
    return saturated * field_current / (knee + np.abs(field_current))


@kernel
def flux_constant_slope(field_current, saturated, knee):
    """dK/di_f = K_s I_k / (I_k + |i_f|)^2 [V s/(rad A)]."""
    d = knee + np.abs(field_current)
    return saturated * knee / (d * d)


@kernel
def series_motor(current, voltage, speed, beta, saturated, knee, resistance, l_arm, l_field):
    """(di/dt [A/s], torque [N m], back-EMF [V]) of a series motor at terminal ``voltage``
    [V] and ``speed`` [rad/s] (constants ``SeriesMotorParameters.kernel_constants``)."""
    field = beta * current
    k = flux_constant(field, saturated, knee)
    ratio = knee / (knee + np.abs(field))
    inductance = l_arm + l_field * ratio * ratio
    emf = k * speed
    return (voltage - emf - resistance * current) / inductance, k * current, emf


@kernel
def incremental_resistance(current, speed, beta, saturated, knee, resistance):
    """d(v)/d(i) at fixed speed in steady state, R + w beta dK/di_f [ohm]: how much voltage a
    motor needs per ampere more (its current falls by 1/that per volt of back-EMF)."""
    return resistance + speed * beta * flux_constant_slope(beta * current, saturated, knee)


def current_for_torque(params: SeriesMotorParameters, torque):
    """Armature current [A] whose torque K(beta i) i is ``torque`` [N m] (>= 0), closed form of
    Froehlich: K_s beta i^2 = T (I_k + beta i)."""
    p = params
    ks, beta, knee = p.saturated_flux_constant, p.field_fraction, p.saturation_current
    t = np.maximum(np.asarray(torque, float), 0.0)
    return (t * beta + np.sqrt((t * beta) ** 2 + 4 * ks * beta * t * knee)) / (2 * ks * beta)


def steady_current(params: SeriesMotorParameters, voltage: float, speed: float) -> float:
    """The armature current [A] of a motor held at ``voltage`` [V] and ``speed`` [rad/s] in
    steady state: the root of v = K(beta i) w + R i (monotone in i)."""
    p = params
    f = lambda i: (
        float(flux_constant(p.field_fraction * i, p.saturated_flux_constant, p.saturation_current))
        * speed
        + p.resistance * i
        - voltage
    )
    if voltage <= 0:
        return 0.0
    top = voltage / p.resistance  # the current with no back-EMF
    if speed == 0:  # at standstill: the root itself (f(top) is 0 to rounding, of either sign)
        return top
    while speed < 0 and f(top) < 0:  # rolling back, the EMF adds to the voltage
        top *= 2.0
    return brentq(f, 0.0, top, xtol=1e-12, rtol=1e-14)


def stiffness_index(params: SeriesMotorParameters, current: float, speed: float) -> float:
    """n = -(dT/T)/(dw/w) of a motor on a stiff bus at (current [A], speed [rad/s]):
    (1 + m)/(m + rho), m = I_k/(I_k + beta i) (Froehlich), rho = R i / E."""
    p = params
    m = p.saturation_current / (p.saturation_current + p.field_fraction * current)
    rho = p.resistance * current / (p.flux_constant_at(current) * speed)
    return (1 + m) / (m + rho)


def rated_voltage(params: SeriesMotorParameters, speed: float) -> float:
    """Terminal voltage [V] at the continuous current and ``speed`` [rad/s]."""
    p = params
    return p.flux_constant_at(p.continuous_current) * speed + p.resistance * p.continuous_current
