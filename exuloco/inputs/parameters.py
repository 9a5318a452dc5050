"""Locomotive parameter sets: the GT46Ace of Liu et al. (Wear 2016) Table 1, sourced and checked.

Every field carries its SI unit and its source in the field metadata
(``LocomotiveParameters.describe()`` lists them). Values the paper does not give are marked
"assumed:" with the reasoning. The paper's own naming of the suspension levels is the reverse
of railway usage: its "primary" springs are the body-bogie connections Zb1-2 and its
"secondary" springs the bogie-wheelset connections Zw1-6; the fields here are named by where
they sit (``body_bogie_*``, ``bogie_wheelset_*``) so that the ambiguity does not propagate.

Example
-------
>>> from exuloco import LocomotiveParameters
>>> p = LocomotiveParameters()
>>> round(p.body_mass)
90432
>>> heavier = p.replace(total_mass=140e3)
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from drives.envelope import EnvelopeParameters
from exuloco._fields import checked_replace, describe_fields, lookup, param, validate_fields

TABLE1 = "paper Table 1"
GRAVITY = 9.81  # m/s^2, standard value used throughout
#: the traction ratings a locomotive carries: ``drives.EnvelopeParameters``' fields (their units,
#: sources and ranges written once there) but the ones its geometry gives
RATING_FIELDS = tuple(
    f.name
    for f in dataclasses.fields(EnvelopeParameters)
    if f.name not in ("axle_count", "wheel_radius", "gear_ratio")
)
_ENVELOPE_FIELDS = {f.name: f for f in dataclasses.fields(EnvelopeParameters)}
#: the train moved to the scenario: a locomotive file that sets these keys is told so
TRAIN_KEYS = {"load_mass": "[scenario] load_mass", "load_force": "[scenario] load_force"}


def rating(name: str, derived: bool = False):
    """A locomotive field that is ``EnvelopeParameters.<name>`` (same unit, source, range);
    ``derived``: its default follows its rule (``DERIVED``) instead."""
    f = _ENVELOPE_FIELDS[name]
    return dataclasses.field(default=None if derived else f.default, metadata=f.metadata)


def box_pitch_inertia(mass: float, length: float, height: float) -> float:
    """Pitch inertia of a uniform box about its centre, m (L^2 + H^2) / 12 [kg m^2]."""
    return mass * (length**2 + height**2) / 12


@dataclass(frozen=True)
class Rule:
    """How a derived field follows other fields: ``formula(params)``, from ``inputs``."""

    inputs: tuple
    formula: object
    text: str


#: the fields computed from their rule unless a value is given (a set, a file or ``replace``):
#: a locomotive with other masses or ratings gets its own, not the GT46C-ACe's
DERIVED = {
    "body_pitch_inertia": Rule(
        ("total_mass", "bogie_mass", "wheelset_mass", "body_length", "body_height"),
        lambda p: box_pitch_inertia(p.body_mass, p.body_length, p.body_height),
        "body mass as a uniform box, m (L^2 + H^2) / 12",
    ),
    "bogie_pitch_inertia": Rule(
        ("bogie_mass", "bogie_length", "bogie_height"),
        lambda p: box_pitch_inertia(p.bogie_mass, p.bogie_length, p.bogie_height),
        "bogie frame as a uniform box, m (L^2 + H^2) / 12",
    ),
    "min_continuous_speed": Rule(
        (
            "net_traction_power",
            "continuous_tractive_effort",
            "alternator_efficiency",
            "rectifier_efficiency",
            "inverter_efficiency",
            "motor_efficiency",
            "gear_efficiency",
        ),
        lambda p: p.net_traction_power * p.transmission_efficiency / p.continuous_tractive_effort,
        "the corner, rail power / continuous effort",
    ),
}


@dataclass(frozen=True)
class LocomotiveParameters:
    """Parameters of the 2-D Co-Co locomotive model (21 mechanical DOF), SI units.

    Every field but ``name`` carries its unit, source and allowed range (``describe()``,
    ``exuloco params --show NAME``, docs/ASSUMPTIONS.md).

    Parameters
    ----------
    name : str
        The set's name (``PARAMETER_SETS``, or a locomotive file's).
    """

    name: str = "gt46ace"

    # masses and inertias
    total_mass: float = param(134e3, "kg", TABLE1 + " (total mass of locomotive 134 t)", 0, 1e6)
    bogie_mass: float = param(12121.0, "kg", TABLE1 + " (mass of each bogie frame)", 0, 1e5)
    wheelset_mass: float = param(
        3221.0,
        "kg",
        "assumed: from paper Table 2, the 137.53 Hz wheelset vertical mode on the "
        "2.4e9 N/m contact plus 5.2e6 N/m axle spring gives (2.4052e9)/(2 pi 137.53)^2 = 3221 kg; "
        "includes the axle-hung share of the motor",
        0,
        2e4,
        plausible=(2800.0, 4200.0),
        evidence="Table 2's 137.53 Hz wheelset mode on 2.4e9 + 5.2e6 N/m gives about 3.2 t"
        " (Liu et al. 2016 Tables 1-2). Physical: a 1.016 m wheelset with gear of about"
        " 2-2.5 t plus about half an axle-hung motor (D77 6165 lb = 2.8 t, trainweb.org"
        " GP9 fact sheet; GE 752 about 3.5 t, railroad.net forum).",
        affects="wheelset vertical mode (137.5 Hz), unsprung dynamic wheel load, body mass (total"
        " minus bogies and wheelsets), rolling inertia",
    )
    body_pitch_inertia: float = param(
        None,
        "kg m^2",
        "assumed: the body mass as a uniform box of body_length x body_height, "
        "m (L^2 + H^2) / 12 (GT46C-ACe: 90 432 kg, 22 m x 1.93 m, 3.675e6); the paper does not "
        "give it",
        0,
        1e9,
        plausible=(1.3e6, 3.8e6),
        evidence="Public 2-D vehicle sets (TTB-2D, studies/modal) scaled by radius"
        " of gyration / bogie spacing give 1.32e6 (Pioneer M) to 3.75e6 (Chinese Star"
        " power car); the uniform box is 3.675e6. A central engine and alternator lower"
        " it.",
        affects="car-body pitch mode (Table 2: 3.71 Hz) and bounce-pitch coupling; dynamic load"
        " transfer between the bogies",
    )
    bogie_pitch_inertia: float = param(
        None,
        "kg m^2",
        "assumed: the bogie frame as a uniform box of bogie_length x "
        "bogie_height, m (L^2 + H^2) / 12 (GT46C-ACe: 12 121 kg, 3.7 m x 0.733 m, 1.437e4); the "
        "paper does not give it",
        0,
        1e7,
        plausible=(7.0e3, 2.8e4),
        evidence="The same public sets scaled by radius of gyration / half wheelbase give 7.1e3"
        " (Manchester coach) to 2.78e4 (Pioneer M motor bogie); the uniform box is"
        " 1.437e4 (studies/modal identified 2.16e4).",
        affects="bogie pitch modes (Table 2: 3.55 / 4.55 Hz), the AC traction oscillation at"
        " bogie pitch, dynamic axle-load transfer within a bogie",
    )
    wheelset_spin_inertia: float = param(
        1.351e3,
        "kg m^2",
        TABLE1 + " (effective moment of inertia of axle and motor at the axle)",
        0,
        1e5,
    )

    # geometry (lengths along x, heights along z above the rail)
    wheel_radius: float = param(0.508, "m", TABLE1 + " (wheel diameter 1.016 m)", 0, 1.0)
    axle_spacing: float = param(1.3, "m", TABLE1 + " (horizontal distance between axles)", 0, 5)
    bogie_spacing: float = param(
        13.7, "m", TABLE1 + " (horizontal distance between bogie mass centres)", 0, 50
    )
    body_length: float = param(22.0, "m", TABLE1 + " (locomotive body length L1)", 0, 60)
    body_height: float = param(1.93, "m", TABLE1 + " (body height without bogie Lch)", 0, 6)
    bogie_length: float = param(3.7, "m", TABLE1 + " (bogie length L2)", 0, 10)
    bogie_height: float = param(0.733, "m", TABLE1 + " (bogie height Lbh)", 0, 3)
    body_bogie_gap: float = param(
        0.3605, "m", TABLE1 + " (vertical distance between body bottom and bogie top)", 0, 2
    )
    bogie_wheel_gap: float = param(
        0.127, "m", TABLE1 + " (vertical distance between bogie bottom and wheel top)", -1, 1
    )
    traction_rod_height: float = param(
        0.35,
        "m",
        "assumed: a low-level traction link, the middle of the 0.20-0.50 m that low "
        "links sit above the rail (the GT46C-ACe's own height is not public; the paper does not "
        "say); until 2026-12 the bogie frame's mass-centre height 1.5095 m, which unloaded the "
        "leading axles 63-67 % at the start",
        0,
        5,
        plausible=(0.2, 1.0),
        evidence="Low traction links sit 0.2-0.5 m above the rail (de.wikipedia Tiefanlenkung,"
        " Taurus); DF4 Co-Co optimum 0.23-0.30 m; Alco Hi-Ad brought the draft to axle"
        " level (0.508 m here); a conventional centre plate about 1 m [R]"
        " (docs/evidence/DEFAULTS_EVIDENCE.md 1). Its closed form at 480 kN: leading"
        " axles unload 15-20 % at 0.35 m, 61-68 % at the bogie frame's mass centre 1.5095 m.",
        affects="bogie pitch moment under traction: the axle-load transfer within each bogie"
        " (leading axle unloading), so which axle slips first, per-axle creep and wear;"
        " bogie pitch modes",
    )
    coupler_height: float = param(
        0.876,
        "m",
        "public data: AAR standard coupler centre-line height 34.5 in above the rail "
        "(the paper does not say where the train load acts)",
        0,
        3,
    )

    # suspension (per connection; the paper's Table 1 names in the sources)
    body_bogie_stiffness: float = param(
        89e6, "N/m", TABLE1 + " ('primary suspension springs (Zb1-2)', one per bogie)", 0, 1e10
    )
    body_bogie_damping: float = param(
        10e3,
        "N s/m",
        TABLE1 + " ('primary suspension vertical damping', assigned to the paper's "
        "primary = body-bogie level)",
        0,
        1e8,
        low_open=False,
    )
    body_bogie_shear_stiffness: float = param(
        0.188e6,
        "N/m",
        TABLE1 + " ('longitudinal and lateral shear stiffness (Xb1-2)', one per bogie)",
        0,
        1e10,
        low_open=False,
    )
    traction_rod_stiffness: float = param(
        5e6, "N/m", TABLE1 + " ('traction rods stiffness', one per bogie)", 0, 1e10, low_open=False
    )
    traction_rod_damping: float = param(
        4.5e4,
        "N s/m",
        "assumed: the rod's rubber bushes, loss factor 0.1 at the bogie's 1.77 Hz "
        "longitudinal mode on the 5e6 N/m rod: c = eta k / omega (the paper gives none)",
        0,
        1e8,
        low_open=False,
        plausible=(9e3, 9e4),
        evidence="natural-rubber bush loss factor 0.02-0.2 (tan delta; Gent, via "
        "docs/evidence/DEFAULTS_EVIDENCE.md) at 1.77 Hz on 5e6 N/m: 9e3-9e4 N s/m; no "
        "locomotive's traction-rod damping is public",
        affects="the damping of the bogies' longitudinal mode on the rods (1.7 Hz): how long "
        "the traction rings after a friction change",
    )
    bogie_wheelset_stiffness: float = param(
        5.2e6,
        "N/m",
        TABLE1 + " ('secondary suspension springs (Zw1-6)', one per wheelset)",
        0,
        1e10,
    )
    bogie_wheelset_damping: float = param(
        2e4,
        "N s/m",
        TABLE1 + " ('secondary suspension vertical damping', assigned to the paper's "
        "secondary = bogie-wheelset level)",
        0,
        1e8,
        low_open=False,
    )

    # wheel-rail contact
    contact_stiffness: float = param(
        2.4e9, "N/m", TABLE1 + " ('wheel contact stiffness', per wheelset)", 0, 1e12
    )
    rail_damping: float = param(
        1e6, "N s/m", TABLE1 + " ('rail damping', per wheelset)", 0, 1e9, low_open=False
    )
    rail_crown_radius: float = param(
        0.3,
        "m",
        "assumed: 300 mm head radius of a 60 kg/m rail (EN 13674-1 60E1); the paper "
        "does not give the rail profile",
        0,
        10,
        plausible=(0.2, 0.4),
        evidence="Typically 0.2-0.3 m, not given by the paper (Table 1); the default is 60E1's"
        " 300 mm head radius; worn heads run flatter (physical).",
        affects="Hertz patch size and shape (a, b, c11): creep-force slope, contact area in the"
        " wear index T gamma/A",
    )
    youngs_modulus: float = param(
        210e9,
        "Pa",
        "assumed: rail and wheel steel",
        0,
        1e13,
        plausible=(200e9, 215e9),
        evidence="Steel about 210 GPa (handbook); E of carbon rail and wheel steels varies by"
        " only a few per cent with grade and temperature (physical).",
        affects="Hertz patch (a, b ~ E^-1/3) and shear modulus G: creep stiffness, contact area,"
        " wear index",
    )
    poisson_ratio: float = param(
        0.28,
        "1",
        "assumed: rail and wheel steel",
        0,
        0.5,
        plausible=(0.25, 0.3),
        evidence="nu 0.25-0.3 for rail and wheel steels (handbook).",
        affects="shear modulus G = E/(2 (1 + nu)) and Kalker's c11: creep stiffness; Hertz patch",
    )

    # drive and traction ratings (``drives.envelope``: the tractive-effort envelope; the motors
    # and circuits are derived from these, ``drives.ratings``)
    net_traction_power: float = rating("net_traction_power")
    alternator_efficiency: float = rating("alternator_efficiency")
    rectifier_efficiency: float = rating("rectifier_efficiency")
    inverter_efficiency: float = rating("inverter_efficiency")
    motor_efficiency: float = rating("motor_efficiency")
    gear_efficiency: float = rating("gear_efficiency")
    starting_tractive_effort: float = rating("starting_tractive_effort")
    continuous_tractive_effort: float = rating("continuous_tractive_effort")
    min_continuous_speed: float = rating("min_continuous_speed", derived=True)
    max_speed: float = rating("max_speed")
    starting_effort_speed: float = rating("starting_effort_speed")
    fade_speed: float = rating("fade_speed")
    notch_power_exponent: float = rating("notch_power_exponent")
    effort_ramp_rate: float = rating("effort_ramp_rate")
    max_motor_speed: float = rating("max_motor_speed")
    short_time_current_ratio: float = rating("short_time_current_ratio")
    short_time_duration: float = rating("short_time_duration")
    gear_ratio: float = param(
        90 / 17,
        "1",
        TABLE1 + " (printed 17/90 = pinion/gear teeth; "
        "motor speed = gear_ratio x axle speed); allowed 2.5-8, the span of "
        "traction gears (62:15 = 4.13 to 85:16 = 5.31 on heavy-haul units, "
        "WAG-9 5.13) with room: a ratio typed upside down (17/90 = 0.19) "
        "would leave the motors at their current limit",
        2.5,
        8.0,
        low_open=False,
        high_open=False,
    )
    creep_threshold: float = param(0.04, "1", TABLE1 + " (creep threshold 4 %)", 0, 1)
    gravity: float = param(GRAVITY, "m/s^2", "standard gravity", 0, 100)
    #: the fields this set took from their rule (``DERIVED``), not given
    derived_fields: frozenset = dataclasses.field(
        default=frozenset(), init=False, compare=False, repr=False
    )

    def __post_init__(self) -> None:
        derived = frozenset(name for name in DERIVED if getattr(self, name) is None)
        object.__setattr__(self, "derived_fields", derived)
        validate_fields(self, skip=derived)  # the rules' inputs first, named as given
        if self.body_mass <= 0:
            raise ValueError(
                f"LocomotiveParameters: total_mass = {self.total_mass} kg leaves no car body mass "
                f"after 2 bogies ({self.bogie_mass} kg) and 6 wheelsets ({self.wheelset_mass} kg); "
                f"total_mass must exceed {2 * self.bogie_mass + 6 * self.wheelset_mass} kg"
            )
        if 2 * self.axle_spacing >= self.bogie_length + 2 * self.wheel_radius:
            raise ValueError(
                f"LocomotiveParameters.axle_spacing = {self.axle_spacing} m does not "
                f"fit three axles on a bogie_length of {self.bogie_length} m"
            )
        if self.bogie_spacing + self.bogie_length > self.body_length:
            raise ValueError(
                f"LocomotiveParameters.bogie_spacing = {self.bogie_spacing} m puts the "
                f"bogies outside the body_length of {self.body_length} m"
            )
        for name in DERIVED:  # in order: a rule may read a field derived before it
            if name in derived:
                object.__setattr__(self, name, float(DERIVED[name].formula(self)))
        validate_fields(self)
        try:
            self.envelope()  # the ratings must agree with each other and with the gear
        except ValueError as err:
            raise ValueError(
                str(err).replace("EnvelopeParameters.", "LocomotiveParameters.")
            ) from None

    # --- derived quantities -------------------------------------------------------------
    @property
    def body_mass(self) -> float:
        """Car body mass: total minus two bogie frames and six wheelsets [kg]."""
        return self.total_mass - 2 * self.bogie_mass - 6 * self.wheelset_mass

    @property
    def wheel_centre_height(self) -> float:
        """Height of the axle centres above the rail [m]."""
        return self.wheel_radius

    @property
    def bogie_cg_height(self) -> float:
        """Bogie frame mass centre above the rail: wheel top + gap + half frame height [m]."""
        return 2 * self.wheel_radius + self.bogie_wheel_gap + self.bogie_height / 2

    @property
    def bogie_top_height(self) -> float:
        """Top of the bogie frame above the rail: wheel diameter + gap + bogie height [m]."""
        return 2 * self.wheel_radius + self.bogie_wheel_gap + self.bogie_height

    @property
    def body_bottom_height(self) -> float:
        """Bottom of the car body above the rail: bogie top + body-bogie gap [m]."""
        return self.bogie_top_height + self.body_bogie_gap

    @property
    def body_cg_height(self) -> float:
        """Car body mass centre above the rail: body bottom + half body height [m]."""
        return self.body_bottom_height + self.body_height / 2

    @property
    def bogie_positions(self) -> tuple[float, float]:
        """Bogie centres along x relative to the body centre, leading (front, +x) first [m]."""
        return (self.bogie_spacing / 2, -self.bogie_spacing / 2)

    @property
    def axle_offsets(self) -> tuple[float, float, float]:
        """Axle positions along x relative to their bogie centre, leading first [m]."""
        return (self.axle_spacing, 0.0, -self.axle_spacing)

    @property
    def axle_positions(self) -> tuple[float, ...]:
        """The six axles along x relative to the body centre, axle 1 (leading) first [m]."""
        return tuple(xb + xa for xb in self.bogie_positions for xa in self.axle_offsets)

    @property
    def static_axle_load(self) -> float:
        """Static vertical rail load per axle (both wheels) at rest [N]."""
        return self.total_mass * self.gravity / 6

    @property
    def static_wheel_load(self) -> float:
        """Static vertical load per wheel at rest, Q [N] (about 110 kN for the GT46Ace)."""
        return self.static_axle_load / 2

    @property
    def transmission_efficiency(self) -> float:
        """Net traction power to the rail: the product of the five stage efficiencies [1]."""
        return (
            self.alternator_efficiency
            * self.rectifier_efficiency
            * self.inverter_efficiency
            * self.motor_efficiency
            * self.gear_efficiency
        )

    @property
    def rail_power(self) -> float:
        """Power at the rail at notch 8, net_traction_power x transmission_efficiency [W]."""
        return self.net_traction_power * self.transmission_efficiency

    def envelope(self) -> EnvelopeParameters:
        """The tractive-effort envelope of these ratings on these wheels and gear
        (``drives.envelope``)."""
        return EnvelopeParameters(
            wheel_radius=self.wheel_radius,
            gear_ratio=self.gear_ratio,
            **{name: getattr(self, name) for name in RATING_FIELDS},
        )

    def origin(self, name: str) -> str:
        """How field ``name`` got its value: "derived: <rule> (from <inputs>)" for a field
        taken from its rule, else "given" (the class default, a set, a file or ``replace``).

        Parameters
        ----------
        name : str
            A field's name.
        """
        if name in self.derived_fields:
            rule = DERIVED[name]
            return f"derived: {rule.text} (from {', '.join(rule.inputs)})"
        return "given"

    @property
    def adhesive_weight(self) -> float:
        """Total weight on the driven axles (all six are driven) [N]."""
        return self.total_mass * self.gravity

    # --- variation and provenance -------------------------------------------------------
    def replace(self, **changes) -> LocomotiveParameters:
        """A validated copy with some fields changed; unknown names raise TypeError. A derived
        field that is not set follows its rule again (``DERIVED``).

        Parameters
        ----------
        **changes
            New values by field name.
        """
        for key in TRAIN_KEYS:
            if key in changes:
                raise TypeError(
                    f"LocomotiveParameters has no field {key!r}: the train belongs "
                    f"to the scenario now (Scenario.{key}, scenario file "
                    f"{TRAIN_KEYS[key]})"
                )
        rederive = {name: None for name in self.derived_fields if name not in changes}
        return checked_replace(self, **changes, **rederive)

    def describe(self) -> list[dict]:
        """Rows of name, value, unit, source and origin for every parameter: a named set's own
        sources (``SET_SOURCES``) replace the defaults' for the fields it changed; ``origin``
        says whether the value is given, derived (and from what) or assumed."""
        from exuloco.inputs.assumptions import kind_of

        rows = describe_fields(self)
        own = SET_SOURCES.get(self.name, {})
        known = PARAMETER_SETS.get(self.name)
        for row in rows:
            if (
                row["name"] in own
                and known is not None
                and row["value"] == getattr(known, row["name"])
            ):
                row["source"] = own[row["name"]]
            origin = self.origin(row["name"])
            if origin == "given" and kind_of(row["source"]) in ("assumed", "illustrative"):
                origin = "assumed"
            row["origin"] = origin
        return rows

    def to_dict(self) -> dict:
        """The constructor's fields and their values, by name."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}

    def fingerprint(self) -> str:
        """12 hex digits of the SHA-256 of every value (not the name): two runs with the same
        fingerprint ran the same locomotive, whatever its file or set was called.

        Examples
        --------
        >>> a = LocomotiveParameters()
        >>> a.fingerprint() == a.replace(name="copy").fingerprint() != a.replace(
        ...     total_mass=135e3).fingerprint()
        True
        """
        import hashlib
        import json

        values = {k: v for k, v in self.to_dict().items() if k != "name"}
        text = json.dumps(values, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()[:12]


#: name of the set identified from the paper's Table 2 (studies/modal)
TABLE2_SET = "gt46ace-table2"
TABLE2_SOURCE = (
    "identified: least squares to paper Table 2 at 45 km/h, notch 8 (2780 kW at the "
    "rail), dry, studies/modal"
)
#: output of ``studies.modal.identify_table2_parameters()`` (running point 45 km/h,
#: notch 8, dry: the envelope's 2780 kW at the rail, 18.83 kN m per axle at the wheel);
#: tests/studies/test_modal_validation.py checks that it still is. Refitted when the envelope
#: went from 3207 kW (the net traction power) to 2780 kW at the rail: it was wheelset_mass
#: 3237.929, body_pitch_inertia 1.315095e6 (the same lower bound), bogie_pitch_inertia
#: 2.246356e4, traction_rod_height 1.440258; and refitted when the traction rod got its bushes'
#: damping (2026-12): it was 3236.872, 1.315095e6, 2.156738e4, 1.371849. The fit puts the rod at
#: 1.36 m, the paper's own model's (its Table 2 modes), far above the 0.2-0.5 m of the low-level
#: links heavy-haul bogies use: the default follows the public evidence, not the fit.
TABLE2_VALUES = {
    "wheelset_mass": 3236.348,
    "body_pitch_inertia": 1.315095e6,
    "bogie_pitch_inertia": 2.152681e4,
    "traction_rod_height": 1.364214,
}

#: the set with the traction rod at the bogie frame's mass centre, the default until 2026-12:
#: it unloads the leading axle of each bogie 63-67 % at the start and 30-33 % at 45 km/h, so
#: they slip on Polach's wet rail; kept to reproduce the earlier reports and for the tests that
#: need a slip to control
HIGH_ROD_SET = "gt46ace-high-rod"
HIGH_ROD_SOURCE = (
    "assumed (until 2026-12): the bogie frame's mass-centre height, wheel top "
    "1.016 + gap 0.127 + half bogie height 0.3665; outside the public 0.2-1 m"
)

PARAMETER_SETS: dict[str, LocomotiveParameters] = {
    "gt46ace": LocomotiveParameters(),
    TABLE2_SET: LocomotiveParameters(name=TABLE2_SET, **TABLE2_VALUES),
    HIGH_ROD_SET: LocomotiveParameters(name=HIGH_ROD_SET, traction_rod_height=1.5095),
}
#: per-set sources of the fields that differ from the class default's source
SET_SOURCES: dict[str, dict[str, str]] = {
    TABLE2_SET: {name: TABLE2_SOURCE for name in TABLE2_VALUES},
    HIGH_ROD_SET: {"traction_rod_height": HIGH_ROD_SOURCE},
}


def parameter_set(name: str) -> LocomotiveParameters:
    """A named parameter set, or a locomotive file (a name ending in ``.toml``,
    ``load_parameters``); an unknown name lists the known ones.

    Parameters
    ----------
    name : str
        A key of ``PARAMETER_SETS`` ("gt46ace", "ac4400cw", ...) or a locomotive file.
    """
    if str(name).endswith(".toml"):
        return load_parameters(name)
    return lookup(PARAMETER_SETS, name, "parameter set", "known sets")


# --- locomotive files -------------------------------------------------------------------------
def load_parameters(path, _chain: tuple = ()) -> LocomotiveParameters:
    """A parameter set from a TOML file (read with the standard library's ``tomllib``)::

        [locomotive]
        name = "gt46ace-heavy"      # the set's name (default: the file's stem)
        base = "gt46ace"            # the set it starts from (default "gt46ace"), or another
                                    # locomotive file (a path ending .toml, relative to this one)
        total_mass = 140e3          # any LocomotiveParameters field, SI units

        [sources]                   # optional: where each changed value comes from
        total_mass = "weighbridge ticket, 2026"

    Every value is validated with the field's own range; an error names the file, the key and
    the allowed range, before anything runs. The set becomes known by its name in this
    process (``parameter_set``), its sources beside it (``describe``).

    Parameters
    ----------
    path : str or os.PathLike
        The locomotive file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "heavy.toml"
    >>> _ = f.write_text('[locomotive]\\ntotal_mass = 140e3\\n')
    >>> load_parameters(f).total_mass, load_parameters(f).name
    (140000.0, 'heavy')
    """
    import tomllib
    from pathlib import Path

    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"locomotive file {path}: not found") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"locomotive file {path}: not valid TOML: {err}") from None
    unknown = sorted(set(data) - {"locomotive", "sources"})
    if unknown or "locomotive" not in data:
        raise ValueError(
            f"locomotive file {path}: needs a [locomotive] table (and optionally "
            f"[sources]); found {sorted(data)}"
        )
    table = dict(data["locomotive"])
    for key in TRAIN_KEYS:
        if key in table:
            raise ValueError(
                f"locomotive file {path}: [locomotive].{key} belongs to the scenario "
                f"now: move it to the scenario file's {TRAIN_KEYS[key]}"
            )
    name = table.pop("name", path.stem)
    base = table.pop("base", "gt46ace")
    fields = {f.name for f in dataclasses.fields(LocomotiveParameters) if f.init} - {"name"}
    for key in table:
        if key not in fields:
            raise ValueError(
                f"locomotive file {path}: unknown key [locomotive].{key}; valid: "
                + ", ".join(sorted(fields))
            )
    sources = dict(data.get("sources", {}))
    for key in sources:
        if key not in table:
            raise ValueError(
                f"locomotive file {path}: [sources].{key} has no value in [locomotive]"
            )
    if str(base).endswith(".toml"):
        base_path = (path.parent / base).resolve()
        if base_path in _chain + (path.resolve(),):
            raise ValueError(f"locomotive file {path}: base = {base!r} makes a cycle of files")
        base_set = load_parameters(base_path, _chain + (path.resolve(),))
        base = base_set.name
    try:
        params = lookup(PARAMETER_SETS, base, "parameter set", "known sets").replace(
            name=str(name), **table
        )
    except (KeyError, ValueError, TypeError) as err:
        raise ValueError(f"locomotive file {path}: {str(err).strip(chr(39))}") from None
    PARAMETER_SETS[params.name] = params
    SET_SOURCES[params.name] = {
        **SET_SOURCES.get(base, {}),
        **{k: f"file {path.name}: {v}" for k, v in sources.items()},
        **{k: f"file {path.name}" for k in table if k not in sources},
    }
    return params


