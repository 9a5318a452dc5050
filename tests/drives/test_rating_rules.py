"""Motors and circuits derived from a locomotive's ratings (``drives.ratings``): the reference is
left alone, a scaled machine carries its own locomotive's duty points (checked by each
machine's own physics: the equivalent circuit, k_phi I, Froehlich's curve, the circuits'
steady states), and contradictory ratings are refused naming the field and the range."""

import math

import numpy as np
import pytest

from drives import EnvelopeParameters, InductionMotorParameters, rated_point, tractive_effort
from drives.circuits import COMPONENTS, make_circuit, split_parameters
from drives.dc_motor import DCMotorParameters
from drives.ratings import check_top_speed, derive_options, ratios
from drives.series_motor import (
    SeriesMotorParameters,
    current_for_torque,
    fitted_flux_constant,
)

KINDS = ("dc", "ac", "ac-bogie", "dc-series")
# a heavier, slower-geared unit (the AC4400CW's published ratings, 4400 hp, 180 000 / 145 000
# lbf, 74 mph, 42 in wheels, 83:20): every ratio away from 1
HEAVY = EnvelopeParameters(
    net_traction_power=3281e3,
    starting_tractive_effort=800.7e3,
    continuous_tractive_effort=645e3,
    max_speed=33.08,
    wheel_radius=0.5334,
    gear_ratio=4.15,
    min_continuous_speed=4.426,
)


def continuous_torque(e):
    return e.continuous_tractive_effort / 6 * e.wheel_radius / e.gear_ratio / e.gear_efficiency


def starting_torque(e):
    return e.starting_tractive_effort / 6 * e.wheel_radius / e.gear_ratio / e.gear_efficiency


@pytest.mark.parametrize("kind", KINDS)
def test_the_reference_locomotive_keeps_the_classes_defaults(kind):
    assert derive_options(kind, EnvelopeParameters()) == {}
    k = ratios(EnvelopeParameters())
    assert (k.torque, k.starting, k.corner, k.top) == (1.0, 1.0, 1.0, 1.0)


def test_the_ratios_are_the_duty_points_by_hand():
    k = ratios(HEAVY)
    ref = EnvelopeParameters()
    assert k.torque == pytest.approx((645e3 * 0.5334 / 4.15) / (520e3 * 0.508 / (90 / 17)))
    corner = lambda e: e.rail_power / e.continuous_tractive_effort / e.wheel_radius * e.gear_ratio
    assert k.corner == pytest.approx(corner(HEAVY) / corner(ref))
    assert k.top == pytest.approx((33.08 / 0.5334 * 4.15) / (115 / 3.6 / 0.508 * 90 / 17))


def test_a_scaled_induction_motor_is_rated_at_its_own_corner_with_the_same_slip():
    parts = split_parameters(derive_options("ac", HEAVY), COMPONENTS["ac"], "ac")
    motor = parts["motor"]
    r, r0 = rated_point(motor), rated_point(InductionMotorParameters())
    assert r.torque == pytest.approx(continuous_torque(HEAVY), rel=2e-3)
    assert r.speed == pytest.approx(HEAVY.corner_motor_speed, rel=2e-3)
    assert r.slip == pytest.approx(r0.slip, rel=1e-6)  # the per-unit design kept
    assert r.efficiency == pytest.approx(r0.efficiency, rel=1e-6)
    assert r.rotor_flux == pytest.approx(r0.rotor_flux, rel=1e-6)  # volts per hertz kept
    assert r.current / r0.current == pytest.approx(ratios(HEAVY).torque, rel=1e-6)
    # the current limit carries the starting torque as the reference's does
    assert parts["foc"].max_current / 750.0 == pytest.approx(ratios(HEAVY).starting)


