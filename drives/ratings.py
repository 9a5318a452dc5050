"""Motor and circuit ratings derived from a locomotive's traction ratings.

Every drive parameter class is sized for the GT46C-ACe (``EnvelopeParameters()``: 600 / 520
kN, 2780 kW at the rail, 115 km/h, 1.016 m wheels, gear 90/17). A locomotive with other ratings
gets machines of the same per-unit design, scaled to its own duty points by four ratios of its
envelope to the reference's:

* ``torque`` k_T: the continuous effort's motor torque (gear loss included);
* ``starting`` k_S: the starting effort's motor torque;
* ``corner`` k_W: the motor speed at the corner (rail power / continuous effort);
* ``top`` k_V: the motor speed at the maximum speed.

The rules, per circuit (the reasons in brief):

* ``"dc"`` (fixed field, converter voltage kept at 1.8 kV): the flux constant as 1/k_V, so the
  back-EMF at the maximum speed stays under the converter; the currents as k_T k_V (rated) and
  k_S k_V (the limit); resistance and inductance as 1/(k_T k_V) (the per-unit drop and the
  armature time constant kept); the rated speed as k_W.
* ``"ac"``, ``"ac-bogie"`` (induction motor, volts per hertz and per-unit impedances kept):
  rated frequency, rated voltage and the DC link as k_W (the field-weakening onset at the same
  multiple of the corner); currents as k_T, the current limit as k_S; resistances as k_W/k_T,
  inductances as 1/k_T (the rated slip and the leakage per unit unchanged); the rated power as
  k_T k_W; the bogie trim's floor torque as k_T.
* ``"dc-series"`` (series motors on one alternator, the bus voltage kept at the corner): the flux
  constants as 1/k_W, the currents as k_T k_W (the continuous current, the knee; the short-time
  cap at ``short_time_current_ratio`` of continuous); resistances and inductances as
  1/(k_T k_W); the alternator's ceiling in proportion to what the maximum speed needs at full
  field.

For the reference every ratio is 1 and the derived values are the classes' defaults exactly.
``check_top_speed`` then asks the circuit itself for the envelope's request at the maximum
speed, so a voltage set by hand that cannot carry the power there is refused before a run.

Example
-------
>>> from drives.envelope import EnvelopeParameters
>>> derive_options("dc", EnvelopeParameters()) == {}
True
>>> heavy = EnvelopeParameters(continuous_tractive_effort=624e3, starting_tractive_effort=720e3)
>>> options = derive_options("ac", heavy)     # 20 % more torque at a 20 % lower corner
>>> round(options["rated_power"]), round(options["rated_frequency"], 2)
(472800, 15.07)
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from drives.envelope import EnvelopeParameters, motor_torque


@dataclass(frozen=True)
class RatingRatios:
    """The four ratios of a locomotive's duty points to the reference's [1]."""

    torque: float  #: continuous motor torque, k_T
    starting: float  #: starting motor torque, k_S
    corner: float  #: motor speed at the corner, k_W
    top: float  #: motor speed at the maximum speed, k_V
    short_time: float  #: short-time current ratio over the reference's


REFERENCE = EnvelopeParameters()


def ratios(envelope: EnvelopeParameters) -> RatingRatios:
    """The ratios of ``envelope``'s duty points to the GT46C-ACe's (``REFERENCE``)."""
    e, r = envelope, REFERENCE
    return RatingRatios(
        torque=e.rated_motor_torque(e.continuous_tractive_effort)
        / r.rated_motor_torque(r.continuous_tractive_effort),
        starting=e.rated_motor_torque(e.starting_tractive_effort)
        / r.rated_motor_torque(r.starting_tractive_effort),
        corner=e.corner_motor_speed / r.corner_motor_speed,
        top=e.top_motor_speed / r.top_motor_speed,
        short_time=e.short_time_current_ratio / r.short_time_current_ratio,
    )


def _scaled(cls, rules: dict) -> dict:
    """{field: default x factor} for ``cls``'s fields in ``rules``."""
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}
    return {name: defaults[name] * factor for name, factor in rules.items()}


def _dc(k: RatingRatios) -> dict:
    from drives.dc_motor import DCMotorParameters

    current = k.torque * k.top
    return _scaled(
        DCMotorParameters,
        {
            "flux_constant": 1 / k.top,
            "rated_current": current,
            "max_current": k.starting * k.top,
            "armature_resistance": 1 / current,
            "armature_inductance": 1 / current,
            "rated_speed": k.corner,
        },
    )


def _induction(k: RatingRatios) -> dict:
    from drives.foc import FOCParameters
    from drives.induction_motor import InductionMotorParameters
    from drives.inverter import InverterParameters

    impedance = k.corner / k.torque
    out = _scaled(
        InductionMotorParameters,
        {
            "stator_resistance": impedance,
            "rotor_resistance": impedance,
            "stator_leakage_inductance": 1 / k.torque,
            "rotor_leakage_inductance": 1 / k.torque,
            "magnetizing_inductance": 1 / k.torque,
            "rated_voltage": k.corner,
            "rated_frequency": k.corner,
            "rated_power": k.torque * k.corner,
        },
    )
    out.update(_scaled(FOCParameters, {"max_current": k.starting}))
    out.update(_scaled(InverterParameters, {"dc_link_voltage": k.corner}))
    return out


def _ac_bogie(k: RatingRatios) -> dict:
    from drives.ac_bogie import TorqueTrimParameters

    return {**_induction(k), **_scaled(TorqueTrimParameters, {"floor_torque": k.torque})}


