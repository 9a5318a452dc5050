"""AC traction drive: induction motor + inverter + indirect FOC, as one state-space block.

The motor is integrated in the controller's field-oriented frame (turning at w_e, angle
theta), so with the averaged inverter the steady state is constant, which suits large
integrator steps. With the switching inverter the dq reference is rotated to alpha-beta by
theta, modulated, and the switched alpha-beta voltage is rotated back to the frame: the
transformation is exact, the switched voltages reach the motor unchanged. The current PI
loops are continuous-time (no synchronous sampling at the carrier peaks), so the current
ripple also enters the feedback; it is small at wc = 1/10 of the carrier.

Example
-------
>>> import numpy as np
>>> from drives import ACDrive
>>> drive = ACDrive()
>>> x0 = drive.initial_state(4000.0, 100.0)
>>> u = np.array([4000.0, 100.0, drive.nominal_dc_link_voltage])
>>> round(drive.torque(x0)), bool(np.allclose(drive.derivatives(0.0, x0, u)[:6], 0, atol=1e-6))
(4000, True)
>>> ACDrive(fidelity="spice")
Traceback (most recent call last):
...
ValueError: unknown inverter fidelity 'spice'; valid names: 'averaged', 'switching'
"""
from __future__ import annotations

import math

import numpy as np

from drives.base import TractionDrive
from drives.foc import FieldOrientedController, FOCParameters
from drives.induction_motor import InductionMotor, InductionMotorParameters
from drives.inverter import Inverter, InverterParameters


class ACDrive(TractionDrive):
    """Induction motor fed by an inverter under indirect FOC.

    Parameters
    ----------
    motor : InductionMotorParameters, optional
    fidelity : {"averaged", "switching"}
    foc : FOCParameters, optional
    inverter : InverterParameters, optional

    States: the motor's four (i_sd, i_sq [A], psi_rd, psi_rq [Wb], controller frame), the
    controller's three (integrators [V], field angle [rad]) and, with an averaged inverter
    delay > 0, the delayed voltages ``("inverter_voltage_d", "inverter_voltage_q")`` [V].
    Inputs ``(torque_reference, motor_angular_speed, dc_link_voltage)``.
    """

    output_names = ("torque", "stator_current_d", "stator_current_q", "rotor_flux_d",
                    "voltage_d", "voltage_q", "frame_angular_speed")

    def __init__(self, motor: InductionMotorParameters | None = None, fidelity: str = "averaged",
                 foc: FOCParameters | None = None, inverter: InverterParameters | None = None):
        self.motor = InductionMotor(motor)
        self.inverter = Inverter(fidelity, inverter)
        self.controller = FieldOrientedController(self.motor.params, foc,
                                                  self.inverter.params.dc_link_voltage)
        self.fidelity = fidelity
        self.nominal_dc_link_voltage = self.inverter.params.dc_link_voltage
        self._delay = self.inverter.params.delay if fidelity == "averaged" else 0.0
        self._switching = fidelity == "switching"
        self.autonomous = not self._switching
        names = self.motor.state_names + self.controller.state_names
        if self._delay > 0:
            names += ("inverter_voltage_d", "inverter_voltage_q")
        self.state_names = names

    def _linearizable(self) -> None:
        if self.fidelity != "averaged":
            raise ValueError("linearize needs fidelity='averaged' (the switching inverter "
                             "has no operating point)")

    def hold(self, u):
        """The input-only terms (the controller's ``input_terms``: references, slip gain,
        feed-forward, voltage limit) for ``u = (torque_reference, motor_speed, V_dc)``."""
        return self.controller.input_terms(u[0], u[1], u[2])

    def _voltages(self, t, x, held):
        """(controller terms, applied dq voltage) for state x and held input terms."""
        control = self.controller.control(x[4], x[5], x[0], x[1], held)
        vd, vq = (x[7], x[8]) if self._delay > 0 else control[2]
        if self._switching:
            c, s = np.cos(x[6]), np.sin(x[6])
            va, vb = self.inverter.switched(t, c * vd - s * vq, s * vd + c * vq, held[10])
            return control, (c * va + s * vb, c * vb - s * va)
        return control, self.inverter.limited(vd, vq, held[7])

    def held_derivatives(self, t: float, x, held) -> np.ndarray:
        """``derivatives`` with the input terms ``held = hold(u)`` computed beforehand."""
        control, (vd, vq) = self._voltages(t, x, held)
        w_e = control[3]
        rows = (self.motor.rates(x[0], x[1], x[2], x[3], vd, vq, held[3], w_e)
                + self.controller.integrator_rates(control) + (w_e,))
        if self._delay > 0:
            vd_ref, vq_ref = control[2]
            rows += ((vd_ref - x[7]) / self._delay, (vq_ref - x[8]) / self._delay)
        return np.array(rows)

    def derivatives(self, t: float, x, u) -> np.ndarray:
        """Time derivatives of the state (units of the state per second).

        ``x`` of shape (n_states,) with ``u`` of shape (3,), or (n_states, n) with (3, n).
        """
        return self.held_derivatives(t, x, self.hold(u))

    def outputs(self, t: float, x, u) -> np.ndarray:
        """(torque [N m], i_sd, i_sq [A], psi_rd [Wb], v_d, v_q [V], w_e [rad/s])."""
        control, (vd, vq) = self._voltages(t, x, self.hold(u))
        return np.array([self.torque(x), x[0], x[1], x[2], vd, vq, control[3]])

    def torque(self, x):
        """Air-gap torque [N m] (shape (n,) for x of shape (n_states, n))."""
        return self.motor.torque(x)

    def initial_state(self, torque: float, motor_speed: float,
                      dc_link_voltage: float | None = None) -> np.ndarray:
        """Steady state for ``torque`` [N m] at ``motor_speed`` [rad/s], flux established.

        Raises ValueError if that point needs more than the inverter's linear range.
        """
        vdc = self.nominal_dc_link_voltage if dc_link_voltage is None else dc_link_voltage
        xm, xc = self.controller.steady_state(torque, motor_speed)
        x = np.concatenate([xm, xc])
        u = (torque, motor_speed, xm[0], xm[1], vdc)
        (e_d, e_q), (ud, uq), (vd, vq), _ = self.controller._control(xc, u)
        if (vd, vq) != (ud, uq):
            raise ValueError(f"steady state at {torque} N m and {motor_speed} rad/s needs "
                             f"{math.hypot(ud, uq):.0f} V phase peak, beyond the inverter's "
                             f"linear range at dc_link_voltage = {vdc} V")
        if self._delay > 0:
            x = np.concatenate([x, [vd, vq]])
        return x
