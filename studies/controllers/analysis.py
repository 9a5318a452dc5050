"""The controller-design study's computation (:mod:`studies.controllers`): the drives' current
loops, the creep loop on the single-wheelset rig, the creep loop of every power circuit with
its designed and the paper's gains, the coupled run against the linear loop, the rig's
dry -> wet -> dry runs, the AC drive's field-weakening, detuning and delay checks and the
circuits' stiffness; :func:`run_study` runs them all for the report. SI units throughout. It
never imports the report (:mod:`studies.controllers.report`).

Example
-------
>>> loop = current_loop("dc")
>>> round(loop.phase_margin), round(loop.bandwidth / (2 * 3.14159265), 1)
(90, 20.0)
"""

from __future__ import annotations

import contextlib
import math
import warnings
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from contact import condition as friction_condition
from contact import hertz_patch, peak_adhesion, polach_force
from drives import (
    ACDrive,
    CreepControllerParameters,
    DCDrive,
    FOCParameters,
    InverterParameters,
    tractive_effort,
)
from drives import motor_torque as envelope_motor_torque
from drives.adhesion_control import PIControllerParameters
from drives.foc import OverCurrentTrip

# written once in drives.loop_analysis; re-exported for the callers that import them from here
from drives.loop_analysis import LoopAnalysis, analyse, bandwidth, margins  # noqa: F401
from drives.simulate import integrate_fixed_step
from drives.slip_gains import DESIGNED_GAINS, PAPER_GAINS, LoopGains, schedule_factor
from drives.slip_loop import SlipLoopPoint, controller_tf, slip_loop
from exuloco import LocomotiveParameters
from exuloco.inputs.parameters import HIGH_ROD_SET, parameter_set
from exuloco.simulation.rig import (
    Rig,
    leading_axle_load_transfer,
    make_drive,
    rig_setup,
    run_rig,
)
from exuloco.simulation.slip_design import (
    DESIGN_POINT,
    SIDES,
    CheckRow,
    Contact,
    axle_loads,
    check,
    loop_point,
)
from exuloco.simulation.slip_design import plant as slip_plant
from studies import _ac_drive_checks as checks
from studies import _circuit_stiffness as stiffness

DRIVES = ("dc", "ac")
SPEED = 12.5  #: m/s, the paper's 45 km/h
#: s, assumed: mean dead time of a 6-pulse thyristor bridge on a 60 Hz alternator, half its
#: 360 Hz ripple period (the simulated DC drive has none)
DC_CONVERTER_DELAY = 1 / (2 * 360.0)
#: s, assumed: sampling + PWM delay of 1.5 carrier periods (``InverterParameters.delay``'s
#: docs) at the 1 kHz carrier (the simulated averaged inverter has none)
AC_INVERTER_DELAY = 1.5 / InverterParameters().switching_frequency
#: conditions of the creep-loop analysis and the rig runs
CONDITIONS = ("dry", "polach-wet", "wet")
PADE_ORDER = 3


# --- current loops ---------------------------------------------------------------------------
def current_loop(drive: str, delay: float = 0.0) -> LoopAnalysis:
    """The current loop of ``drive`` ("dc" or "ac", the FOC q axis; d is the same loop).

    Plant ``1/(L s + R)`` (DC armature, back-EMF fed forward) or ``1/(sigma Ls s + R_sigma)``
    (each FOC axis, cross-coupling and back-EMF fed forward), the drive's own PI gains, and a
    converter dead time ``delay`` [s] (Pade, order 3) if > 0.

    Example
    -------
    >>> round(current_loop("ac").bandwidth / (2 * 3.14159265))
    100
    """
    if drive == "dc":
        d = DCDrive()
        m = d.motor.params
        plant = control.tf([1.0], [m.armature_inductance, m.armature_resistance])
        gains = d.gains
    elif drive == "ac":
        d = ACDrive()
        m, gains = d.motor.params, d.controller.gains
        r_sigma = gains.ki / d.controller.params.current_bandwidth
        plant = control.tf([1.0], [m.leakage_factor * m.stator_inductance, r_sigma])
    else:
        raise ValueError(f"drive = {drive!r} is not a known drive; valid names: 'dc', 'ac'")
    pi = control.tf([gains.kp, gains.ki], [1.0, 0.0])
    if delay > 0:
        plant = plant * control.tf(*control.pade(delay, PADE_ORDER))
    label = f"{drive.upper()} current loop" + (f", {delay * 1e3:.2f} ms delay" if delay else "")
    return analyse(label, pi * plant, plant)


def study_point() -> tuple[float, float]:
    """(motor torque [N m], motor speed [rad/s]) of the notch-8 request at the study speed
    (45 km/h): the operating point of the drive analyses."""
    p = LocomotiveParameters()
    envelope = p.envelope()
    return (float(envelope_motor_torque(SPEED, 8, envelope)), SPEED / p.wheel_radius * p.gear_ratio)


def ac_current_closed_loop(electrical_speed: float):
    """q-reference -> q-current of the FOC current loops at ``electrical_speed`` w_e [rad/s]:
    the cross terms are fed forward from the references, so the loop keeps the rotation of its
    error (``drives.foc``): sigma Ls i_d' = PI(e_d) - R_sigma i_d - w_e sigma Ls e_q,
    sigma Ls i_q' = PI(e_q) - R_sigma i_q + w_e sigma Ls e_d. A 2-axis state space (currents,
    integrators) built here from the gains, independent of the drive's code.

    Example
    -------
    >>> round(float(ac_current_closed_loop(0.0).dcgain()), 6)
    1.0
    """
    d = ACDrive()
    m, g = d.motor.params, d.controller.gains
    sls = m.leakage_factor * m.stator_inductance
    r = g.ki / d.controller.current_bandwidth
    w = electrical_speed
    # states (i_d, i_q, x_d, x_q); inputs (i_d*, i_q*); e = i* - i
    a = np.array(
        [
            [-(g.kp + r) / sls, w, 1 / sls, 0.0],
            [-w, -(g.kp + r) / sls, 0.0, 1 / sls],
            [-g.ki, 0.0, 0.0, 0.0],
            [0.0, -g.ki, 0.0, 0.0],
        ]
    )
    b = np.array([[g.kp / sls, -w], [w, g.kp / sls], [g.ki, 0.0], [0.0, g.ki]])
    return control.ss(a, b[:, 1:], [[0.0, 1.0, 0.0, 0.0]], [[0.0]])


