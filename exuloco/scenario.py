"""Scenarios: initial speed, duration, notch, train load and the friction schedule, as plain data.

A friction schedule says which friction condition each wheelset sees:
- ``TimeSchedule``: all wheels change at once at given times (the paper's experiments);
- ``TrackSchedule``: rail patches between track positions; each wheelset meets a patch when
  it gets there (axles are 1.3 m and 13.7 m apart, so the change sweeps along the train).

Both answer ``conditions(t, positions)`` with one condition name per wheelset, the friction
provider the locomotive model calls once per step. Everything is validated when made, before
any simulation: unordered or overlapping changes, unknown conditions and non-positive
durations raise ``ValueError`` naming the field.

Example
-------
>>> from exuloco.scenario import scenario
>>> s = scenario("dry-wet-dry")
>>> s.friction.conditions(15.0, [0.0] * 6)
('wet', 'wet', 'wet', 'wet', 'wet', 'wet')
>>> [p.name for p in s.phases]
['dry steady', 'wet transient', 'wet steady', 'dry recovery']
"""
from __future__ import annotations

import bisect
import dataclasses
import difflib
import math
from dataclasses import dataclass, field

from contact import CONDITIONS, blend
from drives.envelope import tractive_effort
from exuloco._fields import lookup

KMH = 1 / 3.6  # m/s per km/h


def _check_condition(where: str, name: str) -> None:
    if name not in CONDITIONS:
        close = difflib.get_close_matches(str(name), CONDITIONS, n=2)
        raise ValueError(f"{where}: unknown friction condition {name!r}; known: "
                         f"{', '.join(CONDITIONS)}" + (f" (did you mean {', '.join(close)}?)"
                                                       if close else ""))


def _check_finite(where: str, value, positive=False) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ValueError(f"{where} must be > 0, got {value!r}")


@dataclass(frozen=True)
class FrictionChange:
    """From ``time`` [s] on, every wheel sees ``condition``."""
    time: float
    condition: str


@dataclass(frozen=True)
class TimeSchedule:
    """Friction by time, the same for all wheels: ``initial`` until the first change."""
    initial: str = "dry"
    changes: tuple[FrictionChange, ...] = ()
    kind: str = field(default="time", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "changes", tuple(
            c if isinstance(c, FrictionChange) else FrictionChange(**c) for c in self.changes))
        _check_condition("TimeSchedule.initial", self.initial)
        previous = -math.inf
        for i, change in enumerate(self.changes):
            _check_finite(f"TimeSchedule.changes[{i}].time", change.time)
            _check_condition(f"TimeSchedule.changes[{i}].condition", change.condition)
            if change.time < 0:
                raise ValueError(f"TimeSchedule.changes[{i}].time = {change.time} s must be >= 0")
            if change.time <= previous:
                raise ValueError(f"TimeSchedule.changes[{i}].time = {change.time} s is not after "
                                 f"the previous change at {previous} s: changes must be in "
                                 "strictly increasing time order")
            previous = change.time
        object.__setattr__(self, "_times", [c.time for c in self.changes])

    def condition_at(self, t: float) -> str:
        i = bisect.bisect_right(self._times, t)
        return self.initial if i == 0 else self.changes[i - 1].condition

    def conditions(self, t: float, positions) -> tuple[str, ...]:
        name = self.condition_at(t)
        return tuple(name for _ in positions)

    def last_event(self) -> float:
        return self._times[-1] if self._times else 0.0


@dataclass(frozen=True)
class RailPatch:
    """Rail between track positions ``start`` and ``end`` [m] has ``condition``.

    ``transition`` [m] (default 0: an instant change): the rail changes over that length at
    each edge, from the surrounding condition at ``start`` to the patch's at
    ``start + transition``, and back from ``end`` to ``end + transition``
    (``contact.blend``: the Polach parameters interpolated), so a wheel meets wet or drying
    rail gradually; the contact patch's transit (2 a, about 16 mm) is the shortest physical one.
    """
    start: float
    end: float
    condition: str
    transition: float = 0.0


