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
        names = self.motor.state_names + self.controller.state_names
        if self._delay > 0:
            names += ("inverter_voltage_d", "inverter_voltage_q")
        self.state_names = names

    def _linearizable(self) -> None:
        if self.fidelity != "averaged":
            raise ValueError("linearize needs fidelity='averaged' (the switching inverter "
                             "has no operating point)")

    def _voltages(self, t, x, u):
        """(reference dq, applied dq, w_e) for state x and input u."""
        ctrl_in = (u[0], u[1], x[0], x[1], u[2])
        vd_ref, vq_ref, w_e = self.controller.outputs(t, x[4:7], ctrl_in)
        vd, vq = (x[7], x[8]) if self._delay > 0 else (vd_ref, vq_ref)
        if self.fidelity == "switching":
            c, s = math.cos(x[6]), math.sin(x[6])
            va, vb = self.inverter.output_voltage(t, c * vd - s * vq, s * vd + c * vq, u[2])
            vd, vq = c * va + s * vb, -s * va + c * vb
        else:
            vd, vq = self.inverter.output_voltage(t, vd, vq, u[2])
        return (vd_ref, vq_ref), (vd, vq), w_e, ctrl_in

    def derivatives(self, t: float, x, u) -> np.ndarray:
        """Time derivatives of the state (units of the state per second)."""
        (vd_ref, vq_ref), (vd, vq), w_e, ctrl_in = self._voltages(t, x, u)
        parts = [self.motor.derivatives(t, x[:4], (vd, vq, u[1], w_e)),
                 self.controller.derivatives(t, x[4:7], ctrl_in)]
        if self._delay > 0:
            parts.append([(vd_ref - x[7]) / self._delay, (vq_ref - x[8]) / self._delay])
        return np.concatenate(parts)

    def outputs(self, t: float, x, u) -> np.ndarray:
        """(torque [N m], i_sd, i_sq [A], psi_rd [Wb], v_d, v_q [V], w_e [rad/s])."""
        _, (vd, vq), w_e, _ = self._voltages(t, x, u)
        return np.array([self.torque(x), x[0], x[1], x[2], vd, vq, w_e])

    def torque(self, x) -> float:
        """Air-gap torque [N m]."""
        return self.motor.torque(x[:4])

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