def drive_torque_response(drive: str):
    """Closed-loop torque_reference -> torque of the drive's own ``linearize`` at the study
    point (``study_point``), field angle removed: the full model the loops stand for."""
    d = make_drive(drive)
    lin = d.linearize(*study_point())
    keep = [j for j, name in enumerate(lin.state_labels) if name != "field_angle"]
    a, b, c = (np.asarray(lin.A), np.asarray(lin.B), np.asarray(lin.C))
    it = list(lin.output_labels).index("torque")
    return control.ss(
        a[np.ix_(keep, keep)], b[keep, :1], c[it : it + 1, keep], np.asarray(lin.D)[it : it + 1, :1]
    )


# --- creep loop ------------------------------------------------------------------------------
@dataclass(frozen=True)
class OperatingPoint:
    """A creep-loop operating point on an adhesion curve (SI units)."""

    condition: str
    side: str  #: "stable" (rising curve) or "falling"
    creep: float  #: [1]
    force: float  #: axle tangential force there [N]
    slope: float  #: dF/ds [N per unit creep]
    equilibrium: bool  #: the notch-8 drive can hold it (G T = R F within the request)


def leading_axle_load(params: LocomotiveParameters | None = None) -> float:
    """Axle load of the most-unloaded axle under notch-8 traction at 45 km/h [N]
    (``exuloco.simulation.rig.leading_axle_load_transfer``) of ``params``; by default the study's
    ``COUPLED_PARAMS`` (the rod at the bogie's mass centre: 68 kN off, so Polach's wet rail
    holds that axle at the threshold and the loops studied here are closed; 17.6 kN with the
    default's low traction link, where the axle runs at 1.7 %)."""
    p = parameter_set(COUPLED_PARAMS) if params is None else params
    return p.static_axle_load - leading_axle_load_transfer(p)


def make_rig(
    drive: str, axle_load: float | None = None, params: LocomotiveParameters | None = None
) -> Rig:
    """The rig of ``drive`` at ``axle_load`` [N] (default: the leading-axle load) of
    ``params`` (default: the study's ``COUPLED_PARAMS``)."""
    p = parameter_set(COUPLED_PARAMS) if params is None else params
    load = leading_axle_load(p) if axle_load is None else axle_load
    return Rig(
        make_drive(drive),
        rig_setup(p, load),
        CreepControllerParameters(threshold=p.creep_threshold),
    )


def adhesion_peak(rig: Rig, cond, speed: float = SPEED) -> tuple[float, float]:
    """(creep [1], axle force [N]) at the adhesion peak on the rig's axle load."""
    c = friction_condition(cond)
    res = minimize_scalar(
        lambda s: -rig.force(s, speed, c),
        bounds=(1e-5, 1.0),
        method="bounded",
        options={"xatol": 1e-10},
    )
    return float(res.x), float(-res.fun)


def operating_points(rig: Rig, speed: float = SPEED, conditions=CONDITIONS) -> list[OperatingPoint]:
    """Two points per condition, one on each side of the adhesion peak.

    Stable side: where the rig runs, the creep that carries F* = min(notch-8 request, force
    at the threshold) (below the threshold the request itself; on a curve that cannot carry
    it there, the threshold, where the controller holds the creep). Falling side: twice the
    peak creep, where a slipping wheel passes on its way to macro-slip.
    """
    request = rig.torque_request(speed) * rig.setup.gear_ratio / rig.setup.wheel_radius
    threshold = rig.controller.threshold
    points = []
    for name in conditions:
        c = friction_condition(name)
        f = lambda s: rig.force(s, speed, c)
        s_peak, f_peak = adhesion_peak(rig, c, speed)
        target = min(request, f(min(threshold, s_peak)))
        s_stable = (
            threshold
            if target < request
            else brentq(lambda s: f(s) - target, 0.0, s_peak, xtol=1e-14)
        )
        for side, s in (("stable", s_stable), ("falling", 2.0 * s_peak)):
            h = 1e-7
            slope = (f(s + h) - f(s - h)) / (2 * h)
            points.append(
                OperatingPoint(
                    name,
                    side,
                    float(s),
                    float(f(s)),
                    float(slope),
                    bool(f(s) <= request * (1 + 1e-9)),
                )
            )
    return points


def creep_plant(rig: Rig, point: OperatingPoint, speed: float = SPEED):
    """Continuous plant torque_reference [N m] -> creep [1] at ``point``, train speed held.

    The drive is linearised at the stable-side equilibrium of the same condition (its
    small-signal dynamics hardly depend on it; the DC drive's not at all): on the falling side
    the equilibrium torque can exceed what the notch-8 drive delivers (dry) or its voltage.
    """
    if point.side == "stable":
        drive_point = None
    else:
        stable = [
            p for p in operating_points(rig, speed, (point.condition,)) if p.side == "stable"
        ][0]
        drive_point = (
            rig.setup.wheel_radius * stable.force / rig.setup.gear_ratio,
            rig.setup.gear_ratio * speed * (1 + stable.creep) / rig.setup.wheel_radius,
        )
    sys = rig.linearize(
        point.condition, point.creep, speed, hold_speed=True, drive_point=drive_point
    )
    return sys[0, 0]


def creep_controller_tf(params: CreepControllerParameters):
    """The creep controller's PI while a cut is pending: cut(z)/excess(z) = kp + ki dt z/(z-1)
    (``I += ki e dt`` before ``cut = kp e + I``), sampled at ``params.sample_period``."""
    kp, ki, dt = params.proportional_gain, params.integral_gain, params.sample_period
    return control.tf([kp + ki * dt, -kp], [1.0, -1.0], dt)


def set_point_pi_tf(params) -> control.TransferFunction:
    """The set-point PI of ``drives.adhesion_control`` (``pi``): the command fraction
    f = kp e + I with ``I += ki e dt`` after the output, so f(z)/e(z) = kp + ki dt/(z - 1)."""
    kp, ki, dt = params.proportional_gain, params.integral_gain, params.sample_period
    return control.tf([kp, ki * dt - kp], [1.0, -1.0], dt)


def creep_loop(
    rig: Rig, point: OperatingPoint, speed: float = SPEED, controller_tf=None
) -> LoopAnalysis:
    """The sampled creep loop at ``point``: request x PI(z) x ZOH(plant), state space.

    Linear while a cut is pending (the controller engages above the threshold and restores at
    a limited rate; the loop is the one its PI closes at that point). ``controller_tf``: another
    controller's C(z) (e.g. ``set_point_pi_tf``); default the threshold law's.
    """
    plant = control.sample_system(
        creep_plant(rig, point, speed), rig.controller.sample_period, "zoh"
    )
    pi = control.ss(creep_controller_tf(rig.controller) if controller_tf is None else controller_tf)
    loop = rig.torque_request(speed) * pi * plant
    return analyse(f"{point.condition} {point.side} s={point.creep * 100:.2f}%", loop, plant)


