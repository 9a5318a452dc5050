"""The creep controllers' PI gains per power circuit: designed on each circuit's own plant,
scheduled with speed and request, and the paper's set kept by name.

The paper's gains (proportional 20, integral 200 /s) suit a fast per-axle torque actuator;
through the main alternator's 0.3 s excitation lag (``dc-series``) they make the creep loop
unstable (a pole pair at +0.1 +- 7 j /s at the design point: the hunting the coupled run
shows). Each circuit therefore gets gains designed on its own linearised creep loop
(``drives.slip_loop``, operating points from ``exuloco.simulation.slip_design``) for a stated crossover
with at least a 60 deg phase margin wherever the wheel sits at its adhesion peak (zero slope,
the least phase the stable side gives): the gain set at ``DESIGN_SPEED`` on Polach's wet set,
the PI's zero for the worst peak over 0-115 km/h and the three reference conditions
(``exuloco.simulation.slip_design.design``).

**Gain schedule.** A cut fraction changes the wheel's acceleration by R G T_req / J per unit,
and the measured creep is the slip velocity over max(v, crossover speed): the plant's gain
grows as T_req / max(v, v_x), 2.7 times the design value at 20 km/h and a sixth of it at
115 km/h (notch 8). The designed gains are multiplied by its inverse
(``schedule_factor``), so the loop keeps its crossover over the speed range and the notches;
the factor is bounded to [``LoopGains.min_factor``, ``MAX_FACTOR``] (at notch 0 there is
nothing to control; a fast actuator keeps half its gains at standstill, where the linear loop
allows it and a slip at a wet start needs it). The paper's set is used as published, fixed.

Names (``GAIN_SETS``): ``"designed"`` (the default) and ``"paper"``, chosen with the
controller parameter ``gains`` (``--controller-param gains=paper``). Explicit
``proportional_gain``/``integral_gain`` replace the set's numbers (and, with ``"designed"``,
are scheduled about the same design point). The laws without a PI (``readhesion``,
``fuzzy``) take no gains.

Example
-------
>>> g = DESIGNED_GAINS["dc-series"]
>>> round(schedule_factor(g, g.design_request, g.design_speed, 4.0), 6)
1.0
>>> split_gains({"gains": "paper", "threshold": 0.03})
('paper', {'threshold': 0.03})
"""

from __future__ import annotations

from dataclasses import dataclass

GAIN_SETS = ("designed", "paper")
#: the paper's creep-controller gains (its Fig. 5 loop; a fast per-axle torque actuator)
PAPER_GAINS = (20.0, 200.0)
#: [m/s] the speed of the design point (the paper's 45 km/h)
DESIGN_SPEED = 12.5
#: bounds of the gain schedule's factor [1]
MIN_FACTOR, MAX_FACTOR = 0.05, 20.0


@dataclass(frozen=True)
class LoopGains:
    """A circuit's designed PI gains and the point they were designed at (SI units)."""

    kp: float  #: [1] cut per unit creep excess
    ki: float  #: [1/s]
    crossover: float  #: the stated crossover [rad/s]
    phase_margin: float  #: the stated phase margin [deg]
    design_request: float  #: the notch-8 motor torque request at the design speed [N m]
    design_speed: float  #: [m/s]
    why: str  #: why this crossover
    #: the least schedule factor [1]: at standstill the plant's gain is 8.5 times the design
    #: value (the starting torque over the crossover speed), the factor 0.12; a fast actuator
    #: keeps at least half its gains there, or a slip at a wet start outruns the PI
    min_factor: float = 0.05


#: designed by ``exuloco.simulation.slip_design.design(drive, crossover, 60.0)``
#: (tests/exuloco/test_slip_design.py re-derives them from each circuit's plant)
DESIGNED_GAINS = {
    "dc": LoopGains(
        7.82,
        20.55,
        5.0,
        60.0,
        3556.81,
        DESIGN_SPEED,
        "half the bogies' longitudinal mode on their traction rods (1.7 Hz, 10.7 rad/s, "
        "lightly damped and absent from the loop model): a fast per-axle armature loop "
        "allows far more (the paper's gains cross at 14 rad/s)",
        0.5,
    ),
    "ac": LoopGains(
        7.683,
        21.74,
        5.0,
        60.0,
        3556.81,
        DESIGN_SPEED,
        "as dc: below the bogie mode; the FOC torque loop allows far more",
        0.5,
    ),
    "dc-series": LoopGains(
        3.526,
        1.134,
        1.5,
        60.0,
        3556.81,
        DESIGN_SPEED,
        "the excitation's 0.3 s lag leaves at most 5.5 rad/s for a 60 deg margin at the design "
        "point; 1.5 rad/s, a trial crossover well below that limit, with the zero placed for the slowest wheel "
        "(115 km/h: the series motors' stiffness is the wheel's only damping at the peak)",
    ),
    "ac-bogie": LoopGains(
        15.84,
        44.90,
        5.0,
        60.0,
        3556.81,
        DESIGN_SPEED,
        "as ac: one FOC current loop per bogie is a fast actuator; the three motors' stiffness "
        "at one frequency adds phase (the PI's zero at 2.8 rad/s, below the crossover), and it "
        "keeps half its gains at standstill",
        0.5,
    ),
}


def schedule_factor(
    gains: LoopGains, request: float, speed: float, crossover_speed: float
) -> float:
    """The gain factor [1] at the motor torque ``request`` [N m] and ``speed`` [m/s]:
    (T_d / max(v_d, v_x)) / (T_req / max(v, v_x)), within [gains.min_factor, MAX_FACTOR]."""
    plant = max(request, 1e-9) / max(abs(speed), crossover_speed)
    design = gains.design_request / max(gains.design_speed, crossover_speed)
    return min(max(design / plant, gains.min_factor), MAX_FACTOR)


def split_gains(controller_params: dict | None) -> tuple[str, dict]:
    """(gain set name, the other controller parameters) from a ``controller_params`` dict;
    an unknown set name raises ValueError naming the valid ones."""
    params = dict(controller_params or {})
    name = params.pop("gains", "designed")
    if name not in GAIN_SETS:
        raise ValueError(
            f"controller parameter gains = {name!r}; valid: "
            + ", ".join(repr(k) for k in GAIN_SETS)
        )
    return name, params
