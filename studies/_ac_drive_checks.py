"""The AC drive's robustness checks for the controller report: field weakening under fast
speed ramps, rotor-resistance detuning against the textbook relation, and the current loops
with a converter delay (designed for it or not).

Plain functions over the drive classes, SI units; ``studies.controllers.report`` draws and
writes them.

Example
-------
>>> rows = detuning_rows(ratios=(1.0,), points=((6000.0, 40.0),), seconds=1.0)
>>> round(rows[0]["torque_ratio"], 6), round(rows[0]["textbook_torque_ratio"], 6)
(1.0, 1.0)
"""

from __future__ import annotations

import math

import control
import numpy as np

from drives import ACDrive, FOCParameters, InverterParameters, compiled
from drives.foc import design_current_loops, loop_bandwidth
from drives.simulate import integrate_fixed_step, speed_ramp

#: motor speed at 115 km/h on 1.016 m wheels with gear 90/17 [rad/s]
TOP_SPEED = 115 / 3.6 / 0.508 * 90 / 17
RAMP_ACCELERATIONS = (30.0, 40.0, 50.0, 60.0)  #: rad/s^2 at the motor
DETUNING_RATIOS = (0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3)
PADE_ORDER = 3


def field_weakening_ramps(
    fidelity: str = "averaged", accelerations=RAMP_ACCELERATIONS, foc: FOCParameters | None = None
) -> dict:
    """{acceleration: speed_ramp result}: the constant-power command min(3 kN m, P_rated/w)
    while the motor speeds up from 150 rad/s (52 km/h) to top speed."""
    out = {}
    for a in accelerations:
        drive = ACDrive(fidelity=fidelity, foc=foc)
        power = drive.motor.params.rated_power
        out[a] = speed_ramp(
            drive, lambda w, p=power: min(3000.0, p / w), 150.0, TOP_SPEED, a, hold=0.2
        )
    return out


def ramp_summary(run: dict, window: float = 0.02) -> dict:
    """Worst torque deviation from the command over ``window`` means [1], and the largest
    stator current [A]."""
    n = max(1, int(round(window / (run["time"][1] - run["time"][0]))))
    m = len(run["torque"]) // n * n
    mean = run["torque"][:m].reshape(-1, n).mean(axis=1)
    command = run["command"][:m].reshape(-1, n).mean(axis=1)
    error = mean / command - 1
    return dict(
        error_min=float(error.min()),
        error_max=float(error.max()),
        current_max=float(np.max(run["current"])),
    )


def textbook_detuning(ratio: float, q: float) -> tuple[float, float]:
    """(T/T*, |psi|/psi*) of indirect FOC with Rr^ = ratio x Rr at the current ratio
    q = i_q/i_d (Novotny & Lipo 1996, ch. 6): k (1 + q^2)/(1 + k^2 q^2) and
    sqrt((1 + q^2)/(1 + k^2 q^2))."""
    k = ratio
    return k * (1 + q * q) / (1 + k * k * q * q), math.sqrt((1 + q * q) / (1 + k * k * q * q))


def detuning_rows(ratios=DETUNING_RATIOS, points=None, seconds: float = 20.0) -> list[dict]:
    """Steady torque and flux of the averaged drive with a detuned rotor-resistance estimate,
    against the textbook relation, at (torque [N m], motor speed [rad/s]) points (default: the
    continuous rating at 15 km/h and the constant-power torque at 45 km/h)."""
    if points is None:
        rated = ACDrive().motor.params
        w45 = 45 / 3.6 / 0.508 * 90 / 17
        points = (
            (0.95 * rated.rated_power / rated_speed(rated), 15 / 3.6 / 0.508 * 90 / 17),
            (rated.rated_power / w45, w45),
        )
    rows = []
    for torque, speed in points:
        for k in ratios:
            drive = ACDrive(foc=FOCParameters(rotor_resistance_ratio=k))
            x = drive.initial_state(torque, speed)[:, None]
            u = np.array([[torque], [speed], [drive.nominal_dc_link_voltage]])
            for _ in range(int(round(seconds / 1e-2))):
                x, _ = compiled.step(drive, 0.0, x, u, 1e-2, 10, "rk4")
            x = x[:, 0]
            q = x[1] / x[0]
            t_ratio, f_ratio = textbook_detuning(k, q)
            held = drive.hold(np.array([torque, speed, drive.nominal_dc_link_voltage]))
            terms = drive.controller.control(x[4], x[5], x[7], x[8], x[0], x[1], held)
            volts = math.hypot(*terms[2]) / held[3]
            rows.append(
                dict(
                    torque_reference=torque,
                    speed=speed,
                    ratio=k,
                    q=float(q),
                    torque_ratio=float(drive.torque(x) / torque),
                    flux_ratio=float(math.hypot(x[2], x[3]) / x[7]),
                    textbook_torque_ratio=t_ratio,
                    textbook_flux_ratio=f_ratio,
                    voltage_fraction=float(volts),
                    flux_correction=float(x[8]),
                )
            )
    return rows


def rated_speed(params) -> float:
    """The motor's rated (base) speed [rad/s] from its equivalent circuit."""
    from drives import rated_point

    return rated_point(params).speed


def delay_loops(delay: float) -> dict:
    """{label: closed loop} of one FOC current axis with a converter delay (Pade, order 3):
    designed for no delay (100 Hz) and for the delay (modulus optimum 1/(2 Td))."""
    drive = ACDrive()
    m = drive.motor.params
    bandwidth = drive.controller.params.current_bandwidth
    r_sigma = (
        m.stator_resistance
        + m.rotor_resistance * (m.magnetizing_inductance / m.rotor_inductance) ** 2
    )
    plant = control.tf([1.0], [m.leakage_factor * m.stator_inductance, r_sigma])
    plant = plant * control.tf(*control.pade(delay, PADE_ORDER))
    out = {}
    for label, design_delay in (
        ("designed without the delay", 0.0),
        ("designed for the delay", delay),
    ):
        g = design_current_loops(m, bandwidth, design_delay)
        loop = control.tf([g.kp, g.ki], [1.0, 0.0]) * plant
        out[label] = dict(
            loop=loop,
            closed=control.feedback(loop, 1),
            bandwidth=loop_bandwidth(bandwidth, design_delay),
        )
    return out


def delay_step(delay: float, duration: float = 0.04, step: float = 1e-5) -> tuple:
    """(t [s], torque [N m]) of the averaged drive with the first-order converter ``delay``
    (its loops designed for it): 2 -> 4 kN m at 50 rad/s."""
    drive = ACDrive(inverter=InverterParameters(delay=delay))
    x0 = drive.initial_state(2000.0, 50.0)
    u = np.array([4000.0, 50.0, drive.nominal_dc_link_voltage])
    t, x = integrate_fixed_step(lambda t, x: drive.derivatives(t, x, u), (0.0, duration), x0, step)
    return t, np.array([drive.torque(row) for row in x])