def _top_speed_point(axles: int, envelope: EnvelopeParameters):
    """(request [N m per motor], commands, motor speeds [rad/s]) of ``envelope``'s notch 8 just
    below its maximum speed, for ``axles`` motors."""
    import numpy as np

    speed = 0.999 * envelope.max_speed
    request = float(motor_torque(speed, 8, envelope))
    omega = np.full(axles, speed / envelope.wheel_radius * envelope.gear_ratio)
    return request, np.full(axles, request), omega


def _series_top_emf(options: dict, envelope: EnvelopeParameters) -> float:
    """The alternator EMF [V] the dc-series circuit with ``options`` needs to carry
    ``envelope``'s notch-8 request at the maximum speed: its own steady state there (the
    motors at full field, their IR drop and the rectifier's commutation drop), the ceiling
    lifted out of the way."""
    from drives.circuits import make_circuit

    circuit = make_circuit("dc-series", options={**options, "max_emf": 9e4})
    _, commands, omega = _top_speed_point(circuit.axles, envelope)
    return float(circuit.initial_state(commands, omega)[-1])


def series_ceiling_ratio(fields: dict, envelope: EnvelopeParameters = REFERENCE) -> float:
    """The alternator EMF the dc-series circuit with ``fields`` (series-motor and alternator
    fields over the defaults) needs at the maximum speed of ``envelope``, over what the
    default circuit needs on the GT46C-ACe (1362 V) [1]. ``MainAlternatorParameters.max_emf``
    x this keeps the default ceiling's margin over the need (1400 V over 1362 V): an
    alternator is sized for the motors it feeds, so a motor that needs more voltage at the top
    speed (a lower knee, more resistance) gets a ceiling in proportion.

    >>> series_ceiling_ratio({})
    1.0
    >>> round(series_ceiling_ratio({"saturation_current": 525.0,
    ...     "saturated_flux_constant": 12.12}), 3)     # more saturated, same rating
    1.116
    """
    if not fields and envelope == REFERENCE:
        return 1.0
    return _series_top_emf(fields, envelope) / _series_top_emf({}, REFERENCE)


def _dc_series(k: RatingRatios, envelope: EnvelopeParameters, given: dict) -> dict:
    from drives.dc_series import MainAlternatorParameters
    from drives.series_motor import SeriesMotorParameters

    current = k.torque * k.corner
    motor = _scaled(
        SeriesMotorParameters,
        {
            "saturated_flux_constant": 1 / k.corner,
            "saturation_current": current,
            "continuous_current": current,
            "max_current": current * k.short_time,
            "armature_resistance": 1 / current,
            "field_resistance": 1 / current,
            "armature_inductance": 1 / current,
            "field_inductance": 1 / current,
        },
    )
    alternator = _scaled(
        MainAlternatorParameters,
        {"max_motor_current": current * k.short_time, "commutation_resistance": 1 / current},
    )
    derived = {} if k == _UNIT else {**motor, **alternator}
    # the ceiling in proportion to what the circuit as built (derived, then the user's fields)
    # needs at the maximum speed; a ceiling the user gives is kept as given
    own = {**derived, **given}
    own.pop("max_emf", None)
    need = series_ceiling_ratio(own, envelope)
    if need != 1.0 and "max_emf" not in given:
        derived.update(_scaled(MainAlternatorParameters, {"max_emf": need}))
    return derived


_UNIT = RatingRatios(1.0, 1.0, 1.0, 1.0, 1.0)


def derive_options(kind: str, envelope: EnvelopeParameters, given: dict | None = None) -> dict:
    """The parameter overrides {field: value} of circuit ``kind``'s components that fit its
    motors and converters to ``envelope`` (the module's rules); {} for the reference itself.

    ``given`` are the fields a user sets (``drive_params``), applied over these by the caller.
    They matter to one rule: the ``"dc-series"`` alternator ceiling follows the series motor
    as given (``series_ceiling_ratio``), unless ``max_emf`` itself is given.
    """
    given = given or {}
    k = ratios(envelope)
    if kind == "dc-series":
        return _dc_series(k, envelope, given)
    if k == _UNIT:
        return {}
    if kind == "dc":
        return _dc(k)
    if kind == "ac":
        return _induction(k)
    if kind == "ac-bogie":
        return _ac_bogie(k)
    raise KeyError(f"no rating rule for drive {kind!r}; rules: dc, ac, ac-bogie, dc-series")


def check_top_speed(circuit, envelope: EnvelopeParameters, where: str = "") -> None:
    """Refuse a circuit that cannot carry the envelope's notch-8 request at the maximum speed
    (its steady state there, the circuit's own): a ValueError naming the speed, the power and
    the fields that decide it, before any run."""
    import numpy as np

    request, commands, omega = _top_speed_point(circuit.axles, envelope)
    try:
        torque = np.asarray(circuit.torque(circuit.initial_state(commands, omega)), float)
        delivered = f"it delivers {float(torque.min()):.0f} N m"
        short = not np.all(torque >= 0.99 * request)
    except (ValueError, ArithmeticError) as error:
        short, delivered = True, f"it has no steady state there ({error})"
    if short:
        power = request * omega[0] * circuit.axles
        raise ValueError(
            f"{where}drive {getattr(circuit, 'name', '?')!r} cannot carry the rated power at the "
            f"maximum speed: {power / 1e3:.0f} kW at {envelope.max_speed * 3.6:.1f} km/h needs "
            f"{request:.0f} N m per motor, {delivered}; check "
            "max_speed, net_traction_power, gear_ratio and the circuit's voltage "
            "(dc_link_voltage, max_emf)"
        )


__all__ = [
    "RatingRatios",
    "REFERENCE",
    "check_top_speed",
    "derive_options",
    "ratios",
    "series_ceiling_ratio",
]