@dataclass(frozen=True)
class TrackSchedule:
    """Friction by track position: ``initial`` everywhere except on the patches.

    Track position is measured along the track in the direction of travel; the leading axle
    (axle 1) stands at 0 m at t = 0.
    """
    initial: str = "dry"
    patches: tuple[RailPatch, ...] = ()
    kind: str = field(default="track", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "patches", tuple(
            p if isinstance(p, RailPatch) else RailPatch(**p) for p in self.patches))
        _check_condition("TrackSchedule.initial", self.initial)
        previous_end = -math.inf
        for i, patch in enumerate(self.patches):
            _check_finite(f"TrackSchedule.patches[{i}].start", patch.start)
            _check_finite(f"TrackSchedule.patches[{i}].end", patch.end)
            _check_condition(f"TrackSchedule.patches[{i}].condition", patch.condition)
            _check_finite(f"TrackSchedule.patches[{i}].transition", patch.transition)
            if not 0 <= patch.transition <= patch.end - patch.start:
                raise ValueError(f"TrackSchedule.patches[{i}].transition = {patch.transition} m "
                                 "is outside the allowed range [0, end - start]")
            if patch.end <= patch.start:
                raise ValueError(f"TrackSchedule.patches[{i}]: end = {patch.end} m must be > "
                                 f"start = {patch.start} m")
            if patch.start < previous_end:
                raise ValueError(f"TrackSchedule.patches[{i}] starts at {patch.start} m, before the "
                                 f"previous patch ends at {previous_end} m: patches must be "
                                 "ordered and must not overlap")
            previous_end = patch.end
        object.__setattr__(self, "_starts", [p.start for p in self.patches])

    def condition_at_position(self, x: float):
        """The condition name at track position ``x`` [m], or a ``contact.blend`` inside a
        patch's transition."""
        i = bisect.bisect_right(self._starts, x) - 1
        if i < 0:
            return self.initial
        patch = self.patches[i]
        length = patch.transition
        if x < patch.end:
            if length > 0 and x < patch.start + length:
                return blend(self.initial, patch.condition, (x - patch.start) / length)
            return patch.condition
        if length > 0 and x < patch.end + length:
            nxt = self.patches[i + 1].start if i + 1 < len(self.patches) else math.inf
            if x < nxt:
                return blend(patch.condition, self.initial, (x - patch.end) / length)
        return self.initial

    def conditions(self, t: float, positions) -> tuple[str, ...]:
        return tuple(self.condition_at_position(x) for x in positions)


@dataclass(frozen=True)
class Phase:
    """A statistics window [t_start, t_end) [s] with a name (the paper's Table 4 rows)."""
    name: str
    t_start: float
    t_end: float


@dataclass(frozen=True)
class Scenario:
    """One experiment. SI units: initial_speed [m/s], duration [s], forces [N], masses [kg].

    ``load_force`` / ``load_mass`` of None take the parameter set's values.
    ``settling_time`` [s] is excluded from every statistic (the paper's first ~5 s).
    """
    name: str
    initial_speed: float = 45 * KMH
    duration: float = 50.0
    notch: int = 8
    friction: TimeSchedule | TrackSchedule = TimeSchedule()
    load_force: float | None = None
    load_mass: float | None = None
    settling_time: float = 5.0
    phases: tuple[Phase, ...] = ()

    def __post_init__(self) -> None:
        _check_finite("Scenario.initial_speed", self.initial_speed, positive=True)
        _check_finite("Scenario.duration", self.duration, positive=True)
        if isinstance(self.notch, bool) or not isinstance(self.notch, int) or not 0 <= self.notch <= 8:
            raise ValueError(f"Scenario.notch = {self.notch!r} must be an integer in [0, 8]")
        for name in ("load_force", "load_mass"):
            value = getattr(self, name)
            if value is not None:
                _check_finite(f"Scenario.{name}", value)
                if value < 0:
                    raise ValueError(f"Scenario.{name} = {value} must be >= 0")
        _check_finite("Scenario.settling_time", self.settling_time)
        if not 0 <= self.settling_time < self.duration:
            raise ValueError(f"Scenario.settling_time = {self.settling_time} s must be in "
                             f"[0, duration = {self.duration} s)")
        if isinstance(self.friction, dict):
            object.__setattr__(self, "friction", schedule_from_dict(self.friction))
        if not isinstance(self.friction, (TimeSchedule, TrackSchedule)):
            raise ValueError(f"Scenario.friction must be a TimeSchedule or TrackSchedule, got "
                             f"{type(self.friction).__name__}")
        if isinstance(self.friction, TimeSchedule) and self.friction.last_event() >= self.duration:
            raise ValueError(f"Scenario.friction: a change at {self.friction.last_event()} s lies "
                             f"beyond the duration of {self.duration} s")
        phases = tuple(p if isinstance(p, Phase) else Phase(**p) for p in self.phases)
        object.__setattr__(self, "phases", phases)
        for i, phase in enumerate(phases):
            if not (self.settling_time <= phase.t_start < phase.t_end <= self.duration):
                raise ValueError(
                    f"Scenario.phases[{i}] ({phase.name!r}) = [{phase.t_start}, {phase.t_end}) s "
                    f"must satisfy settling_time ({self.settling_time}) <= t_start < t_end <= "
                    f"duration ({self.duration})")

    def replace(self, **changes) -> "Scenario":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "Scenario":
        data = dict(data)
        data["friction"] = schedule_from_dict(data["friction"])
        data["phases"] = tuple(Phase(**p) for p in data.get("phases", ()))
        return cls(**data)