def test_a_scaled_fixed_field_motor_carries_its_ratings_within_its_converter():
    m = split_parameters(derive_options("dc", HEAVY), COMPONENTS["dc"], "dc")["motor"]
    # the reference rounds its rated current up (1655 A: 8490 N m for 8486), the scaled one too
    rounding = DCMotorParameters().rated_torque / continuous_torque(EnvelopeParameters())
    assert m.rated_torque == pytest.approx(continuous_torque(HEAVY) * rounding, rel=1e-9)
    assert m.flux_constant * m.max_current >= starting_torque(HEAVY)
    top_emf = m.flux_constant * HEAVY.top_motor_speed
    ref = DCMotorParameters()
    assert top_emf == pytest.approx(ref.flux_constant * EnvelopeParameters().top_motor_speed)
    assert m.time_constant == pytest.approx(ref.time_constant)
    assert m.rated_speed == pytest.approx(HEAVY.corner_motor_speed, rel=1e-3)


def test_a_scaled_series_motor_carries_its_continuous_torque_at_its_continuous_current():
    m = split_parameters(derive_options("dc-series", HEAVY), COMPONENTS["dc-series"], "dc-series")[
        "motor"
    ]
    assert m.flux_constant_at(m.continuous_current) * m.continuous_current == pytest.approx(
        continuous_torque(HEAVY), rel=1e-9
    )
    assert m.max_current == pytest.approx(m.continuous_current * 1300 / 1050)
    # the rated bus voltage at the corner stays the reference's (1/k_W flux for k_T k_W current)
    ref = SeriesMotorParameters()
    v = m.flux_constant_at(m.continuous_current) * HEAVY.corner_motor_speed
    v0 = ref.flux_constant_at(ref.continuous_current) * EnvelopeParameters().corner_motor_speed
    assert v == pytest.approx(v0, rel=1e-3)
    assert float(current_for_torque(m, starting_torque(HEAVY))) < 1.2 * m.max_current


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("speed_kmh", [30.0, 60.0, 118.0])
def test_every_derived_circuit_delivers_the_envelope_of_its_locomotive(kind, speed_kmh):
    circuit = make_circuit(kind, options=derive_options(kind, HEAVY))
    speed = speed_kmh / 3.6
    request = tractive_effort(speed, 8, HEAVY) / 6 * HEAVY.wheel_radius / HEAVY.gear_ratio
    omega = np.full(6, speed / HEAVY.wheel_radius * HEAVY.gear_ratio)
    torque = circuit.torque(circuit.initial_state(np.full(6, request), omega))
    assert np.allclose(torque, request, rtol=1e-3)
    power = float(np.sum(torque * omega))  # at the motor shafts, lossless gear
    assert power == pytest.approx(
        min(HEAVY.rail_power, tractive_effort(speed, 8, HEAVY) * speed), rel=1e-3
    )


@pytest.mark.parametrize("kind", KINDS)
def test_the_reference_circuits_carry_the_rated_power_at_the_maximum_speed(kind):
    check_top_speed(make_circuit(kind), EnvelopeParameters())


def test_a_link_too_low_for_the_top_speed_is_refused():
    with pytest.raises(
        ValueError,
        match=r"cannot carry the rated power at the maximum speed.*"
        r"dc_link_voltage",
    ):
        check_top_speed(
            make_circuit("ac", options={"dc_link_voltage": 1200.0}), EnvelopeParameters()
        )


def _top_speed_emf(kind_options: dict, envelope=None) -> tuple[float, float]:
    """(the alternator EMF the dc-series circuit's own steady state needs at the maximum
    speed, its max_emf) with ``kind_options`` over the reference circuit."""
    e = envelope or EnvelopeParameters()
    circuit = make_circuit("dc-series", options={**kind_options, "max_emf": 5e4})
    speed = 0.999 * e.max_speed
    request = tractive_effort(speed, 8, e) / 6 * e.wheel_radius / e.gear_ratio
    omega = np.full(6, speed / e.wheel_radius * e.gear_ratio)
    emf = float(circuit.initial_state(np.full(6, request), omega)[-1])
    options = {**kind_options, **derive_options("dc-series", e, kind_options)}
    return emf, make_circuit("dc-series", options=options).alternator.max_emf