# --- the creep loop of every power circuit ----------------------------------------
CIRCUITS = ("dc", "ac", "dc-series", "ac-bogie")
GAIN_SETS = ("designed", "paper")
#: [m/s] the operating speeds of the circuits' check: 0, 20, 45, 80 and 115 km/h
CIRCUIT_SPEEDS = tuple(v / 3.6 for v in (0.0, 20.0, 45.0, 80.0, 115.0))
#: [s] the creep controllers' sample period; [m/s] the speed below which they hold a slip
#: velocity (the loops are built as the chain runs them)
CREEP_SAMPLE_PERIOD = CreepControllerParameters().sample_period
CROSSOVER_SPEED = CreepControllerParameters().crossover_speed
#: [1] a closed-loop mode weighing less than this share of the heaviest is one the loop's
#: input or output does not see (a pole-zero cancellation, e.g. the other bogie's states)
UNSEEN_MODE = 1e-6


def circuit_gains(drive: str, gain_set: str) -> tuple[float, float, LoopGains | None]:
    """(kp [1], ki [1/s], schedule) of ``gain_set`` on ``drive``: "designed" is the circuit's
    ``DESIGNED_GAINS`` entry, scheduled with speed and request as the traction chain schedules
    it (the schedule is that entry); "paper" the paper's fixed (20, 200 /s), no schedule."""
    if drive not in DESIGNED_GAINS:
        raise ValueError(
            f"drive = {drive!r}; valid circuits: " + ", ".join(repr(c) for c in DESIGNED_GAINS)
        )
    if gain_set == "designed":
        g = DESIGNED_GAINS[drive]
        return g.kp, g.ki, g
    if gain_set == "paper":
        return PAPER_GAINS[0], PAPER_GAINS[1], None
    raise ValueError(f"gain_set = {gain_set!r}; valid: " + ", ".join(repr(g) for g in GAIN_SETS))


def point_gains(drive: str, gain_set: str, point: SlipLoopPoint) -> tuple[float, float]:
    """(kp [1], ki [1/s]) of ``gain_set`` at ``point``, scheduled as ``check`` schedules them."""
    kp, ki, schedule = circuit_gains(drive, gain_set)
    if schedule is None:
        return kp, ki
    factor = schedule_factor(schedule, point.request, point.speed, CROSSOVER_SPEED)
    return kp * factor, ki * factor


def circuit_check(
    drive: str,
    gain_set: str,
    speeds=CIRCUIT_SPEEDS,
    conditions=CONDITIONS,
    sides=SIDES,
    form: str = "threshold",
) -> list[CheckRow]:
    """``exuloco.simulation.slip_design.check`` of ``gain_set`` on ``drive``: margins at every (condition,
    speed [m/s], side), the designed gains scheduled, the paper's fixed."""
    kp, ki, schedule = circuit_gains(drive, gain_set)
    return check(
        drive,
        kp,
        ki,
        speeds=speeds,
        conditions=conditions,
        sides=sides,
        sample_period=CREEP_SAMPLE_PERIOD,
        form=form,
        schedule=schedule,
    )


def sampled_closed_loop(plant, kp: float, ki: float, form: str = "threshold"):
    """The sampled creep loop closed, T = L/(1 + L) with L = -C(z) ZOH(plant): the loop of
    ``drives.slip_loop.slip_loop`` without its margins (the cheap part, for its modes)."""
    sampled = control.sample_system(plant, CREEP_SAMPLE_PERIOD, "zoh")
    loop = -control.ss(controller_tf(kp, ki, CREEP_SAMPLE_PERIOD, form)) * sampled
    return control.feedback(loop, 1)


def circuit_closed_loop(
    drive: str, gain_set: str, condition: str, speed: float, side: str, form: str = "threshold"
):
    """``sampled_closed_loop`` of ``drive`` with ``gain_set`` at one operating point."""
    pt = loop_point(drive, condition, speed, side)
    return sampled_closed_loop(slip_plant(drive, pt), *point_gains(drive, gain_set, pt), form)


def circuit_loop(
    drive: str, gain_set: str, condition: str, speed: float, side: str, form: str = "threshold"
) -> LoopAnalysis:
    """The analysed loop (``drives.slip_loop.slip_loop``: margins, open and closed loop) of
    ``drive`` with ``gain_set`` at one operating point, the gains scheduled as ``check``."""
    pt = loop_point(drive, condition, speed, side)
    kp, ki = point_gains(drive, gain_set, pt)
    return slip_loop(
        slip_plant(drive, pt),
        kp,
        ki,
        CREEP_SAMPLE_PERIOD,
        form,
        name=f"{drive} {gain_set}, {pt.label}",
    )


@dataclass(frozen=True)
class Mode:
    """One mode of a closed loop: its pole and how much of the response it carries."""

    pole: complex  #: continuous equivalent ln(z)/dt [1/s]
    weight: float  #: |residue| / |Re pole| [1]: the mode's peak contribution to |T(j w)|

    @property
    def frequency(self) -> float:
        """Damped frequency |Im p| / (2 pi) [Hz]."""
        return abs(self.pole.imag) / (2 * math.pi)

    @property
    def damping(self) -> float:
        """Damping ratio -Re p / |p| [1] (negative: growing)."""
        return -self.pole.real / abs(self.pole) if abs(self.pole) > 0 else 1.0

    @property
    def time_constant(self) -> float:
        """1 / |Re p| [s], the decay (or growth) time of the envelope."""
        return 1.0 / abs(self.pole.real) if self.pole.real != 0 else math.inf


def loop_modes(closed) -> list[Mode]:
    """The modes of a sampled SISO closed loop, heaviest first.

    The residue of mode i of C (zI - A)^-1 B is (C v_i)(w_i^H B)/(w_i^H v_i) (right and left
    eigenvectors v_i, w_i); near its pole z - z_i = z_i dt (s - s_i), so the continuous
    residue is that over z_i dt. The weight |R_i| / |Re s_i| (the dominance index of modal
    reduction) is the mode's peak on the frequency axis: a mode the loop's input or output
    does not see weighs nothing, however slow (the AC motor's flux mode, the bogie not cut).
    """
    import scipy.linalg

    sys_ = control.ss(closed)
    a, b, c = (np.asarray(m, float) for m in (sys_.A, sys_.B, sys_.C))
    z, left, right = scipy.linalg.eig(a, left=True, right=True)
    residue = (
        (c @ right).ravel()
        * (left.conj().T @ b).ravel()
        / np.einsum("ij,ij->j", left.conj(), right)
    )
    keep = np.abs(z) > 1e-12  # a pole at z = 0 (a pure delay) has no continuous equivalent
    dt = sys_.dt
    s = np.log(z[keep].astype(complex)) / dt
    r = residue[keep] / (z[keep] * dt)
    # the floor keeps a marginal pole (an integrator the loop does not see, its residue
    # rounding noise) from weighing anything
    modes = [Mode(complex(p), float(abs(ri) / max(abs(p.real), 1e-6))) for p, ri in zip(s, r)]
    return sorted(modes, key=lambda m: -m.weight)