def schedule_from_dict(data: dict) -> TimeSchedule | TrackSchedule:
    data = dict(data)
    kind = data.pop("kind", "time")
    if kind == "time":
        return TimeSchedule(data.get("initial", "dry"),
                            tuple(FrictionChange(**c) for c in data.get("changes", ())))
    if kind == "track":
        return TrackSchedule(data.get("initial", "dry"),
                             tuple(RailPatch(**p) for p in data.get("patches", ())))
    raise ValueError(f"friction schedule kind must be 'time' or 'track', got {kind!r}")


#: The presets' train resistance [N]: 90 % of the notch-8 tractive effort at 45 km/h, read
#: from the envelope (``drives.envelope``) so it follows the ratings: 200.2 kN. The paper gives
#: 480 kN, "90 % of its maximum traction effort", and says both "constant speed" and
#: "accelerates from 45 to 90 km/h": at 45 km/h the envelope (2780 kW at the rail, the
#: 3207 kW net traction power through the transmission) gives 222.4 kN, so 480 kN would
#: decelerate the 4634 t train by 0.06 m/s^2. Reading the 90 % at the running speed keeps the
#: speed nearly constant (the 10 % surplus, 22 kN, is about +0.25 m/s in 50 s at the full
#: envelope), which is what the paper's statistics assume (see docs/STUDY.md).
PRESET_LOAD_FORCE = 0.9 * tractive_effort(45 * KMH, 8)


def _presets() -> dict[str, Scenario]:
    speed = 45 * KMH
    dry_wet_phases = (Phase("dry steady", 5.0, 10.0), Phase("wet transient", 10.0, 18.0),
                      Phase("wet steady", 30.0, 50.0))
    dry_wet_dry_phases = (Phase("dry steady", 5.0, 10.0), Phase("wet transient", 10.0, 18.0),
                          Phase("wet steady", 18.0, 20.0), Phase("dry recovery", 20.0, 50.0))
    out = {}
    # "wet" = the paper's Table 3 set; "-polach" = Polach 2005's wet set, which (unlike the
    # paper's) drives the leading axles to the 4 % creep limit (docs/CONTACT.md)
    for suffix, wet in (("", "wet"), ("-polach", "polach-wet")):
        common = dict(initial_speed=speed, duration=50.0, notch=8, load_force=PRESET_LOAD_FORCE)
        out["dry-wet" + suffix] = Scenario(
            "dry-wet" + suffix, friction=TimeSchedule("dry", (FrictionChange(10.0, wet),)),
            phases=dry_wet_phases, **common)
        out["dry-wet-dry" + suffix] = Scenario(
            "dry-wet-dry" + suffix, friction=TimeSchedule(
                "dry", (FrictionChange(10.0, wet), FrictionChange(20.0, "dry"))),
            phases=dry_wet_dry_phases, **common)
        # the same along the track: the leading axle reaches the patch at about 10 s
        out["dry-wet-track" + suffix] = Scenario(
            "dry-wet-track" + suffix,
            friction=TrackSchedule("dry", (RailPatch(speed * 10.0, 1e6, wet),)),
            phases=dry_wet_phases, **common)
        out["dry-wet-dry-track" + suffix] = Scenario(
            "dry-wet-dry-track" + suffix,
            friction=TrackSchedule("dry", (RailPatch(speed * 10.0, speed * 20.0, wet),)),
            phases=dry_wet_dry_phases, **common)
    return out


PRESETS: dict[str, Scenario] = _presets()


def scenario(name: str) -> Scenario:
    """A preset scenario by name; an unknown name lists the presets."""
    return lookup(PRESETS, name, "scenario", "presets")
