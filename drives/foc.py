"""Indirect rotor-flux-oriented control (FOC) of the induction motor: torque in, voltages out.

Works in the frame aligned with the reference rotor flux, turning at w_e = p w_m + w_sl
(the field angle theta = integral of w_e is a controller state). Per sample of the inputs:

* flux reference psi*(w_m) = the rated rotor flux (equivalent circuit) up to the speed where
  the constant-power torque P_rated/w_m no longer fits ``voltage_margin`` of the inverter's
  linear range at the nominal DC link; above it, the flux that just fits, from the lossless
  steady state |v|^2 = w_e^2 [(Ls psi/Lm)^2 + (sigma Ls Te/(k_t psi))^2] with w_e ~ p w_m
  (the breakdown flux if no flux fits). It depends on speed only, so it changes slowly;
* i_d* = psi*/Lm; i_q* = Te*/(3/2 p Lm/Lr psi*), clipped so |i*| <= ``max_current``;
* slip frequency w_sl = (Rr/Lr) i_q/i_d* with the measured i_q (current model with the
  flux at its reference): with exact parameters the orientation then stays exact through
  current transients, where the slip from i_q* would leave a flux-angle error decaying with
  the rotor time constant Lr/Rr (1.2 s here);
* PI current loops with decoupling feed-forward
  v_d = PI(e_d) - w_e sigma Ls i_q - (Lm Rr/Lr^2) psi*, v_q = PI(e_q) + w_e sigma Ls i_d
  + p w_m (Lm/Lr) psi*, limited to the circle V_dc/sqrt(3) (SVPWM linear range) with the
  d axis first (the flux is protected, v_q gets what is left) and back-calculation
  anti-windup on both integrators, tracking time Tt = Ti = sigma Ls/R_sigma (the PI's
  integral time: the integrator relaxes towards the value the limit voltage needs).

Tuning rule (pole-zero cancellation): with the flux oriented and the cross terms fed forward
each current axis is the plant 1/(sigma Ls s + R_sigma), R_sigma = Rs + Rr Lm^2/Lr^2; the PI
``kp = wc sigma Ls``, ``ki = wc R_sigma`` makes each loop ``wc/(s + wc)``. The torque at
constant flux follows i_q, so a torque step settles like a first-order lag of time constant
1/wc (default wc = 2 pi 100 Hz: 1.59 ms, 2 % settling 6.2 ms).

Example
-------
>>> import numpy as np
>>> foc = FieldOrientedController()
>>> round(foc.flux_reference(100.0), 2)
5.84
>>> round(foc.current_references(4000.0, 100.0)[1], 1)
236.1
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drives._kernel import kernel
from drives._parameters import Parameters, param
from drives.base import PIGains, float_if_scalar
from drives.induction_motor import InductionMotorParameters, rated_point
from drives.inverter import SQRT3, voltage_limit


@dataclass(frozen=True)
class FOCParameters(Parameters):
    """Field-oriented controller settings, SI units."""

    current_bandwidth: float = param(
        2 * math.pi * 100.0, "rad/s", "assumed: about 1/10 of the 1 kHz switching frequency",
        0.0, 1e6)
    max_current: float = param(
        600.0, "A", "assumed: short-time stator current limit (phase peak), 2.35 x rated 255 A "
        "peak; the 600 kN starting effort needs 571 A peak (9.6 kN m per motor)", 0.0, 1e6)
    flux_fraction: float = param(
        1.0, "1", "assumed: rotor-flux reference as a fraction of the rated flux", 0.0, 2.0)
    voltage_margin: float = param(
        0.95, "1", "assumed: the steady state uses at most 95 % of the linear range, leaving "
        "headroom for the current loops", 0.0, 1.0, closed=True)


#: the PI gains of each FOC current axis (``drives.base.PIGains``)
FOCGains = PIGains


def design_current_loops(motor: InductionMotorParameters, bandwidth: float) -> FOCGains:
    """``kp = wc sigma Ls``, ``ki = wc R_sigma``, ``Tt = kp/ki`` (pole-zero cancellation).

    Example
    -------
    >>> g = design_current_loops(InductionMotorParameters(), 1000.0)
    >>> round(g.kp, 3), round(g.ki, 1)
    (4.663, 121.0)
    """
    if not bandwidth > 0:
        raise ValueError(f"bandwidth = {bandwidth!r} rad/s is outside the allowed range (0, inf)")
    m = motor
    r_sigma = m.stator_resistance + m.rotor_resistance * (m.magnetizing_inductance
                                                          / m.rotor_inductance) ** 2
    return FOCGains(bandwidth * m.leakage_factor * m.stator_inductance, bandwidth * r_sigma,
                    m.leakage_factor * m.stator_inductance / r_sigma)


@kernel
def flux_reference(motor_speed, fw_v, fw_a, fw_b, psi_max, flux_fraction):
    """Rotor-flux reference [Wb]: the largest flux whose steady voltage fits, capped at
    ``psi_max`` (field weakening; constants of ``FieldOrientedController``)."""
    speed = np.maximum(np.abs(motor_speed), 1e-9)
    v2 = (fw_v / speed) ** 2
    b = (fw_b / speed) ** 2
    # the largest flux that fits the voltage; v2 / (2 a) (breakdown flux) if none fits
    fitting = np.sqrt((v2 + np.sqrt(np.maximum(v2 * v2 - 4 * fw_a * b, 0.0))) / (2 * fw_a))
    return flux_fraction * np.minimum(psi_max, fitting)


@kernel
def current_references(torque_reference, motor_speed, fw_v, fw_a, fw_b, psi_max,
                       flux_fraction, lm, kt, imax2):
    """(i_d* [A], i_q* [A], psi* [Wb]): flux current from the flux reference, torque current
    clipped to the current circle."""
    psi = flux_reference(motor_speed, fw_v, fw_a, fw_b, psi_max, flux_fraction)
    i_d = psi / lm
    i_q_max = np.sqrt(np.maximum(imax2 - i_d * i_d, 0.0))
    i_q = np.minimum(np.maximum(torque_reference / (kt * psi), -i_q_max), i_q_max)
    return i_d, i_q, psi


@kernel
def input_terms(torque_reference, motor_speed, dc_link_voltage, fw_v, fw_a, fw_b, psi_max,
                flux_fraction, lm, kt, imax2, pole_pairs, ar, kpsi_d, kpsi_q):
    """The terms of the inputs only: (i_d*, i_q*, psi*, w_r, slip gain (Rr/Lr)/i_d*, d and q
    flux feed-forward, voltage limit, -limit, limit^2, V_dc)."""
    i_d, i_q, psi = current_references(torque_reference, motor_speed, fw_v, fw_a, fw_b,
                                       psi_max, flux_fraction, lm, kt, imax2)
    w_r = pole_pairs * motor_speed
    limit = dc_link_voltage / SQRT3
    return (i_d, i_q, psi, w_r, ar / i_d, kpsi_d * psi, w_r * kpsi_q * psi, limit,
            -1.0 * limit, limit * limit, dc_link_voltage)


@kernel
def control(x_d, x_q, i_d, i_q, i_d_ref, i_q_ref, w_r, slip_gain, ff_d, ff_q, limit, neg_limit,
            limit2, kp, sls):
    """((e_d, e_q), (u_d, u_q) unlimited, (v_d, v_q) limited [V], w_e [rad/s]): PI plus
    decoupling and flux feed-forward, d axis first into the voltage circle."""
    w_e = w_r + slip_gain * i_q
    w_sls = w_e * sls
    e_d, e_q = i_d_ref - i_d, i_q_ref - i_q
    ud = kp * e_d + x_d - w_sls * i_q - ff_d
    uq = kp * e_q + x_q + w_sls * i_d + ff_q
    vd = np.minimum(np.maximum(ud, neg_limit), limit)
    vq_max = np.sqrt(np.maximum(limit2 - vd * vd, 0.0))
    vq = np.minimum(np.maximum(uq, -vq_max), vq_max)
    return (e_d, e_q), (ud, uq), (vd, vq), w_e


@kernel
def integrator_rates(e_d, e_q, ud, uq, vd, vq, ki, tracking_time):
    """d/dt of the two integrators [V/s]: ki e + (v - u)/Tt (back-calculation)."""
    return ki * e_d + (vd - ud) / tracking_time, ki * e_q + (vq - uq) / tracking_time


class FieldOrientedController:
    """Indirect rotor-flux-oriented controller as a state-space block.

    States ``("current_integrator_d", "current_integrator_q", "field_angle")`` [V, V, rad];
    inputs ``("torque_reference", "motor_angular_speed", "stator_current_d",
    "stator_current_q", "dc_link_voltage")`` (currents in the controller frame);
    outputs ``("voltage_reference_d", "voltage_reference_q", "frame_angular_speed")``.
    """

    state_names = ("current_integrator_d", "current_integrator_q", "field_angle")
    input_names = ("torque_reference", "motor_angular_speed", "stator_current_d",
                   "stator_current_q", "dc_link_voltage")
    output_names = ("voltage_reference_d", "voltage_reference_q", "frame_angular_speed")

    def __init__(self, motor: InductionMotorParameters | None = None,
                 params: FOCParameters | None = None, dc_link_voltage: float = 3000.0):
        self.motor = m = InductionMotorParameters() if motor is None else motor
        self.params = p = FOCParameters() if params is None else params
        self.gains = g = design_current_loops(m, self.params.current_bandwidth)
        self.rated_flux = rated_point(m).rotor_flux
        self.dc_link_voltage = dc_link_voltage
        self._sls = m.leakage_factor * m.stator_inductance
        self._r_sigma = self.gains.ki / self.params.current_bandwidth
        # constants of the formulas below, computed once
        self._kp, self._ki, self._tt = g.kp, g.ki, g.tracking_time
        self._pp, self._lm, self._kt = m.pole_pairs, m.magnetizing_inductance, m.torque_constant
        self._ar = m.rotor_resistance / m.rotor_inductance
        self._kpsi_q = k = m.magnetizing_inductance / m.rotor_inductance
        self._kpsi_d = k * m.rotor_resistance / m.rotor_inductance
        self._imax2 = p.max_current ** 2
        # field weakening |v|^2 = v2 at w_e = p w: a psi^4 - v2 psi^2 + b = 0 (module docstring)
        self._fw_v = p.voltage_margin * voltage_limit(dc_link_voltage) / m.pole_pairs
        self._fw_a = (m.stator_inductance / m.magnetizing_inductance) ** 2
        self._fw_b = self._sls * m.rated_power / m.torque_constant
        self._psi_max = self.rated_flux
        #: the constants of ``input_terms`` in its order
        self.input_constants = (self._fw_v, self._fw_a, self._fw_b, self._psi_max,
                                p.flux_fraction, self._lm, self._kt, self._imax2, float(self._pp),
                                self._ar, self._kpsi_d, self._kpsi_q)

    def _flux_reference(self, motor_speed):
        return flux_reference(np.asarray(motor_speed, float), *self.input_constants[:5])

    def _current_references(self, torque_reference, motor_speed):
        return current_references(np.asarray(torque_reference, float),
                                  np.asarray(motor_speed, float), *self.input_constants[:8])

    def flux_reference(self, motor_speed):
        """Rotor-flux reference [Wb] at ``motor_speed`` [rad/s] (field weakening, see module).

        A float for a float; broadcasts over arrays.
        """
        return float_if_scalar(self._flux_reference(motor_speed))

    def current_references(self, torque_reference, motor_speed) -> tuple:
        """(i_d* [A], i_q* [A], psi* [Wb]) for a torque reference [N m] at a speed [rad/s]
        (floats for floats; broadcasts over arrays)."""
        return tuple(float_if_scalar(v) for v in self._current_references(torque_reference,
                                                                           motor_speed))

    def input_terms(self, torque_reference, motor_speed, dc_link_voltage) -> tuple:
        """The terms of the inputs only, computed once while they are held: (i_d*, i_q*, psi*,
        w_r, slip gain (Rr/Lr)/i_d*, d and q flux feed-forward, voltage limit, -limit,
        limit^2, V_dc)."""
        return input_terms(torque_reference, motor_speed, dc_link_voltage, *self.input_constants)

    def control(self, x_d, x_q, i_d, i_q, held):
        """((e_d, e_q), (u_d, u_q) unlimited, (v_d, v_q) limited [V], w_e [rad/s]) from the
        integrators ``x_d, x_q`` [V], the measured currents [A] and ``held = input_terms(...)``;
        broadcasts."""
        i_d_ref, i_q_ref, _, w_r, slip_gain, ff_d, ff_q, limit, neg_limit, limit2, _ = held
        return control(x_d, x_q, i_d, i_q, i_d_ref, i_q_ref, w_r, slip_gain, ff_d, ff_q, limit,
                       neg_limit, limit2, self._kp, self._sls)

    def integrator_rates(self, control) -> tuple:
        """d/dt of the two integrators [V/s]: ki e + (v - u)/Tt (back-calculation)."""
        (e_d, e_q), (ud, uq), (vd, vq), _ = control
        return integrator_rates(e_d, e_q, ud, uq, vd, vq, self._ki, self._tt)

    def _control(self, x, u):
        return self.control(x[0], x[1], u[2], u[3], self.input_terms(u[0], u[1], u[4]))

    def derivatives(self, t: float, x, u) -> np.ndarray:
        """d/dt of (integrator d, integrator q [V/s], field angle [rad/s]).

        ``x`` of shape (3,) with ``u`` of shape (5,), or (3, n) with (5, n) for n axles.
        """
        control = self._control(x, u)
        return np.array(self.integrator_rates(control) + (control[3],))

    def outputs(self, t: float, x, u) -> np.ndarray:
        """(v_d* [V], v_q* [V], w_e [rad/s]) in the controller frame."""
        _, _, (vd, vq), w_e = self._control(x, u)
        return np.array([vd, vq, w_e])

    def steady_state(self, torque: float, motor_speed: float) -> tuple[np.ndarray, np.ndarray]:
        """(motor state, controller state) in steady state with the flux established."""
        i_d, i_q, psi = self.current_references(torque, motor_speed)
        return (np.array([i_d, i_q, psi, 0.0]),
                np.array([self._r_sigma * i_d, self._r_sigma * i_q, 0.0]))