def _seen(modes: list[Mode]) -> list[Mode]:
    return [m for m in modes if m.weight >= UNSEEN_MODE * modes[0].weight]


def dominant_mode(closed) -> Mode:
    """The mode that dominates the closed loop: the most unstable of those the loop sees, or,
    if it is stable, the heaviest (``loop_modes``). ``LoopAnalysis.dominant_pole`` (nearest the
    imaginary axis) can name a mode the loop neither sees nor moves."""
    seen = _seen(loop_modes(closed))
    unstable = [m for m in seen if m.pole.real > 1e-9]
    return max(unstable, key=lambda m: m.pole.real) if unstable else seen[0]


def slowest_mode(closed, share: float = 0.1) -> Mode:
    """The mode nearest the imaginary axis among those weighing at least ``share`` of the
    heaviest: the one a stable response's tail shows."""
    modes = loop_modes(closed)
    return max((m for m in modes if m.weight >= share * modes[0].weight), key=lambda m: m.pole.real)


def load_transfer_plant(
    drive: str,
    condition: str,
    point: SlipLoopPoint,
    params: LocomotiveParameters | None = None,
    transfer=None,
):
    """The slip plant of ``drive`` at ``point`` (``exuloco.simulation.slip_design.plant``) with the axle
    loads following the traction.

    The slip plant holds each axle's load; in the coupled model the traction pitches the
    bogies, and a cut that lowers the traction gives the leading axles back load (76 kN per
    unit cut on axle 4 in the wet phase of the dry -> Polach-wet run). Here the loads follow
    the total tangential force statically, by the load-transfer pattern of
    ``exuloco.simulation.slip_design.axle_loads`` (the same 68 kN leading-axle transfer):
    dF_i = k_i ds_i + (dF_i/dQ_i) dQ_i with dQ_i = t_i sum_j dF_j, so dF = M ds,
    M = (I - diag(dF/dQ) t 1^T)^-1 diag(k), replaces the wheels' diagonal contact damping.
    Valid below the body and bogie pitch modes (a few Hz); a six-axle point only.

    ``condition``: the point's rail condition (``loop_point``'s), for dF/dQ at fixed creep;
    ``transfer``: dQ_i / d(sum F) [1] per axle (default: the load pattern's).
    """
    if point.axles != 6:
        raise ValueError(
            f"point has {point.axles} axles; the load transfer needs all six "
            "(a circuit whose loop involves every axle: 'dc-series', 'ac-bogie')"
        )
    p = LocomotiveParameters() if params is None else params
    cond = friction_condition(condition)
    effort = 6 * point.request * p.gear_ratio / p.wheel_radius  # loop_point's loads
    loads = axle_loads(p, effort, 6)
    if transfer is None:
        h = 1e-3 * effort
        transfer = (axle_loads(p, effort + h, 6) - axle_loads(p, effort - h, 6)) / (2 * h)
    transfer = np.asarray(transfer, float)

    def force(load: float, creep: float) -> float:
        patch = hertz_patch(load / 2, p.wheel_radius, p.rail_crown_radius)
        return Contact(load, float(patch.creep_stiffness), cond).force(creep, point.speed)

    dq = 1e-4 * loads
    dfdq = np.array(
        [(force(q + d, s) - force(q - d, s)) / (2 * d) for q, d, s in zip(loads, dq, point.creeps)]
    )
    m = np.linalg.solve(
        np.eye(6) - np.outer(dfdq * transfer, np.ones(6)), np.diag(np.asarray(point.slopes, float))
    )
    base = slip_plant(drive, point)
    names = list(base.state_labels)
    wheels = [names.index(f"wheel_angular_speed_{i + 1}") for i in range(6)]
    a = np.array(base.A, float)
    ds_dw = point.wheel_radius / max(point.speed, point.contact_floor)
    a[np.ix_(wheels, wheels)] = -(point.wheel_radius / point.spin_inertia) * m * ds_dw
    return control.ss(
        a,
        base.B,
        base.C,
        base.D,
        states=names,
        inputs=["cut"],
        outputs=["creep"],
        name=f"{base.name}, load transfer",
    )


# --- the coupled run against the linear loop -------------------------------------------------
#: the coupled comparison: the series circuit (the one whose paper-gain loop is unstable) on
#: the wear study's dry -> Polach-wet preset, where the controller holds a leading axle at 4 %
COUPLED_DRIVE = "dc-series"
COUPLED_SCENARIO = "dry-wet-polach"
COUPLED_CONDITION = "polach-wet"
#: the comparison's locomotive: the rod at the bogie's mass centre (``HIGH_ROD_SET``), whose
#: unloaded leading axle reaches the threshold in the wet, so the loop is closed; on the
#: default's low traction link (0.35 m) it runs at 1.7 % there and no loop acts
COUPLED_PARAMS = HIGH_ROD_SET
#: the runs' controller parameters. "paper, restore unlimited" lifts the restore-rate limit
#: (0.2 /s) out of the hunting; "detuned" (20, 100 /s) is stable and lightly damped near 1 Hz:
#: it rings down into the linear range, the small-signal test of the loop at that frequency
COUPLED_CASES = {
    "paper": {"gains": "paper"},
    "paper, restore unlimited": {"gains": "paper", "restore_rate": 500.0},
    "designed": None,
    "detuned": {"gains": "paper", "proportional_gain": 20.0, "integral_gain": 100.0},
}
#: the gains of the "detuned" case [1], [1/s]
DETUNED_GAINS = (20.0, 100.0)
#: [s] after the dry -> wet change, the start of the windows measured (the large-signal
#: transient, creep 0.3 -> 4.5 %, is over by then)
SETTLE = 5.0


def wet_change(scenario_name: str = COUPLED_SCENARIO) -> float:
    """The time [s] of the preset's dry -> wet change."""
    from exuloco.inputs.scenario import scenario

    return float(scenario(scenario_name).friction.changes[0].time)


def wet_point() -> SlipLoopPoint:
    """The linear loop's point of the comparison: Polach wet at 45 km/h, the leading axle held
    at the threshold (the wear study's wet phase)."""
    return loop_point(
        COUPLED_DRIVE,
        COUPLED_CONDITION,
        DESIGN_POINT[1],
        "stable",
        params=parameter_set(COUPLED_PARAMS),
    )


