"""The DC locomotive's power circuit: one main alternator and rectifier feeding six series
motors in permanent parallel, its excitation the only fast actuator (``drive="dc-series"``).

Circuit (``docs/references/POWER_CIRCUITS.md`` sections 1 and 4; GT46C / SD70M class):

    V_bus = E_g - R_c I_dc,  I_dc = sum_i I_i          rectified alternator, commutation drop
    L(I_i) dI_i/dt = V_bus - K(beta I_i) w_i - R I_i    each series motor (``drives.series_motor``)
    tau_F dE_g/dt = u - E_g,  E_g <= E_max              the field, in EMF units (E_g = k_g I_F)
    u = z + k_p e,  dz/dt = k_i e (+ back-calculation),  e = I_ref - I_dc,  |u| <= forcing E_max

The excitation controller regulates the bus current to ``I_ref`` = 6 x the current whose series
torque is the mean torque command (the notch envelope's request less the slip-control cut:
one actuator for all six motors, so the chain applies the worst axle's cut to all,
``actuator_groups``). Its PI cancels the field's time constant with the plant gain
G = dI_dc/dE_g = S/(1 + R_c S), S = sum 1/(R + w_i beta K'(beta I_i)), evaluated from the
state at every evaluation (gain scheduling: G falls with speed as the back-EMF stiffens), so
the closed excitation loop is first order with ``excitation_time_constant``, the quantity no
public source gives (0.1-1 s is the plausible range; the study sweeps it). A slipping axle's
motor loses current by its own back-EMF (T_slip/T_other ~ (w_other/w_slip)^2 unsaturated).

Ratings: the GT46C (the DC sibling: 3100 kW, AR11 alternator, D87 motors) is driven from the
same notch envelope as the AC locomotive (3207 kW net traction power, 2780 kW at the rail), so
the two circuits see one demand; at the envelope's corner the bus then carries 6 x 1050 A at
482 V, 3036 kW, about 3180 kW of engine power through the alternator and rectifier, 2.6 %
above the GT46C's 3100 kW (kept for a like-for-like comparison).

States: ``motor_current_1..6`` [A], ``excitation_emf`` [V] (the alternator's open-circuit EMF,
proportional to its field current), ``excitation_integrator`` [V].

Example
-------
>>> import numpy as np
>>> c = SeriesCircuit()
>>> x = c.initial_state(np.full(6, 3557.0), np.full(6, 130.3))
>>> torque = c.torque(x)
>>> bool(np.allclose(torque, 3557.0)), round(float(c.bus_voltage(x)))
(True, 787)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from drives import integrate
from drives._kernel import kernel
from drives._parameters import Parameters, param
from drives.envelope import AXLES
from drives.series_motor import (
    SeriesMotorParameters,
    incremental_resistance,
    series_motor,
    steady_current,
)


@dataclass(frozen=True)
class MainAlternatorParameters(Parameters):
    """Main alternator, rectifier and excitation control, SI units."""

    max_emf: float = param(
        1400.0,
        "V",
        "assumed: the rectified alternator's ceiling; full field reaches top speed "
        "(115 km/h needs 1362 V: 1346 V at the motors, 347 A each, and the 17 V commutation "
        "drop) with a small margin",
        0.0,
        1e5,
        plausible=(1365.0, 1700.0),
        evidence="bounded below by the 1362 V that 115 km/h needs at full field (1346 V at the "
        "motors, 347 A each, and the rectifier's 17 V commutation drop; "
        "drives.ratings.series_ceiling_ratio scales it with the motor); no public AR11 ceiling (the TA17-CA6's 2600-3000 V DC, daulatram.com supplier "
        "data, feeds inverters, not DC motors); upper a quarter above that need [I]",
        affects="the bus voltage ceiling: top speed at full field, the current the motors draw at "
        "high speed; initial_state's feasibility check",
    )
    commutation_resistance: float = param(
        0.008,
        "ohm",
        "assumed: (3/pi) X_c of the rectifier, a lossless voltage drop of about "
        "50 V at 6300 A (5-10 % regulation)",
        0.0,
        1.0,
        low_open=False,
        plausible=(0.004, 0.016),
        evidence="no public AR11 reactance; (3/pi) X_c of a rectified alternator gives a 5-10 % "
        "drop at full current (textbook: V_dc = 3 sqrt(2)/pi V_LL - (3/pi) X_c I_dc [R]): "
        "6300 A on a 530-1000 V bus",
        affects="the bus voltage's droop with total current: the source's stiffness (how much a "
        "slipping motor's lost current feeds the others), the EMF needed at the corner",
    )
    field_time_constant: float = param(
        1.0,
        "s",
        "assumed: main-field L_F/R_F of order 1 s (judgement; no public number)",
        0.0,
        100.0,
        plausible=(0.3, 3.0),
        evidence="no public number ('L_F/R_F of order 1 s' is judgement [I]); an order "
        "of magnitude either side for a MW-class alternator field [I]",
        affects="the field's open-loop lag, cancelled by the PI (the loop keeps "
        "excitation_time_constant): with forcing it sets the slew of a large cut or rise, forcing "
        "x max_emf / tau_F",
    )
    excitation_time_constant: float = param(
        0.3,
        "s",
        "assumed: closed-loop excitation 0.1-1 s (no public number; SCR forcing makes "
        "it faster than the open field); swept in the study",
        0.0,
        100.0,
        plausible=(0.1, 1.0),
        evidence="no public number (closed-loop tau 0.1-1 s [I], to be swept; "
        "docs/evidence/DEFAULTS_EVIDENCE.md 4); IDAC's 'very sharp decrease in power' (EMD "
        "Service Manual Sec. 6E) implies forcing faster than the open field's ~1 s",
        affects="the excitation loop's lag, the dc-series slip loop's dominant lag: its designed "
        "crossover (at most 5.5 rad/s at 0.3 s), slip overshoot, the wet-to-dry recovery",
    )
    forcing: float = param(
        2.0,
        "1",
        "assumed: the field converter's ceiling voltage, in steady EMF, as a multiple "
        "of max_emf (SCR forcing)",
        0.0,
        100.0,
        plausible=(1.5, 3.0),
        evidence="no public locomotive figure; static (SCR) excitation systems have ceilings of "
        "about 1.5-3 x the full-load field voltage (textbook, power-system practice [R]); IDAC's "
        "sharp cuts need forcing > 1",
        affects="the field converter's ceiling: the slew of large excitation changes (a slip cut, "
        "the recovery), whether the loop stays linear",
    )
    max_motor_current: float = param(
        1300.0,
        "A",
        "assumed: the excitation limits each motor's mean current to the motors' "
        "short-time rating (SeriesMotorParameters.max_current)",
        0.0,
        1e5,
        plausible=(1200.0, 1500.0),
        evidence="= the motors' short-time rating: 1100 A for 15 min to 1300 A for 5 min (forum, "
        "cs.trains.com/trn/f/741/p/287070), GE 726 1100-1500 A for 4 min (railroad.net); the "
        "600 kN start needs 1156 A",
        affects="the bus-current reference's cap (6 x this): the starting effort of 'dc-series', "
        "the current at a low-speed slip",
    )


@kernel
def bus_current_reference(commands, n, beta, ks, knee, max_current):
    """n x the current whose series torque K(beta i) i is the mean of ``commands`` [N m]
    (Froehlich in closed form: K_s beta i^2 = T (I_k + beta i)), each within max_current [A]."""
    torque = 0.0
    for i in range(n):
        torque += commands[i]
    torque = max(torque / n, 0.0)
    current = (torque * beta + np.sqrt((torque * beta) ** 2 + 4 * ks * beta * torque * knee)) / (
        2 * ks * beta
    )
    return n * min(current, max_current)


@kernel
def series_circuit_rates(t, x, held, c, dx, torque):
    """d/dt of (motor currents, EMF, integrator) and each motor's torque; ``held`` = (torque
    commands [N m] x n, motor speeds [rad/s] x n); ``c`` = ``SeriesCircuit.constants``."""
    n = held.shape[0] // 2
    beta, ks, knee, r, l_arm, l_field = c[0], c[1], c[2], c[3], c[4], c[5]
    r_c, e_max, tau_f, tau_exc, ceiling = c[6], c[7], c[8], c[9], c[10]
    i_ref = bus_current_reference(held, n, beta, ks, knee, c[11])
    i_dc = 0.0
    for i in range(n):
        i_dc += x[i]
    e_g, z = x[n], x[n + 1]
    v_bus = e_g - r_c * max(i_dc, 0.0)
    s = 0.0
    for i in range(n):
        w = held[n + i]
        rate, tq, _ = series_motor(x[i], v_bus, w, beta, ks, knee, r, l_arm, l_field)
        dx[i] = rate
        torque[i] = tq
        s += 1.0 / incremental_resistance(x[i], w, beta, ks, knee, r)
    gain = s / (1.0 + r_c * s)  # dI_dc / dE_g, quasi-static
    kp, ki = tau_f / (gain * tau_exc), 1.0 / (gain * tau_exc)
    error = i_ref - i_dc
    u = z + kp * error
    u_lim = min(max(u, -ceiling), ceiling)
    de = (u_lim - e_g) / tau_f
    if e_g >= e_max and de > 0.0:  # the field at its ceiling: EMF held, integrator stopped
        de = 0.0
        u_lim = min(u_lim, e_g)
    dx[n] = de
    dx[n + 1] = ki * error + (u_lim - u) / tau_f  # back-calculation, tracking time kp/ki


class SeriesCircuit:
    """Six series motors on one rectified main alternator with excitation control.

    Parameters
    ----------
    motor : SeriesMotorParameters, optional
    alternator : MainAlternatorParameters, optional
    axles : number of motors in parallel (6)
    substep : RK4 sub-step [s] (1 ms: the fastest motor mode is about 2.5 ms at top speed)
    """

    name = "dc-series"
    #: kind of actuator the slip control acts on: one excitation for the whole locomotive
    slip_actuator = "locomotive"

    def __init__(
        self,
        motor: SeriesMotorParameters | None = None,
        alternator: MainAlternatorParameters | None = None,
        axles: int = AXLES,
        substep: float = 1e-3,
    ):
        self.motor = SeriesMotorParameters() if motor is None else motor
        self.alternator = a = MainAlternatorParameters() if alternator is None else alternator
        self.axles = int(axles)
        self.substep = float(substep)
        self.state_names = tuple(f"motor_current_{i + 1}" for i in range(self.axles)) + (
            "excitation_emf",
            "excitation_integrator",
        )
        self.actuator_groups = (tuple(range(self.axles)),)
        self.constants = np.array(
            self.motor.kernel_constants
            + (
                a.commutation_resistance,
                a.max_emf,
                a.field_time_constant,
                a.excitation_time_constant,
                a.forcing * a.max_emf,
                a.max_motor_current,
            )
        )
        self._held = np.zeros(2 * self.axles)
        self._run = integrate.stepper(series_circuit_rates)

    # -- references --------------------------------------------------------------------------
    def current_reference(self, commands) -> float:
        """The bus current reference [A]: n x the current whose torque is the mean command,
        within the excitation's current limit (``bus_current_reference``)."""
        c = self.constants
        return float(
            bus_current_reference(
                np.ascontiguousarray(commands, dtype=float), self.axles, c[0], c[1], c[2], c[11]
            )
        )

    def hold(self, commands, motor_speeds) -> np.ndarray:
        """The held terms of a step: (torque commands, motor speeds)."""
        held = self._held
        held[: self.axles] = commands
        held[self.axles :] = motor_speeds
        return held

    # -- the state ---------------------------------------------------------------------------
    def initial_state(self, commands, motor_speeds) -> np.ndarray:
        """Steady state for the torque ``commands`` [N m] at the ``motor_speeds`` [rad/s]: the
        bus voltage at which the motors draw the reference current between them.

        Raises ValueError if that needs more than the alternator's ``max_emf``.
        """
        speeds = np.asarray(motor_speeds, float)
        total = self.current_reference(commands)
        if total <= 0:
            return np.zeros(len(self.state_names))
        draw = lambda v: sum(steady_current(self.motor, v, w) for w in speeds) - total
        top = total * self.motor.resistance + float(np.max(speeds)) * (
            self.motor.saturated_flux_constant + 1.0
        )
        v_bus = brentq(draw, 1e-9, top, xtol=1e-10)
        currents = np.array([steady_current(self.motor, v_bus, w) for w in speeds])
        emf = v_bus + self.alternator.commutation_resistance * currents.sum()
        if emf > self.alternator.max_emf:
            raise ValueError(
                f"steady state needs an alternator EMF of {emf:.0f} V, beyond "
                f"MainAlternatorParameters.max_emf = {self.alternator.max_emf} V "
                "(lower the torque or shunt the field)"
            )
        return np.concatenate([currents, [emf, emf]])

    def step(self, t: float, x, commands, motor_speeds, dt: float):
        """(x at t + dt, step-mean motor torques [N m]) with commands and speeds held."""
        n = max(1, math.ceil(dt / self.substep - 1e-9))
        return self._run(
            float(t),
            x,
            self.hold(commands, motor_speeds),
            self.constants,
            float(dt),
            n,
            0,
            self.axles,
        )

    def derivatives(self, t: float, x, commands, motor_speeds) -> np.ndarray:
        """d/dt of the state for held commands and speeds (for tests and linearisation)."""
        dx, torque = np.empty(len(self.state_names)), np.empty(self.axles)
        series_circuit_rates(
            float(t),
            np.asarray(x, float),
            self.hold(commands, motor_speeds).copy(),
            self.constants,
            dx,
            torque,
        )
        return dx

    # -- outputs -----------------------------------------------------------------------------
    def motor_current(self, x) -> np.ndarray:
        """Armature currents [A] (..., axles) of states (..., n_states)."""
        return np.asarray(x)[..., : self.axles]

    def torque(self, x) -> np.ndarray:
        """Motor torques K(beta I) I [N m] (..., axles)."""
        p = self.motor
        i = self.motor_current(x)
        return (
            p.saturated_flux_constant
            * p.field_fraction
            * i
            / (p.saturation_current + np.abs(p.field_fraction * i))
            * i
        )

    def bus_voltage(self, x):
        """V_bus = E_g - R_c I_dc [V] (...)."""
        x = np.asarray(x)
        i_dc = self.motor_current(x).sum(axis=-1)
        return x[..., self.axles] - self.alternator.commutation_resistance * np.maximum(i_dc, 0.0)

    def series(self, xs, motor_speeds=None, commands=None) -> dict:
        """The recorded series of stacked states ``xs`` (n, n_states): per axle (n, axles)
        ``motor_torque`` [N m], ``motor_current`` [A]; per locomotive (n,) ``bus_voltage``
        [V], ``excitation_emf`` [V], ``bus_current`` [A]."""
        xs = np.asarray(xs)
        return {
            "motor_torque": self.torque(xs),
            "motor_current": self.motor_current(xs).copy(),
            "bus_voltage": self.bus_voltage(xs),
            "excitation_emf": xs[:, self.axles].copy(),
            "excitation_integrator": xs[:, self.axles + 1].copy(),
            "bus_current": self.motor_current(xs).sum(axis=1),
        }

    def protect(self, t: float, x) -> None:
        """Raise FloatingPointError naming time and state if the state is not finite."""
        x = np.asarray(x)
        if not np.all(np.isfinite(x)):
            k = int(np.argwhere(~np.isfinite(x))[0][0])
            raise FloatingPointError(
                f"non-finite circuit state {self.state_names[k]!r} at t = {t:.6g} s"
            )
