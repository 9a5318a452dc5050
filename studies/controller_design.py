"""Controller design on the single-wheelset rig: DC and AC current loops and the creep loop.

python-control models, side by side for the DC and the AC drive:

* **current loops**: the DC armature-current loop and the AC field-oriented d/q current loops,
  as PI x plant (back-EMF and cross-coupling fed forward), once as simulated (no converter
  delay) and once with the converter's dead time (``DC_CONVERTER_DELAY``,
  ``AC_INVERTER_DELAY``, Pade approximations); their closed loops are checked against each
  drive's own ``linearize``;
* **creep loop**: the rig (``exuloco.rig.Rig.linearize``: wheel spin + drive, train speed held)
  sampled with a zero-order hold at the creep controller's period, closed by the controller's
  discrete PI ``kp + ki dt z/(z - 1)`` times the torque request (the cut multiplies it), at dry
  and wet operating points on both sides of the adhesion peak (``operating_points``).

Margins come from ``control.stability_margins`` on the frequency response (an FRD on a dense
grid: its polynomial route lost 2 % of crossover accuracy on the 9-state AC loop);
bandwidths are the first -3 dB frequency of the closed loop. The report also runs the rig:
dry -> wet at 10 s and wet -> dry at 20 s, for both drives, on Polach's wet set (on the
most-unloaded axle's load, where notch 8 exceeds wet adhesion) and on the paper's Table 3 wet
set (which never reaches the 4 % threshold).

``write_report(out_dir)`` writes ``controller_report.md`` with its PNG figures beside it;
``python -m studies.controller_design --out DIR`` does the same (``--quick`` for short rig runs).

Example
-------
>>> loop = current_loop("dc")
>>> round(loop.phase_margin), round(loop.bandwidth / (2 * 3.14159265), 1)
(90, 20.0)
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from contact import condition as friction_condition
from drives import (ACDrive, CreepControllerParameters, DCDrive, EnvelopeParameters,
                    InverterParameters)
from drives import motor_torque as envelope_motor_torque
from exuloco import LocomotiveParameters
from exuloco.rig import LEADING_AXLE_LOAD_TRANSFER, Rig, make_drive, rig_setup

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


# --- frequency-domain helpers --------------------------------------------------------------
def _grid(sys) -> np.ndarray:
    top = 0.999 * math.pi / sys.dt if sys.isdtime(strict=True) else 1e5
    return np.geomspace(1e-3, top, 600)


def margins(loop) -> dict:
    """Gain and phase margins of the negative-feedback loop ``loop``.

    ``control.stability_margins`` (all crossovers) on the loop's frequency response over a
    dense grid (up to 0.999 x Nyquist for a sampled loop). Returns ``gain_margin`` (the
    smallest factor > 1 by which the gain may grow, inf if none) at ``phase_crossover``
    [rad/s], ``lower_gain_margin`` (the largest factor < 1 by which it may shrink: a loop
    closed around an unstable plant needs a minimum gain; 0 if none) at
    ``lower_phase_crossover``, and the smallest ``phase_margin`` [deg] at ``gain_crossover``.

    Example
    -------
    >>> m = margins(control.tf([10.0], [1.0, 0.0]))
    >>> m["gain_margin"], round(m["phase_margin"]), round(m["gain_crossover"], 3)
    (inf, 90, 10.0)
    """
    omega = _grid(loop)
    response = control.frequency_response(loop, omega)
    frd = control.frd(np.asarray(response.complex).ravel(), omega)
    gms, pms, _, wpcs, wgcs, _ = (np.atleast_1d(v) for v in
                                  control.stability_margins(frd, returnall=True))
    out = {"gain_margin": math.inf, "phase_crossover": math.nan,
           "lower_gain_margin": 0.0, "lower_phase_crossover": math.nan,
           "phase_margin": math.inf, "gain_crossover": math.nan}
    for gm, w in zip(gms, wpcs):
        if gm > 1 and gm < out["gain_margin"]:
            out["gain_margin"], out["phase_crossover"] = float(gm), float(w)
        elif gm < 1 and gm > out["lower_gain_margin"]:
            out["lower_gain_margin"], out["lower_phase_crossover"] = float(gm), float(w)
    if len(pms):
        i = int(np.argmin(pms))
        out["phase_margin"], out["gain_crossover"] = float(pms[i]), float(wgcs[i])
    return out


def bandwidth(closed) -> float:
    """First frequency [rad/s] where |T| falls 3 dB below its zero-frequency gain."""
    omega = _grid(closed)
    mag = np.abs(np.asarray(control.frequency_response(closed, omega).complex).ravel())
    level = abs(complex(np.asarray(closed.dcgain()).ravel()[0])) / math.sqrt(2)
    below = np.nonzero(mag < level)[0]
    if below.size == 0:
        return math.inf
    i = int(below[0])
    if i == 0:
        return float(omega[0])
    gain = lambda w: abs(complex(np.asarray(closed(np.exp(1j * w * closed.dt)
                                                  if closed.isdtime(strict=True) else 1j * w)
                                            ).ravel()[0])) - level
    return float(brentq(gain, omega[i - 1], omega[i], xtol=1e-9))


@dataclass(frozen=True)
class LoopAnalysis:
    """One loop: open loop L, closed loop T = L/(1 + L) and their figures (rad/s, deg)."""

    name: str
    open_loop: object
    closed_loop: object
    gain_margin: float              #: [1] > 1, inf if the phase never crosses -180 deg above
    phase_crossover: float          #: of gain_margin [rad/s]
    lower_gain_margin: float        #: [1] < 1: minimum gain factor (unstable plant), else 0
    lower_phase_crossover: float    #: [rad/s]
    phase_margin: float             #: [deg]
    gain_crossover: float           #: [rad/s]
    bandwidth: float                #: closed-loop -3 dB [rad/s]
    plant_rhp_poles: int            #: open-loop plant poles with Re > 0 (|z| > 1 sampled)
    closed_loop_stable: bool

    @staticmethod
    def db(gain: float) -> float:
        """20 log10(gain) [dB] (-inf for 0)."""
        return 20 * math.log10(gain) if gain > 0 else -math.inf


def _unstable(poles, sampled: bool) -> int:
    poles = np.asarray(poles)
    return int(np.sum(np.abs(poles) > 1 + 1e-9) if sampled else np.sum(poles.real > 1e-9))


def analyse(name: str, loop, plant) -> LoopAnalysis:
    """Margins, crossovers, bandwidth and stability of the negative-feedback loop ``loop``."""
    closed = control.feedback(loop, 1)
    sampled = loop.isdtime(strict=True)
    return LoopAnalysis(name, loop, closed, **margins(loop), bandwidth=bandwidth(closed),
                        plant_rhp_poles=_unstable(plant.poles(), sampled),
                        closed_loop_stable=_unstable(closed.poles(), sampled) == 0)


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
    envelope = EnvelopeParameters(wheel_radius=p.wheel_radius, gear_ratio=p.gear_ratio)
    return (float(envelope_motor_torque(SPEED, 8, envelope)),
            SPEED / p.wheel_radius * p.gear_ratio)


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
    a = np.array([[-(g.kp + r) / sls, w, 1 / sls, 0.0],
                  [-w, -(g.kp + r) / sls, 0.0, 1 / sls],
                  [-g.ki, 0.0, 0.0, 0.0],
                  [0.0, -g.ki, 0.0, 0.0]])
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
    return control.ss(a[np.ix_(keep, keep)], b[keep, :1], c[it:it + 1, keep],
                      np.asarray(lin.D)[it:it + 1, :1])


# --- creep loop ------------------------------------------------------------------------------
@dataclass(frozen=True)
class OperatingPoint:
    """A creep-loop operating point on an adhesion curve (SI units)."""

    condition: str
    side: str                   #: "stable" (rising curve) or "falling"
    creep: float                #: [1]
    force: float                #: axle tangential force there [N]
    slope: float                #: dF/ds [N per unit creep]
    equilibrium: bool           #: the notch-8 drive can hold it (G T = R F within the request)


def leading_axle_load(params: LocomotiveParameters | None = None) -> float:
    """Axle load of the most-unloaded axle under notch-8 traction [N] (``LEADING_AXLE_LOAD_TRANSFER``)."""
    p = LocomotiveParameters() if params is None else params
    return p.static_axle_load - LEADING_AXLE_LOAD_TRANSFER


def make_rig(drive: str, axle_load: float | None = None,
             params: LocomotiveParameters | None = None) -> Rig:
    """The rig of ``drive`` at ``axle_load`` [N] (default: the leading-axle load)."""
    p = LocomotiveParameters() if params is None else params
    load = leading_axle_load(p) if axle_load is None else axle_load
    return Rig(make_drive(drive), rig_setup(p, load),
               CreepControllerParameters(threshold=p.creep_threshold))


def adhesion_peak(rig: Rig, cond, speed: float = SPEED) -> tuple[float, float]:
    """(creep [1], axle force [N]) at the adhesion peak on the rig's axle load."""
    c = friction_condition(cond)
    res = minimize_scalar(lambda s: -rig.force(s, speed, c), bounds=(1e-5, 1.0),
                          method="bounded", options={"xatol": 1e-10})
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
        s_stable = threshold if target < request else brentq(lambda s: f(s) - target, 0.0, s_peak,
                                                             xtol=1e-14)
        for side, s in (("stable", s_stable), ("falling", 2.0 * s_peak)):
            h = 1e-7
            slope = (f(s + h) - f(s - h)) / (2 * h)
            points.append(OperatingPoint(name, side, float(s), float(f(s)), float(slope),
                                         bool(f(s) <= request * (1 + 1e-9))))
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
        stable = [p for p in operating_points(rig, speed, (point.condition,))
                  if p.side == "stable"][0]
        drive_point = (rig.setup.wheel_radius * stable.force / rig.setup.gear_ratio,
                       rig.setup.gear_ratio * speed * (1 + stable.creep) / rig.setup.wheel_radius)
    sys = rig.linearize(point.condition, point.creep, speed, hold_speed=True,
                        drive_point=drive_point)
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