def coupled_run(case: str, duration: float = 40.0):
    """``exuloco.simulate`` of ``COUPLED_DRIVE`` on ``COUPLED_SCENARIO`` for ``case``
    (``COUPLED_CASES``), shortened to ``duration`` [s] (the preset's phases dropped)."""
    from exuloco import simulate
    from exuloco.inputs.scenario import scenario

    if case not in COUPLED_CASES:
        raise ValueError(f"case = {case!r}; valid: " + ", ".join(repr(c) for c in COUPLED_CASES))
    sc = scenario(COUPLED_SCENARIO).replace(duration=duration, phases=())
    return simulate(
        sc,
        drive=COUPLED_DRIVE,
        params=parameter_set(COUPLED_PARAMS),
        controller_params=COUPLED_CASES[case],
    )


def controlled_axle(creep: np.ndarray) -> int:
    """The axle (0-based) the controller holds: the highest mean creep of ``creep`` (n, 6)."""
    return int(np.argmax(np.mean(np.abs(creep), axis=0)))


def _crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Times [s] where ``y`` changes sign (linear interpolation)."""
    i = np.nonzero(np.signbit(y[1:]) != np.signbit(y[:-1]))[0]
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def oscillation_frequency(t, y) -> float:
    """The frequency [Hz] of the oscillation in ``y``(``t`` [s]): zero crossings of ``y`` less
    its linear trend, (crossings - 1) / 2 over their span (nan with fewer than three)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    tc = _crossings(t, y - np.polyval(np.polyfit(t, y, 1), t))
    return float((len(tc) - 1) / (2 * (tc[-1] - tc[0]))) if len(tc) >= 3 else math.nan


