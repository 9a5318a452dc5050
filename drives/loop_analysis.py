"""Margins, bandwidth and stability of a feedback loop (python-control), written once.

Used by the slip-loop design (``drives.slip_loop``) and the controller report
(``studies.controllers``). Margins come from ``control.stability_margins`` on the loop's
frequency response over a dense grid (an FRD: the polynomial route lost 2 % of crossover
accuracy on a 9-state AC loop); a sampled loop is evaluated up to 0.999 x Nyquist.

Example
-------
>>> import control
>>> m = margins(control.tf([10.0], [1.0, 0.0]))
>>> m["gain_margin"], round(m["phase_margin"]), round(m["gain_crossover"], 3)
(inf, 90, 10.0)
>>> round(m["delay_margin"], 4)
0.1571
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq


def frequency_grid(sys, low: float = 1e-3, high: float = 1e5, points: int = 600) -> np.ndarray:
    """A log grid [rad/s] from ``low`` to ``high`` (to 0.999 x Nyquist for a sampled system)."""
    top = 0.999 * math.pi / sys.dt if sys.isdtime(strict=True) else high
    return np.geomspace(low, top, points)


def margins(loop, omega=None) -> dict:
    """Gain, phase and delay margins of the negative-feedback loop ``loop``.

    Returns ``gain_margin`` (the smallest factor > 1 by which the gain may grow, inf if none)
    at ``phase_crossover`` [rad/s]; ``lower_gain_margin`` (the largest factor < 1 by which it
    may shrink: a loop closed around an unstable plant needs a minimum gain; 0 if none) at
    ``lower_phase_crossover``; the smallest ``phase_margin`` [deg] at ``gain_crossover``
    [rad/s]; ``delay_margin`` [s], the smallest extra dead time that destabilises the loop,
    min over the gain crossovers of phase margin [rad] / crossover (inf without a crossover);
    and ``phase_distance`` [deg] at ``distance_crossover``, the least distance of a crossing's
    phase to a critical phase -180 + k 360 (``analyse`` reports it as the phase margin of a
    stable loop).
    """
    omega = frequency_grid(loop) if omega is None else np.asarray(omega, float)
    response = control.frequency_response(loop, omega)
    frd = control.frd(np.asarray(response.complex).ravel(), omega)
    gms, pms, _, wpcs, wgcs, _ = (
        np.atleast_1d(v) for v in control.stability_margins(frd, returnall=True)
    )
    out = {
        "gain_margin": math.inf,
        "phase_crossover": math.nan,
        "lower_gain_margin": 0.0,
        "lower_phase_crossover": math.nan,
        "phase_margin": math.inf,
        "gain_crossover": math.nan,
        "delay_margin": math.inf,
        "phase_distance": math.inf,
        "distance_crossover": math.nan,
    }
    for gm, w in zip(gms, wpcs):
        if gm > 1 and gm < out["gain_margin"]:
            out["gain_margin"], out["phase_crossover"] = float(gm), float(w)
        elif gm < 1 and gm > out["lower_gain_margin"]:
            out["lower_gain_margin"], out["lower_phase_crossover"] = float(gm), float(w)
    if len(pms):
        i = int(np.argmin(pms))
        out["phase_margin"], out["gain_crossover"] = float(pms[i]), float(wgcs[i])
        # the distance of each crossing's phase to the nearest critical phase (-180 + k 360):
        # a crossing whose unwrapped phase lies near -360 is far from -1, though its margin
        # counted from -180 reads about -180 (a resonance's extra 0 dB crossing)
        distance = 180.0 - np.abs((np.asarray(pms, float) - 180.0 + 180.0) % 360.0 - 180.0)
        j = int(np.argmin(distance))
        out["phase_distance"], out["distance_crossover"] = float(distance[j]), float(wgcs[j])
        delays = [math.radians(pm % 360.0) / w for pm, w in zip(pms, wgcs) if w > 0]
        if delays:
            out["delay_margin"] = float(min(delays))
    return out


def bandwidth(closed) -> float:
    """First frequency [rad/s] where |T| falls 3 dB below its zero-frequency gain."""
    omega = frequency_grid(closed)
    mag = np.abs(np.asarray(control.frequency_response(closed, omega).complex).ravel())
    level = abs(complex(np.asarray(closed.dcgain()).ravel()[0])) / math.sqrt(2)
    below = np.nonzero(mag < level)[0]
    if below.size == 0:
        return math.inf
    i = int(below[0])
    if i == 0:
        return float(omega[0])

    def gain(w):
        z = np.exp(1j * w * closed.dt) if closed.isdtime(strict=True) else 1j * w
        return abs(complex(np.asarray(closed(z)).ravel()[0])) - level

    return float(brentq(gain, omega[i - 1], omega[i], xtol=1e-9))


def unstable_poles(poles, sampled: bool) -> int:
    """How many poles are unstable: Re > 0 (continuous) or |z| > 1 (sampled)."""
    poles = np.asarray(poles)
    return int(np.sum(np.abs(poles) > 1 + 1e-9) if sampled else np.sum(poles.real > 1e-9))


def continuous_poles(sys) -> np.ndarray:
    """Poles [1/s] of ``sys``; a sampled system's mapped back, ln(z)/dt."""
    poles = np.asarray(sys.poles(), dtype=complex)
    if sys.isdtime(strict=True):
        return np.log(poles[np.abs(poles) > 0]) / sys.dt
    return poles


@dataclass(frozen=True)
class LoopAnalysis:
    """One loop: open loop L, closed loop T = L/(1 + L) and their figures (rad/s, deg, s)."""

    name: str
    open_loop: object
    closed_loop: object
    gain_margin: float  #: [1] > 1, inf if the phase never crosses -180 deg above
    phase_crossover: float  #: of gain_margin [rad/s]
    lower_gain_margin: float  #: [1] < 1: minimum gain factor (unstable plant), else 0
    lower_phase_crossover: float  #: [rad/s]
    phase_margin: float  #: [deg]
    gain_crossover: float  #: [rad/s]
    delay_margin: float  #: [s]
    bandwidth: float  #: closed-loop -3 dB [rad/s]
    plant_rhp_poles: int  #: open-loop plant poles with Re > 0 (|z| > 1 sampled)
    closed_loop_stable: bool

    @staticmethod
    def db(gain: float) -> float:
        """20 log10(gain) [dB] (-inf for 0)."""
        return 20 * math.log10(gain) if gain > 0 else -math.inf

    def dominant_pole(self) -> complex:
        """The closed-loop pole [1/s] nearest the imaginary axis (continuous equivalent)."""
        poles = continuous_poles(self.closed_loop)
        return complex(poles[int(np.argmax(poles.real))])


def analyse(name: str, loop, plant) -> LoopAnalysis:
    """Margins, crossovers, bandwidth and stability of the negative-feedback loop ``loop``
    around ``plant`` (for its count of unstable poles)."""
    closed = control.feedback(loop, 1)
    sampled = loop.isdtime(strict=True)
    m = margins(loop)
    stable = unstable_poles(closed.poles(), sampled) == 0
    distance, w = m.pop("phase_distance"), m.pop("distance_crossover")
    if stable and distance < math.inf:  # a stable loop's margin: its closest approach to -1
        m["phase_margin"], m["gain_crossover"] = distance, w
    return LoopAnalysis(
        name,
        loop,
        closed,
        **m,
        bandwidth=bandwidth(closed),
        plant_rhp_poles=unstable_poles(plant.poles(), sampled),
        closed_loop_stable=stable,
    )