def creep_loop(rig: Rig, point: OperatingPoint, speed: float = SPEED,
               controller_tf=None) -> LoopAnalysis:
    """The sampled creep loop at ``point``: request x PI(z) x ZOH(plant), state space.

    Linear while a cut is pending (the controller engages above the threshold and restores at
    a limited rate; the loop is the one its PI closes at that point). ``controller_tf``: another
    controller's C(z) (e.g. ``set_point_pi_tf``); default the threshold law's.
    """
    plant = control.sample_system(creep_plant(rig, point, speed), rig.controller.sample_period,
                                  "zoh")
    pi = control.ss(creep_controller_tf(rig.controller) if controller_tf is None
                    else controller_tf)
    loop = rig.torque_request(speed) * pi * plant
    return analyse(f"{point.condition} {point.side} s={point.creep * 100:.2f}%", loop, plant)


def write_report(out_dir, quick: bool = False) -> Path:
    """Run the analysis and the rig, write ``controller_report.md`` and figures into ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Directory (created if missing) for the report and its PNG figures.
    quick : bool
        Short rig runs (changes at 1 s and 2 s, 3 s in all) for tests; the full report uses
        10 s and 20 s, 30 s in all.

    Returns
    -------
    Path of the Markdown report.
    """
    from studies._controller_report import build_report
    return build_report(Path(out_dir), quick=quick)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m studies.controller_design",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--quick", action="store_true", help="short rig runs (for tests)")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    path = write_report(args.out, quick=args.quick)
    print(f"wrote {path} in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