def save_parameters(params: LocomotiveParameters, path, base: str = "gt46ace") -> None:
    """Write ``params`` as a locomotive file: the fields that differ from ``base`` (derived
    ones left to their rules), with their sources (the inverse of ``load_parameters``; written
    by ``tomli_w``, atomically).

    Parameters
    ----------
    params : LocomotiveParameters
        The parameter set to write.
    path : str or os.PathLike
        The locomotive file.
    base : str
        The set (or file) the written one starts from; only the fields that differ from it
        are written.
    """
    import tomli_w

    from exuloco.io import write_text

    ref = parameter_set(base)
    own = {r["name"]: r["source"] for r in params.describe()}
    changed = [
        f.name
        for f in dataclasses.fields(params)
        if f.init
        and f.name != "name"
        and f.name not in params.derived_fields
        and getattr(params, f.name) != getattr(ref, f.name)
    ]
    doc = {
        "locomotive": {
            "name": params.name,
            "base": base,
            **{k: getattr(params, k) for k in changed},
        },
        "sources": {k: own[k] for k in changed},
    }
    write_text(path, tomli_w.dumps(doc))


#: the locomotive files shipped with the package (``exuloco/inputs/locomotives``), known by their names:
#: "ac4400cw", the GE AC4400CW from public data (docs/evidence/AC4400CW_EVIDENCE.md)
LIBRARY = __import__("pathlib").Path(__file__).parent / "locomotives"
SECOND_SET = "ac4400cw"
for _file in sorted(LIBRARY.glob("*.toml")):
    load_parameters(_file)