# a more saturated motor of the same rating (knee at half the continuous current), and a
# hotter, more resistive one: each needs more voltage at the top speed than the default
MOTORS = {
    "knee 525 A": {
        "saturation_current": 525.0,
        "saturated_flux_constant": fitted_flux_constant(525.0),
    },
    "R 0.04 ohm": {"armature_resistance": 0.027, "field_resistance": 0.013},
}


@pytest.mark.parametrize("motor", MOTORS.values(), ids=MOTORS)
def test_the_alternator_ceiling_keeps_its_margin_over_an_overridden_motor(motor):
    """The ceiling follows the motor a user sets: its margin over the top-speed need, measured
    by the circuit's own steady state (which includes the commutation drop the rule leaves
    out), is the default motor's, and the circuit carries the rated power there."""
    need, ceiling = _top_speed_emf(motor)
    need_0, ceiling_0 = _top_speed_emf({})
    assert need > need_0
    assert ceiling / need == pytest.approx(ceiling_0 / need_0, rel=0.01)
    options = {**motor, **derive_options("dc-series", EnvelopeParameters(), motor)}
    check_top_speed(make_circuit("dc-series", options=options), EnvelopeParameters())


def test_a_ceiling_set_by_hand_is_kept_and_refused_when_too_low():
    motor = {**MOTORS["knee 525 A"], "max_emf": 1400.0}
    assert derive_options("dc-series", EnvelopeParameters(), motor) == {}
    with pytest.raises(ValueError, match=r"no steady state there.*EMF of \d+ V.*max_emf = 1400"):
        check_top_speed(make_circuit("dc-series", options=motor), EnvelopeParameters())


def test_the_knee_rule_keeps_the_rating():
    """Froehlich's K_s fitted to the knee gives the same torque at the continuous current."""
    for knee in (400.0, 525.0, 1050.0, 1150.0):
        m = SeriesMotorParameters(
            saturation_current=knee, saturated_flux_constant=fitted_flux_constant(knee)
        )
        assert m.flux_constant_at(m.continuous_current) * m.continuous_current == pytest.approx(
            SeriesMotorParameters().continuous_torque, rel=1e-12
        )


@pytest.mark.parametrize(
    "changes, match",
    [
        (
            dict(continuous_tractive_effort=700e3),
            r"continuous_tractive_effort = 700000 N is outside "
            r"the allowed range \(0, starting_tractive_effort",
        ),
        (
            dict(net_traction_power=20e6),
            r"net_traction_power = 2e\+07 W cannot be reached below "
            r"the maximum speed",
        ),
        (
            dict(min_continuous_speed=13.7 * 0.44704),
            r"min_continuous_speed = .* outside the allowed "
            r"range \(0, 4.63\]: the continuous effort there needs 3950 kW",
        ),
        (
            dict(gear_ratio=7.0),
            r"gear_ratio = 7 is outside the allowed range \(0, 5.496\]: the motors "
            r"would turn at 4203 rpm",
        ),
        (
            dict(motor_efficiency=1.02),
            r"motor_efficiency = 1.02 \(a fraction: 1.02 = 102 %\) is outside the allowed range",
        ),
    ],
)
def test_contradictory_ratings_are_refused_naming_the_field_and_the_range(changes, match):
    base = dict(wheel_radius=0.508, gear_ratio=90 / 17)
    if "min_continuous_speed" in changes:  # the AC4400CW's Wikipedia 13.7 mph: 5297 rail hp
        base = dict(
            net_traction_power=3281e3,
            starting_tractive_effort=800.7e3,
            continuous_tractive_effort=645e3,
            max_speed=33.08,
            wheel_radius=0.5334,
            gear_ratio=4.15,
        )
    with pytest.raises(ValueError, match=match):
        EnvelopeParameters(**{**base, **changes})
    assert math.isfinite(EnvelopeParameters(**base).rail_power)
