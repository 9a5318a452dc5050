"""The AC locomotive with one inverter per bogie: three induction motors in parallel on one
voltage and frequency (EMD SD70MAC style; ``drive="ac-bogie"``).

Per bogie the inverter applies one dq voltage, in the frame of its controller, to the three
motors; each motor has its own rotor speed (its axle's) and so its own slip, currents and
torque (``drives.induction_motor.motor_rates``, one formula). The bogie's field-oriented
controller (``drives.foc``, unchanged) is designed on the equivalent machine of three motors
in parallel (impedances / 3, power x 3: identical motors at one speed behave as that machine
exactly) and regulates the inverter's current, the sum of the three, to the bogie's torque
command (the sum of its three axles' commands; one slip-control actuator per bogie). Its speed
input, which sets the slip frequency and the frame, is the mean of the three motor speeds
(``speed_reference="mean"``; assumed: it keeps the three slips symmetric about the reference;
``"min"``, the slowest axle, is the conventional choice when the frequency reference must not
follow a slipping axle, and is offered): a slipping axle's motor then runs at a smaller slip
and its torque falls steeply (about 1/slip), while the others carry on, so a per-bogie
inverter need not cut its other axles. A wheel-diameter mismatch shows as motor speeds that
differ at one ground speed: the torques split as about (dr/r)/slip.

States per bogie: the three motors' four (``motor<k>_stator_current_d``, ...) and the
controller's five (``bogie<b>_current_integrator_d``, ...). Averaged inverter only (no delay).

Example
-------
>>> import numpy as np
>>> c = BogieInverterCircuit()
>>> x = c.initial_state(np.full(6, 3557.0), np.full(6, 130.3))
>>> bool(np.allclose(c.torque(x), 3557.0, rtol=1e-9))
True
"""
from __future__ import annotations

import math

import numpy as np

from drives import integrate
from drives._kernel import kernel
from drives.foc import FieldOrientedController, FOCParameters, control, controller_rates, input_terms
from drives.induction_motor import InductionMotor, InductionMotorParameters, motor_rates, motor_torque
from drives.inverter import InverterParameters, limited_voltage

MOTORS_PER_BOGIE = 3
SPEED_REFERENCES = ("mean", "min")
#: [1] the largest wheel-diameter mismatch accepted (relative; wheel-lathe tolerances within a
#: bogie are a few mm on 1016 mm, about 0.3 %; 5 % is a grossly worn set)
MAX_MISMATCH = 0.05


def parallel_machine(motor: InductionMotorParameters, count: int) -> InductionMotorParameters:
    """The equivalent machine of ``count`` identical motors in parallel: resistances and
    inductances / count, rated power x count (the same voltage, frequency and flux)."""
    return motor.replace(
        stator_resistance=motor.stator_resistance / count,
        rotor_resistance=motor.rotor_resistance / count,
        stator_leakage_inductance=motor.stator_leakage_inductance / count,
        rotor_leakage_inductance=motor.rotor_leakage_inductance / count,
        magnetizing_inductance=motor.magnetizing_inductance / count,
        rated_power=motor.rated_power * count)


@kernel
def bogie_rates(t, x, held, c, dx, torque):
    """d/dt of every bogie's motors and controller, each motor's torque. ``held`` = (torque
    commands x axles, motor speeds x axles, V_dc); ``c`` = ``BogieInverterCircuit.constants``:
    input (7), control (10), rates (8) of the bogie controller, the single motor's six,
    its torque constant, pole pairs, motors per bogie, speed reference (0 mean, 1 min)."""
    axles = (held.shape[0] - 1) // 2
    per = int(c[33])
    bogies = axles // per
    vdc = held[2 * axles]
    pp = c[32]
    for b in range(bogies):
        first = b * per
        base = b * (4 * per + 5)
        ctl = base + 4 * per
        torque_ref = 0.0
        speed = 0.0 if c[34] < 0.5 else 1e300
        i_d = 0.0
        i_q = 0.0
        for k in range(per):
            torque_ref += held[first + k]
            w = held[axles + first + k]
            speed = speed + w / per if c[34] < 0.5 else min(speed, w)
            i_d += x[base + 4 * k]
            i_q += x[base + 4 * k + 1]
        h = input_terms(torque_ref, speed, vdc, c[0], c[1], c[2], c[3], c[4], c[5], c[6])
        terms = control(x[ctl], x[ctl + 1], x[ctl + 3], x[ctl + 4], i_d, i_q, h,
                        (c[7], c[8], c[9], c[10], c[11], c[12], c[13], c[14], c[15], c[16]))
        (e_d, e_q), (ud, uq), (vd_ref, vq_ref), w_e, _ = terms
        vd, vq = limited_voltage(vd_ref, vq_ref, h[3])
        for k in range(per):
            j = base + 4 * k
            r = motor_rates(x[j], x[j + 1], x[j + 2], x[j + 3], vd, vq,
                            pp * held[axles + first + k], w_e, c[25], c[26], c[27], c[28], c[29],
                            c[30])
            dx[j], dx[j + 1], dx[j + 2], dx[j + 3] = r[0], r[1], r[2], r[3]
            torque[first + k] = motor_torque(x[j], x[j + 1], x[j + 2], x[j + 3], c[31])
        rates = controller_rates(e_d, e_q, ud, uq, vd_ref, vq_ref, i_d, x[ctl + 3], x[ctl + 4],
                                 h, (c[17], c[18], c[19], c[20], c[21], c[22], c[23], c[24]))
        dx[ctl], dx[ctl + 1], dx[ctl + 2] = rates[0], rates[1], w_e
        dx[ctl + 3], dx[ctl + 4] = rates[2], rates[3]