@contextlib.contextmanager
def _quiet_fit():
    """A least-squares fit's trial steps may overflow an exponential (the step is rejected)
    or leave the covariance undefined (not used here): neither is the result's concern."""
    from scipy.optimize import OptimizeWarning

    with np.errstate(over="ignore", invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        yield


def decay_time(t, y) -> tuple[float, float]:
    """(time constant [s], final value) of ``y``(``t`` [s]) settling: a least-squares fit of
    c + a e^(-t/tau). The final value is left free: a slow drift of the operating point (the
    train's acceleration moves the constant-power request) would otherwise bias the tail."""
    from scipy.optimize import curve_fit

    t, y = np.asarray(t, float), np.asarray(y, float)
    x = t - t[0]
    model = lambda x, c, a, k: c + a * np.exp(-k * x)
    try:
        with _quiet_fit():
            (c, _, k), _ = curve_fit(
                model, x, y, p0=(y[-1], y[0] - y[-1], 3.0 / x[-1]), maxfev=20000
            )
    except RuntimeError:
        return math.nan, math.nan
    return (float(1.0 / k) if k > 0 else math.inf), float(c)


def damped_oscillation(t, y) -> tuple[float, float]:
    """(sigma [1/s], frequency [Hz]) of a damped oscillation in ``y``(``t`` [s]): a
    least-squares fit of c0 + c1 t + a e^(sigma t) cos(2 pi f t + phi), seeded by the zero
    crossings and the envelope of the half-cycle peaks."""
    from scipy.optimize import curve_fit

    t, y = np.asarray(t, float), np.asarray(y, float)
    tau = t - t[0]
    e = y - np.polyval(np.polyfit(tau, y, 1), tau)
    f0 = oscillation_frequency(t, y)
    tc = _crossings(tau, e)
    if not np.isfinite(f0) or len(tc) < 4:
        return math.nan, math.nan
    peaks = [
        (tau[m][np.argmax(np.abs(e[m]))], np.max(np.abs(e[m])))
        for m in ((tau >= a) & (tau < b) for a, b in zip(tc[:-1], tc[1:]))
    ]
    pt, pa = np.array(peaks).T
    sigma0 = np.polyfit(pt, np.log(pa), 1)[0]
    a0 = float(np.exp(np.polyval(np.polyfit(pt, np.log(pa), 1), 0.0)))
    phase0 = math.pi / 2 - 2 * math.pi * f0 * tc[0]  # cos(2 pi f tc0 + phi) = 0, rising
    model = lambda x, c0, c1, a, sigma, f, phi: (
        c0 + c1 * x + a * np.exp(sigma * x) * np.cos(2 * np.pi * f * x + phi)
    )
    best = None
    for phi in (phase0, phase0 + math.pi):  # the seed's sign: either half-cycle
        try:
            with _quiet_fit():
                p, _ = curve_fit(
                    model, tau, y, p0=(y.mean(), 0.0, a0, sigma0, f0, phi), maxfev=20000
                )
        except RuntimeError:
            continue
        cost = float(np.sum((model(tau, *p) - y) ** 2))
        if best is None or cost < best[0]:
            best = (cost, p)
    if best is None:
        return math.nan, math.nan
    return float(best[1][3]), float(abs(best[1][4]))


def law_is_linear(t, cut, restore_rate: float | None = None) -> bool:
    """True if the threshold law ran as its linear PI over the samples: the cut never
    clipped at 0 and never fell faster than the restore rate [1/s] allows."""
    rate = CreepControllerParameters().restore_rate if restore_rate is None else restore_rate
    cut = np.asarray(cut, float)
    fall = -np.diff(cut) / np.diff(np.asarray(t, float))
    return bool(np.min(cut) > 0.0 and np.max(fall, initial=0.0) < 0.9 * rate)


def linear_prediction(case: str, plant_kind: str = "fixed loads"):
    """The closed loop of the linear model for ``case`` at ``wet_point``: the slip plant
    (``"fixed loads"``) or ``load_transfer_plant`` (``"load transfer"``), the case's gains
    (the designed scheduled at the point, as the chain)."""
    pt = wet_point()
    plant = (
        slip_plant(COUPLED_DRIVE, pt)
        if plant_kind == "fixed loads"
        else load_transfer_plant(
            COUPLED_DRIVE, COUPLED_CONDITION, pt, params=parameter_set(COUPLED_PARAMS)
        )
    )
    if case == "designed":
        kp, ki = point_gains(COUPLED_DRIVE, "designed", pt)
    elif case == "detuned":
        kp, ki = DETUNED_GAINS
    else:
        kp, ki = PAPER_GAINS
    return sampled_closed_loop(plant, kp, ki)


def measure(case: str, result) -> dict:
    """What the coupled run ``result`` of ``case`` shows over its wet phase, from ``SETTLE``
    after the change to the end: the controlled axle (0-based) and, per case, the hunting
    frequency [Hz] of its creep and of the total traction, the decay time [s] of its creep and
    the value [1] it settles to (the threshold), or the ringing's (sigma [1/s], frequency
    [Hz]) and whether the law ran linear there."""
    t = np.asarray(result.t)
    w = t >= wet_change() + SETTLE
    creep = np.asarray(result["creep"])
    k = controlled_axle(creep[w])
    out = dict(axle=k, start=float(t[w][0]), end=float(t[-1]))
    y = creep[w, k]
    if case.startswith("paper"):
        out["frequency"] = oscillation_frequency(t[w], y)
        out["traction_frequency"] = oscillation_frequency(
            t[w], np.asarray(result["tangential_force"])[w].sum(axis=1)
        )
    elif case == "designed":
        out["decay_time"], out["final_creep"] = decay_time(t[w], y)
    else:
        out["sigma"], out["frequency"] = damped_oscillation(t[w], y)
        out["linear"] = law_is_linear(t[w], np.asarray(result["creep_cut"])[w, k])
    return out


KMH_PER_MS = 3.6  #: km/h per m/s: speed [m/s] x KMH_PER_MS is km/h
#: [1] the rig runs count creep above the threshold + 0.25 % as macro-slip
MACRO_SLIP_MARGIN = 0.0025
#: the coupled comparison's locomotive (``COUPLED_PARAMS``)
HIGH = parameter_set(HIGH_ROD_SET)


# --- the report's runs: the current loops, the rig, the drives' torque cuts ---------------
def current_loops() -> list:
    """The four current loops of the report: DC and AC, as simulated and with the converter's
    dead time (``DC_CONVERTER_DELAY``, ``AC_INVERTER_DELAY``)."""
    return [
        current_loop("dc"),
        current_loop("dc", DC_CONVERTER_DELAY),
        current_loop("ac"),
        current_loop("ac", AC_INVERTER_DELAY),
    ]


def creep_loops(rigs: dict) -> dict:
    """{(drive, condition, side): (OperatingPoint, LoopAnalysis)}."""
    out = {}
    for drive in DRIVES:
        for point in operating_points(rigs[drive]):
            out[(drive, point.condition, point.side)] = (point, creep_loop(rigs[drive], point))
    return out


def torque_cut(
    drive: str,
    fidelity: str = "averaged",
    cut: float = 0.4,
    duration: float = 0.06,
    step: float = 1e-5,
):
    """(t [s], torque [N m]) of a drive asked to cut the study point's torque
    (``study_point``: notch 8 at 45 km/h) by ``cut`` at t = 0."""
    d = DCDrive() if drive == "dc" else ACDrive(fidelity=fidelity)
    torque, speed = study_point()
    x0 = d.initial_state(torque, speed)
    u = np.array([torque * (1 - cut), speed, d.nominal_dc_link_voltage])
    t, x = integrate_fixed_step(lambda t, x: d.derivatives(t, x, u), (0.0, duration), x0, step)
    return t, np.array([d.torque(row) for row in x])


def wet_set_check(params: LocomotiveParameters) -> list[dict]:
    """Can the notch-8 request exceed wet adhesion at 4 % creep? Per wet set and axle load."""
    rows = []
    for name in ("wet", "polach-wet"):
        for label, load in (
            ("static", params.static_axle_load),
            ("leading axle", leading_axle_load(params)),
        ):
            patch = hertz_patch(
                load / 2,
                params.wheel_radius,
                params.rail_crown_radius,
                params.youngs_modulus,
                params.poisson_ratio,
            )
            f4 = lambda v: 2 * float(polach_force(load / 2, params.creep_threshold, v, name, patch))
            request = tractive_effort(SPEED) / 6
            s_peak, mu_peak = peak_adhesion(SPEED, name, patch)
            force = lambda s: 2 * float(polach_force(load / 2, s, SPEED, name, patch)) - request
            if force(min(params.creep_threshold, s_peak)) >= 0:
                steady = brentq(force, 0.0, min(params.creep_threshold, s_peak), xtol=1e-12)
            else:
                steady = math.nan
            gap = lambda v: tractive_effort(v) / 6 - f4(v)
            cross = (
                brentq(gap, 1.0, 115 / KMH_PER_MS)
                if gap(1.0) > 0 > gap(115 / KMH_PER_MS)
                else math.nan
            )
            rows.append(
                dict(
                    condition=name,
                    load_label=label,
                    axle_load=load,
                    request=request,
                    force_at_threshold=f4(SPEED),
                    peak_creep=s_peak,
                    peak_force=mu_peak * load,
                    steady_creep=steady,
                    exceed_below_speed=cross,
                )
            )
    return rows


def rig_runs(quick: bool, params: LocomotiveParameters) -> tuple[dict, tuple[float, float, float]]:
    """{(set, drive): RigResult}: dry -> wet -> dry; set "polach-wet" on the leading-axle load,
    "wet" (paper Table 3) on the static load. Returns the runs and (t_wet, t_dry, duration)."""
    times = (1.0, 2.0, 3.0) if quick else (10.0, 20.0, 30.0)
    t1, t2, end = times
    runs = {}
    for name, load in (("polach-wet", leading_axle_load(params)), ("wet", None)):
        for drive in DRIVES:
            runs[(name, drive)] = run_rig(
                drive,
                friction=[(0.0, "dry"), (t1, name), (t2, "dry")],
                duration=end,
                params=params,
                axle_load=load,
            )
    return runs, times


def rig_metrics(r, name: str, times, params: LocomotiveParameters) -> dict:
    """The measured numbers of one dry -> wet -> dry run (SI units)."""
    t1, t2, end = times
    dt = r.t[1] - r.t[0]
    wet = (r.t >= t1) & (r.t < t2)
    late = (r.t >= t2 - min(1.0, 0.25 * (t2 - t1))) & (r.t < t2)
    i_dry = np.searchsorted(r.t, t1) - 1
    load = r.setup.axle_load
    patch = hertz_patch(
        load / 2,
        params.wheel_radius,
        params.rail_crown_radius,
        params.youngs_modulus,
        params.poisson_ratio,
    )
    creep_late = float(r.creep[late].mean())
    v = r.speed[late]
    carried = float(
        np.mean(2 * polach_force(load / 2, creep_late, v, name, patch)) * params.wheel_radius
    )
    _, mu_peak = peak_adhesion(float(v.mean()), name, patch)
    after = r.t >= t2
    restored = r.t[after & (r.cut == 0.0)]
    return dict(
        creep_dry=float(r.creep[i_dry]),
        creep_peak=float(r.creep[wet].max()),
        t_peak=float(r.t[wet][np.argmax(r.creep[wet])] - t1),
        time_above=float(np.sum(r.creep[wet] > r.threshold) * dt),
        time_macro=float(np.sum(r.creep > r.threshold + MACRO_SLIP_MARGIN) * dt),
        creep_wet=creep_late,
        torque_dry=float(r.axle_torque[i_dry]),
        torque_wet=float(r.axle_torque[late].mean()),
        torque_carried=carried,
        torque_peak=float(mu_peak * load * params.wheel_radius),
        recovery=float(restored[0] - t2) if restored.size else math.nan,
        run_after=float(r.t[-1] - t2),
        creep_after=float(r.creep[r.t >= t2 + 0.5].max()),
        torque_end=float(r.axle_torque[-1]),
        request_end=float(r.torque_request[-1] * r.setup.gear_ratio),
        wall_time=float(r.wall_time),
        duration=float(r.t[-1]),
    )


# --- the creep loop of every power circuit (section 3b) and the coupled run (3c) ---------------
def circuit_analysis(quick: bool = False) -> dict:
    """Per circuit: the check rows and dominant modes of both gain sets over the study's
    operating points (quick: the design point's speed and condition only), the analysed loops
    at the design point (both sets, and the designed gains in the set-point PI's form).

    Returns {drive: dict(rows={set: [CheckRow]}, modes={set: [Mode]}, design={set:
    LoopAnalysis}, pi=LoopAnalysis)} and the speeds and conditions used."""
    speeds = (DESIGN_POINT[1],) if quick else CIRCUIT_SPEEDS
    conditions = (DESIGN_POINT[0],) if quick else CONDITIONS
    out = {}
    for drive in CIRCUITS:
        rows = {gs: circuit_check(drive, gs, speeds, conditions) for gs in GAIN_SETS}
        modes = {
            gs: [
                dominant_mode(circuit_closed_loop(drive, gs, r.condition, r.speed, r.side))
                for r in rows[gs]
            ]
            for gs in GAIN_SETS
        }
        design = {gs: circuit_loop(drive, gs, *DESIGN_POINT) for gs in GAIN_SETS}
        out[drive] = dict(
            rows=rows,
            modes=modes,
            design=design,
            pi=circuit_loop(drive, "designed", *DESIGN_POINT, form="pi"),
        )
    return dict(circuits=out, speeds=speeds, conditions=conditions)


def coupled_comparison(quick: bool = False) -> dict:
    """Section 3c: the coupled runs of ``COUPLED_CASES`` (40 s; quick 20 s), what they show
    (``measure``) and the linear loop's prediction (fixed loads and with the load transfer),
    with the load the controlled axle gains per unit cut in the designed run (coupled, and
    the load pattern's)."""
    duration = 20.0 if quick else 40.0
    runs = {case: coupled_run(case, duration) for case in COUPLED_CASES}
    measured = {case: measure(case, r) for case, r in runs.items()}
    linear = {
        case: {
            kind: (slowest_mode if case == "designed" else dominant_mode)(
                linear_prediction(case, kind)
            )
            for kind in ("fixed loads", "load transfer")
        }
        for case in COUPLED_CASES
    }
    r = runs["designed"]
    k = measured["designed"]["axle"]
    w = np.asarray(r.t) >= measured["designed"]["start"]
    cut = np.asarray(r["creep_cut"])[w].max(axis=1)
    load_per_cut = float(np.polyfit(cut, np.asarray(r["normal_force"])[w, k], 1)[0])
    force_per_cut = float(np.polyfit(cut, np.asarray(r["tangential_force"])[w].sum(axis=1), 1)[0])
    loads = np.asarray(r["normal_force"])[w].mean(axis=0)
    creep = np.asarray(r["creep"])[:, k]
    t = np.asarray(r.t)
    # the designed gains' margin at the design point with and without the load transfer
    pt = loop_point(COUPLED_DRIVE, *DESIGN_POINT)
    kp, ki = point_gains(COUPLED_DRIVE, "designed", pt)
    design_pm = {
        kind: slip_loop(plant, kp, ki, CREEP_SAMPLE_PERIOD).phase_margin
        for kind, plant in (
            ("fixed loads", slip_plant(COUPLED_DRIVE, pt)),
            ("load transfer", load_transfer_plant(COUPLED_DRIVE, DESIGN_POINT[0], pt)),
        )
    }
    wet = wet_point()
    dc_gain = {
        kind: float(np.real(np.asarray(plant.dcgain())).ravel()[0])
        for kind, plant in (
            ("fixed loads", slip_plant(COUPLED_DRIVE, wet)),
            (
                "load transfer",
                load_transfer_plant(COUPLED_DRIVE, COUPLED_CONDITION, wet, params=HIGH),
            ),
        )
    }
    return dict(
        runs=runs,
        measured=measured,
        linear=linear,
        duration=duration,
        load_per_cut=load_per_cut,
        force_per_cut=force_per_cut,
        pattern=leading_axle_load_transfer(HIGH)
        / (6 * wet.request * HIGH.gear_ratio / HIGH.wheel_radius),
        wet=wet_change(),
        loads=loads,
        design_pm=design_pm,
        dc_gain=dc_gain,
        creep_before=float(creep[t < wet_change()][-1]),
        creep_peak=float(creep[t >= wet_change()].max()),
    )


# --- the AC drive's checks (section 2b) and the circuits' stiffness (2c) ---------------------
def circuit_stiffness(rig, points) -> dict:
    """Section 2c: each circuit's stiffness at the study point and the wheel's spin pole past
    the adhesion peak on every condition (the falling-side operating points)."""
    torque, motor_speed = study_point()
    v = SPEED
    force = torque * rig.setup.gear_ratio / rig.setup.wheel_radius  # the request at the rail
    n_series = stiffness.series_stiffness(torque, motor_speed)
    n_im, slip = stiffness.induction_stiffness(torque, motor_speed)
    circuits = [
        ("torque source: dc (paper) and ac per axle (FOC)", 0.0),
        ("dc-series: series motor, one of six on the regulated bus", n_series),
        ("induction motor at fixed frequency (an inverter per bogie)", n_im),
    ]
    rows = []
    for label, n in circuits:
        k_m = n * force / v
        for pt in points:
            if pt.side != "falling":
                continue
            slope = pt.slope / v  # dF/dv_s [N/(m/s)]
            pole = stiffness.wheel_pole(k_m, slope, rig.setup.wheel_radius, rig.setup.spin_inertia)
            rows.append(
                dict(
                    circuit=label,
                    n=n,
                    k_m=k_m,
                    condition=pt.condition,
                    creep=pt.creep,
                    slope=slope,
                    pole=pole,
                )
            )
    return dict(
        rows=rows,
        n_series=n_series,
        n_stiff_bus=stiffness.series_stiff_bus(torque, motor_speed),
        n_im=n_im,
        slip=slip,
        force=force,
        torque=torque,
    )


def acd_overshoot(loops: dict) -> dict:
    """{label: step overshoot [%]} of the delay loops' closed loops."""
    t = np.linspace(0, 0.05, 5001)
    out = {}
    for label, item in loops.items():
        _, y = control.step_response(item["closed"], t)
        out[label] = 100 * (float(np.max(y)) - 1.0)
    return out


def cut_figures(cuts) -> dict:
    """Per torque cut: 2 % settling time (``nan`` where the ripple is wider than the band),
    and from 40 ms on (DC within 0.7 % of its target) the mean torque and the ripple, peak to
    peak, of the torque and of its 1 ms (one carrier period) moving mean."""
    out = {}
    start = study_point()[0]
    for label, (t, torque) in cuts.items():
        target = start * 0.6
        band = 0.02 * (start - target)
        n = max(1, int(round(1e-3 / (t[1] - t[0]))))
        mean = np.convolve(torque, np.ones(n) / n, mode="valid")
        late = t > 0.04
        tail, mean_tail = torque[late], mean[t[n - 1 :] > 0.04]
        outside = np.nonzero(np.abs(torque - target) > band)[0]
        settle = (
            math.nan if np.ptp(tail) > band else (float(t[outside[-1]]) if outside.size else 0.0)
        )
        out[label] = dict(
            settle=settle,
            target=target,
            mean=float(tail.mean()),
            ripple=float(np.ptp(tail)),
            mean_ripple=float(np.ptp(mean_tail)),
        )
    return out


def ac_robustness(quick: bool = False) -> dict:
    """Section 2b's runs: field-weakening speed ramps (averaged and switching inverter), the
    first design's flux law without forcing or voltage feedback (its trip, or its run), and
    with the trip lifted at the fastest ramp (``runaway``, None if it trips even so),
    rotor-resistance detuning against the textbook relation, and the current loops with the
    inverter's delay (their margins and step overshoot [%]) with the simulated drive's torque
    step. ``quick``: fewer ramps, ratios and shorter detuning runs."""
    accels = (30.0, 60.0) if quick else checks.RAMP_ACCELERATIONS
    averaged = checks.field_weakening_ramps("averaged", accels)
    switching = checks.field_weakening_ramps("switching", (60.0,) if quick else (30.0, 60.0))
    old = FOCParameters(flux_bandwidth=1e-3, fw_bandwidth=0.0)
    old_runs = {}
    for a in accels:
        try:
            old_runs[a] = checks.field_weakening_ramps("averaged", (a,), foc=old)[a]
        except OverCurrentTrip as trip:
            old_runs[a] = str(trip)
    seconds = 10.0 if quick else 20.0
    detune = checks.detuning_rows(
        ratios=(0.7, 1.0, 1.3) if quick else checks.DETUNING_RATIOS, seconds=seconds
    )
    delay = AC_INVERTER_DELAY
    loops = checks.delay_loops(delay)
    step = checks.delay_step(delay)
    # the first design's flux law with the trip lifted (trip_current_ratio 9): the runaway
    top = max(averaged)
    try:
        runaway = checks.field_weakening_ramps(
            "averaged",
            (top,),
            foc=FOCParameters(flux_bandwidth=1e-3, fw_bandwidth=0.0, trip_current_ratio=9.0),
        )[top]
    except OverCurrentTrip:
        runaway = None
    return dict(
        accels=accels,
        averaged=averaged,
        switching=switching,
        old_runs=old_runs,
        runaway=runaway,
        seconds=seconds,
        detune=detune,
        delay=delay,
        loops=loops,
        step=step,
        overshoot=acd_overshoot(loops),
        delay_margins={label: margins(item["loop"]) for label, item in loops.items()},
    )


def pi_loops(creep: dict) -> dict:
    """{(drive, condition): (OperatingPoint, LoopAnalysis)}: the set-point PI
    (``drives.adhesion_control``'s defaults, ``set_point_pi_tf``) closing the rig's creep loop
    at every stable-side point of ``creep`` (``creep_loops``'s)."""
    tf = set_point_pi_tf(PIControllerParameters())
    out = {}
    for (drive, name, side), (pt, _) in creep.items():
        if side != "stable":
            continue
        out[(drive, name)] = (pt, creep_loop(make_rig(drive), pt, controller_tf=tf))
    return out


def run_study(quick: bool = False, params: LocomotiveParameters | None = None) -> dict:
    """Everything the report shows, computed (SI units; the report's figures and numbers read
    it).

    Parameters
    ----------
    quick : bool
        Short rig runs (changes at 1 s and 2 s, 3 s in all), the circuits at their design
        point only, shorter coupled runs and fewer AC checks (tests).
    params : LocomotiveParameters, optional
        The rig's locomotive; default the study's ``COUPLED_PARAMS`` (the rig's loops at the
        threshold need an axle the wet rail holds there: the rod at the bogie's mass centre).

    Returns
    -------
    dict
        ``params``, ``quick``, the current ``loops`` (``current_loops``), the ``rigs`` per
        drive, the rig's creep loops (``creep``, ``creep_loops``) and their stable-side
        ``points`` on the DC rig, the torque ``cuts`` and their ``cut`` figures, the rig
        ``runs``, their ``times`` and ``metrics``, the ``wet_rows`` (``wet_set_check``), the
        switching inverter's ``switching_cost`` [s of wall time per simulated s], ``robust``
        (``ac_robustness``), ``stiffness`` (``circuit_stiffness``), ``pi_loops``,
        ``circuits`` (``circuit_analysis``) and ``coupled`` (``coupled_comparison``).
    """
    p = parameter_set(COUPLED_PARAMS) if params is None else params
    loops = current_loops()
    rigs = {d: make_rig(d, params=p) for d in DRIVES}
    creep = creep_loops(rigs)
    cuts = {
        "DC": torque_cut("dc"),
        "AC averaged": torque_cut("ac"),
        "AC switching (1 kHz PWM)": torque_cut("ac", "switching"),
    }
    runs, times = rig_runs(quick, p)
    metrics = {key: rig_metrics(r, key[0], times, p) for key, r in runs.items()}
    wet_rows = wet_set_check(p)
    switching = run_rig("ac", friction="dry", duration=0.01, params=p, fidelity="switching")
    robust = ac_robustness(quick)
    circuits = circuit_analysis(quick)
    coupled = coupled_comparison(quick)
    rig = make_rig("dc", params=p)
    return dict(
        params=p,
        quick=quick,
        loops=loops,
        rigs=rigs,
        creep=creep,
        points=operating_points(rigs["dc"]),
        cuts=cuts,
        cut=cut_figures(cuts),
        runs=runs,
        times=times,
        metrics=metrics,
        wet_rows=wet_rows,
        switching_cost=switching.wall_time / switching.t[-1],
        robust=robust,
        rig=rig,
        stiffness=circuit_stiffness(rig, operating_points(rig)),
        pi_loops=pi_loops(creep),
        circuits=circuits,
        coupled=coupled,
    )