class BogieInverterCircuit:
    """Two inverters (one per bogie), three induction motors in parallel on each.

    Parameters
    ----------
    motor : InductionMotorParameters, optional (each motor)
    foc : FOCParameters, optional (each bogie's controller; its ``max_current`` is per motor
        and scaled x 3 for the inverter)
    inverter : InverterParameters, optional (averaged; no delay)
    axles : 6 (two bogies of three)
    speed_reference : "mean" | "min" (see the module docstring)
    substep : RK4 sub-step [s]
    wheel_diameter_mismatch : relative diameter deficit of the first axle of each bogie
        (axles 1 and 4) against the others, [-0.05, 0.05]
    """

    name = "ac-bogie"
    slip_actuator = "bogie"

    def __init__(self, motor: InductionMotorParameters | None = None,
                 foc: FOCParameters | None = None, inverter: InverterParameters | None = None,
                 axles: int = 6, speed_reference: str = "mean", substep: float = 1e-3,
                 wheel_diameter_mismatch: float = 0.0):
        if not (isinstance(wheel_diameter_mismatch, (int, float))
                and abs(wheel_diameter_mismatch) <= MAX_MISMATCH):
            raise ValueError(f"wheel_diameter_mismatch = {wheel_diameter_mismatch!r} is outside "
                             f"the allowed range [-{MAX_MISMATCH}, {MAX_MISMATCH}] (relative)")
        #: each axle's motor speed over the one the mechanics give: the first axle of each
        #: bogie has wheels smaller by ``wheel_diameter_mismatch`` (relative), so at one creep
        #: it turns 1/(1 - d) faster (the mechanics keep the nominal radius: the force
        #: conversion is off by d, 1e-3 for a 1 mm mismatch, against a torque split of d/slip)
        self.speed_factor = np.ones(axles)
        self.speed_factor[::MOTORS_PER_BOGIE] = 1.0 / (1.0 - wheel_diameter_mismatch)
        self.wheel_diameter_mismatch = float(wheel_diameter_mismatch)
        if speed_reference not in SPEED_REFERENCES:
            raise ValueError(f"speed_reference = {speed_reference!r}; valid names: "
                             + ", ".join(repr(k) for k in SPEED_REFERENCES))
        if axles % MOTORS_PER_BOGIE:
            raise ValueError(f"axles = {axles} must be a multiple of {MOTORS_PER_BOGIE}")
        self.motor = InductionMotor(motor)
        self.inverter = InverterParameters() if inverter is None else inverter
        if self.inverter.delay > 0:
            raise ValueError("InverterParameters.delay > 0 is not modelled for ac-bogie")
        foc = FOCParameters() if foc is None else foc
        self.machine = parallel_machine(self.motor.params, MOTORS_PER_BOGIE)
        self.controller = FieldOrientedController(
            self.machine, foc.replace(max_current=foc.max_current * MOTORS_PER_BOGIE),
            self.inverter.dc_link_voltage)
        self.axles, self.bogies = int(axles), int(axles) // MOTORS_PER_BOGIE
        self.speed_reference = speed_reference
        self.substep = float(substep)
        self.vdc = self.inverter.dc_link_voltage
        names = []
        for b in range(self.bogies):
            for k in range(MOTORS_PER_BOGIE):
                names += [f"motor{b * MOTORS_PER_BOGIE + k + 1}_{n}" for n in
                          self.motor.state_names]
            names += [f"bogie{b + 1}_{n}" for n in self.controller.state_names]
        self.state_names = tuple(names)
        self.actuator_groups = tuple(tuple(range(b * MOTORS_PER_BOGIE, (b + 1) * MOTORS_PER_BOGIE))
                                     for b in range(self.bogies))
        fc = self.controller
        self.constants = np.array(fc.input_constants + fc.control_constants + fc.rate_constants
                                  + self.motor.kernel_constants
                                  + (self.motor._kt, float(self.motor.params.pole_pairs),
                                     float(MOTORS_PER_BOGIE),
                                     float(SPEED_REFERENCES.index(speed_reference))))
        self._held = np.zeros(2 * self.axles + 1)
        self._held[-1] = self.vdc
        self._run = integrate.stepper(bogie_rates)
        self._block = 4 * MOTORS_PER_BOGIE + 5

    def hold(self, commands, motor_speeds) -> np.ndarray:
        """The held terms: (commands, motor speeds with the diameter mismatch, V_dc)."""
        held = self._held
        held[:self.axles] = commands
        np.multiply(motor_speeds, self.speed_factor, out=held[self.axles:2 * self.axles])
        return held

    def _speed(self, speeds) -> float:
        return float(np.mean(speeds) if self.speed_reference == "mean" else np.min(speeds))

    def initial_state(self, commands, motor_speeds) -> np.ndarray:
        """Each bogie's steady state for the sum of its commands at equal motor speeds (the
        mean, or min, of its axles'), the motors sharing the current equally."""
        commands = np.broadcast_to(np.asarray(commands, float), (self.axles,))
        speeds = np.asarray(motor_speeds, float) * self.speed_factor
        x = np.zeros(len(self.state_names))
        for b, group in enumerate(self.actuator_groups):
            xm, xc = self.controller.steady_state(float(commands[list(group)].sum()),
                                                  self._speed(speeds[list(group)]))
            base = b * self._block
            for k in range(MOTORS_PER_BOGIE):
                x[base + 4 * k: base + 4 * k + 4] = (xm[0] / MOTORS_PER_BOGIE,
                                                     xm[1] / MOTORS_PER_BOGIE, xm[2], xm[3])
            x[base + 4 * MOTORS_PER_BOGIE: base + self._block] = xc
        return x

    def step(self, t: float, x, commands, motor_speeds, dt: float):
        """(x at t + dt, step-mean motor torques [N m]) with commands and speeds held."""
        n = max(1, math.ceil(dt / self.substep - 1e-9))
        return self._run(float(t), x, self.hold(commands, motor_speeds), self.constants,
                         float(dt), n, 0, self.axles)

    def _motor_rows(self, xs):
        """(..., axles, 4) motor states of states (..., n_states)."""
        xs = np.asarray(xs)
        per = MOTORS_PER_BOGIE
        blocks = xs.reshape(xs.shape[:-1] + (self.bogies, self._block))[..., :4 * per]
        return blocks.reshape(xs.shape[:-1] + (self.axles, 4))

    def torque(self, x) -> np.ndarray:
        """Air-gap torques [N m] (..., axles)."""
        m = self._motor_rows(x)
        return self.motor._kt * (m[..., 2] * m[..., 1] - m[..., 3] * m[..., 0])

    def protect(self, t: float, x) -> None:
        """NaN check, and each inverter's over-current trip on the sum of its motors' currents."""
        x = np.asarray(x)
        if not np.all(np.isfinite(x)):
            k = int(np.argwhere(~np.isfinite(x))[0][0])
            raise FloatingPointError(f"non-finite circuit state {self.state_names[k]!r} at "
                                     f"t = {t:.6g} s")
        m = self._motor_rows(x).reshape(self.bogies, MOTORS_PER_BOGIE, 4).sum(axis=1)
        self.controller.check_current(t, m[:, 0], m[:, 1])

    def series(self, xs, motor_speeds=None, commands=None) -> dict:
        """``motor_torque`` [N m], ``motor_current`` [A] (stator amplitude, phase peak),
        ``stator_frequency`` [Hz] per axle (the bogie's), per-state ``drive_<name>``."""
        xs = np.asarray(xs)
        m = self._motor_rows(xs)
        out = {"motor_torque": self.torque(xs), "motor_current": np.hypot(m[..., 0], m[..., 1])}
        if motor_speeds is not None and commands is not None:
            freq = np.empty(m.shape[:-1])
            for b, group in enumerate(self.actuator_groups):
                g = list(group)
                torque_ref = np.asarray(commands)[:, g].sum(axis=1)
                w = np.asarray(motor_speeds)[:, g] * self.speed_factor[g]
                speed = w.mean(axis=1) if self.speed_reference == "mean" else w.min(axis=1)
                held = self.controller.input_terms(torque_ref, speed, np.full(len(w), self.vdc))
                ctl = b * self._block + 4 * MOTORS_PER_BOGIE
                i_d, i_q = m[:, g, 0].sum(axis=1), m[:, g, 1].sum(axis=1)
                terms = self.controller.control(xs[:, ctl], xs[:, ctl + 1], xs[:, ctl + 3],
                                                xs[:, ctl + 4], i_d, i_q, held)
                freq[:, g] = (np.asarray(terms[3]) / (2 * math.pi))[:, None]
            out["stator_frequency"] = freq
        for k, name in enumerate(self.state_names):
            out[f"drive_{name}"] = xs[..., k]
        return out
