"""Sweep cases as plain data: override names, grid crossing, validation, stable case ids.

A case is a base scenario and parameter set with some fields overridden, one drive and one
fidelity. ``plan`` turns a grid (dict name -> list of values, crossed in the order given) or
an explicit list of override dicts into ``Case`` objects, each built and validated here, so a
bad name or value raises ``ValueError`` before anything runs. ``Case.spec()`` is the plain,
picklable dict a worker runs from (``exuloco.sweeps.runner.run_case``); it never holds a built model.

Override names (``override_names()`` lists them):

- any ``Scenario`` field (``initial_speed`` [m/s], ``duration`` [s], ``notch``, ``load_force``
  [N], ...). ``duration`` alone cuts the base scenario: phases are clipped to the new end,
  phases and time changes at or after it are dropped;
- any ``LocomotiveParameters`` field (``creep_threshold`` [1], ``gear_ratio``, the traction
  ratings ``net_traction_power`` [W], ...). The name both classes have (``name``) goes to the
  Scenario; ``params.name`` names the other one, ``scenario.X`` is accepted too;
- ``speed_kmh`` -> ``initial_speed``; ``wet_condition``: the friction condition that replaces
  every non-initial condition of the base schedule (time changes or rail patches);
  ``wet_patch_length_m`` (track schedules): every patch ends at its start + this length;
- ``drive`` ("dc" | "ac"), ``fidelity`` ("averaged" | "switching");
- the ``simulate`` options ``step`` [s], ``output_step`` [s], ``max_creep`` [1],
  ``creep_control`` and ``weight_transfer`` (bool).

Example
-------
>>> from exuloco.sweeps.cases import plan
>>> from exuloco.inputs.scenario import scenario
>>> cases = plan(scenario("dry-wet-polach"), {"creep_threshold": [0.03, 0.05],
...                                           "speed_kmh": [40, 60]}, drive=["dc", "ac"])
>>> len(cases), cases[0].overrides, cases[0].drive
(8, {'creep_threshold': 0.03, 'speed_kmh': 40}, 'dc')
>>> round(cases[0].scenario.initial_speed, 4), cases[0].params.creep_threshold
(11.1111, 0.03)
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field

from drives.circuits import CIRCUITS
from exuloco.inputs.parameters import LocomotiveParameters, parameter_set
from exuloco.inputs.scenario import (
    KMH,
    FrictionChange,
    Phase,
    RailPatch,
    Scenario,
    TimeSchedule,
    TrackSchedule,
)
from exuloco.simulation.config import TractionConfig

SCENARIO_FIELDS = tuple(f.name for f in dataclasses.fields(Scenario))
PARAM_FIELDS = tuple(f.name for f in dataclasses.fields(LocomotiveParameters) if f.init)
SHARED_FIELDS = tuple(n for n in SCENARIO_FIELDS if n in PARAM_FIELDS)
CONVENIENCES = ("speed_kmh", "wet_condition", "wet_patch_length_m")
RUN_NAMES = ("drive", "fidelity")
#: simulate() keyword options a case may set: name -> check(value) raising ValueError
OPTION_NAMES = (
    "step",
    "output_step",
    "max_creep",
    "creep_control",
    "controller",
    "weight_transfer",
)
#: prefixes of the drive's and the controller's own parameters (``drive.FIELD``,
#: ``controller.FIELD``: simulate's ``drive_params`` and ``controller_params``)
PREFIXED = {"drive.": "drive_params", "controller.": "controller_params"}
DRIVES = tuple(CIRCUITS)  # every power circuit (drives.circuits)
FIDELITIES = ("averaged", "switching")


def override_names() -> list[str]:
    """Every name a case may override (prefixed forms ``scenario.X`` / ``params.X`` too)."""
    names = list(CONVENIENCES) + list(RUN_NAMES) + list(OPTION_NAMES) + list(SCENARIO_FIELDS)
    names += [n for n in PARAM_FIELDS if n not in SHARED_FIELDS]
    names += [f"params.{n}" for n in SHARED_FIELDS]
    return names + [f"{prefix}FIELD" for prefix in PREFIXED]


def _target(name: str) -> tuple[str, str]:
    """(kind, field) of an override name; kind in scenario | params | convenience | run |
    option. Unknown names raise ValueError listing the allowed ones."""
    if name.startswith("scenario.") and name[9:] in SCENARIO_FIELDS:
        return "scenario", name[9:]
    if name.startswith("params.") and name[7:] in PARAM_FIELDS:
        return "params", name[7:]
    for prefix, option in PREFIXED.items():
        if name.startswith(prefix) and len(name) > len(prefix):
            return option, name[len(prefix) :]
    if name in CONVENIENCES:
        return "convenience", name
    if name in RUN_NAMES:
        return "run", name
    if name in OPTION_NAMES:
        return "option", name
    if name in SCENARIO_FIELDS:
        return "scenario", name
    if name in PARAM_FIELDS:
        return "params", name
    allowed = override_names()
    close = difflib.get_close_matches(str(name), allowed, n=3)
    raise ValueError(
        f"unknown sweep parameter {name!r}"
        + (f" (did you mean {', '.join(close)}?)" if close else "")
        + f"; allowed: {', '.join(allowed)}"
    )


def check_names(names) -> None:
    """Raise ValueError for the first unknown override name (listing the allowed ones)."""
    for name in names:
        _target(name)


def plain(value):
    """A JSON-able Python value (numpy scalars -> int/float/bool, tuples -> lists)."""
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    return value


def expand(cases) -> list[dict]:
    """A grid (dict name -> list of values; a scalar is one value) crossed in the order given,
    or an explicit list of override dicts, as a list of override dicts."""
    if isinstance(cases, dict):
        names = list(cases)
        axes = []
        for name in names:
            values = cases[name]
            if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
                values = [values]
            values = [plain(v) for v in values]
            if not values:
                raise ValueError(f"sweep grid: {name!r} has no values")
            axes.append(values)
        return [dict(zip(names, combo)) for combo in itertools.product(*axes)]
    if isinstance(cases, (list, tuple)):
        out = []
        for i, case in enumerate(cases):
            if not isinstance(case, dict):
                raise ValueError(
                    f"sweep cases[{i}] must be a dict of overrides, got {type(case).__name__}"
                )
            out.append({str(k): plain(v) for k, v in case.items()})
        return out
    raise ValueError(
        f"sweep cases must be a grid dict or a list of override dicts, got {type(cases).__name__}"
    )


def case_id(overrides: dict, drive: str) -> str:
    """Stable 12-hex-digit id of a case's overrides and drive (key order does not matter)."""
    text = json.dumps(
        {"overrides": plain(overrides), "drive": drive}, sort_keys=True, separators=(",", ":")
    )
    return hashlib.sha256(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Case:
    """One validated case: the overrides, and the built scenario and parameters they give."""

    case_id: str
    overrides: dict
    drive: str
    fidelity: str
    scenario: Scenario
    params: LocomotiveParameters
    options: dict = field(default_factory=dict)
    #: "module:function" the worker applies to the Results (``exuloco.sweeps.runner.run_case``)
    measure: str | None = None

    def inputs(self) -> dict:
        """The plain inputs (case.json): everything a worker needs, JSON-able."""
        inputs = {
            "case_id": self.case_id,
            "overrides": self.overrides,
            "drive": self.drive,
            "fidelity": self.fidelity,
            "options": self.options,
            "scenario": self.scenario.to_dict(),
            "params": self.params.to_dict(),
        }
        if self.measure is not None:
            inputs["measure"] = self.measure
        return json.loads(json.dumps(inputs))

    spec = inputs  # the worker's input is the same plain dict

    @property
    def config(self):
        """The case's traction options as a ``TractionConfig`` (its other options, the
        solver's ``step`` and ``output_step``, stay in ``options``)."""
        names = TractionConfig.option_names()
        traction = {k: v for k, v in self.options.items() if k in names}
        return TractionConfig(self.drive, self.fidelity, **traction)


def _check_components(drive: str, fidelity: str, opts: dict) -> None:
    """Build the case's circuit and controller once (before any run): an unknown drive or
    controller field, or a value out of range, raises the component's own error."""
    from drives.adhesion_control import make_controller
    from drives.circuits import make_circuit

    make_circuit(drive, fidelity=fidelity, options=opts.get("drive_params"))
    from drives.slip_gains import split_gains

    make_controller(
        opts.get("controller", "threshold"), split_gains(opts.get("controller_params"))[1]
    )


def _check_option(name: str, value):
    if name in PREFIXED.values():
        if not isinstance(value, dict):
            raise ValueError(f"sweep option {name} must be a mapping, got {value!r}")
        return {k: plain(v) for k, v in value.items()}
    if name == "controller":
        from drives.adhesion_control import CONTROLLERS

        if value not in CONTROLLERS:
            raise ValueError(
                f"sweep option controller = {value!r} must be one of " + ", ".join(CONTROLLERS)
            )
        return value
    if name in ("creep_control", "weight_transfer"):
        if not isinstance(value, bool):
            raise ValueError(f"sweep option {name} must be true or false, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"sweep option {name} must be a finite number, got {value!r}")
    low, high = {"step": (1e-4, 5e-3), "output_step": (1e-4, 1.0), "max_creep": (0.0, 10.0)}[name]
    if not (low < value <= high if name == "max_creep" else low <= value <= high):
        raise ValueError(
            f"sweep option {name} = {value!r} is outside the allowed range "
            f"{'(' if name == 'max_creep' else '['}{low}, {high}]"
        )
    return float(value)


def _replace_wet(schedule, condition: str):
    if isinstance(schedule, TimeSchedule):
        if not any(c.condition != schedule.initial for c in schedule.changes):
            raise ValueError(
                "wet_condition: the base friction schedule has no change away from "
                f"{schedule.initial!r} to replace"
            )
        return TimeSchedule(
            schedule.initial,
            tuple(
                FrictionChange(
                    c.time, condition if c.condition != schedule.initial else c.condition
                )
                for c in schedule.changes
            ),
        )
    if not any(p.condition != schedule.initial for p in schedule.patches):
        raise ValueError("wet_condition: the base track schedule has no patch to replace")
    return TrackSchedule(
        schedule.initial,
        tuple(
            RailPatch(
                p.start,
                p.end,
                condition if p.condition != schedule.initial else p.condition,
                p.transition,
            )
            for p in schedule.patches
        ),
        schedule.changes,
    )


def _patch_length(schedule, length):
    if not isinstance(schedule, TrackSchedule):
        raise ValueError(
            "wet_patch_length_m needs a track schedule (a '-track' preset or a "
            f"TrackSchedule); the base has a {type(schedule).__name__}"
        )
    if isinstance(length, bool) or not isinstance(length, (int, float)) or not length > 0:
        raise ValueError(f"wet_patch_length_m = {length!r} must be a number > 0")
    return TrackSchedule(
        schedule.initial,
        tuple(
            RailPatch(
                p.start, p.start + float(length), p.condition, min(p.transition, float(length))
            )
            if p.condition != schedule.initial
            else p
            for p in schedule.patches
        ),
        schedule.changes,
    )


def cut(scenario: Scenario, duration: float, settling_time: float | None = None) -> Scenario:
    """``scenario`` ended at ``duration`` [s]: phases clipped, later phases and changes dropped."""
    settling = scenario.settling_time if settling_time is None else settling_time
    phases = tuple(
        Phase(p.name, p.t_start, min(p.t_end, duration))
        for p in scenario.phases
        if p.t_start < duration and p.t_start >= settling
    )
    friction = scenario.friction
    if isinstance(friction, TimeSchedule):
        friction = TimeSchedule(
            friction.initial, tuple(c for c in friction.changes if c.time < duration)
        )
    elif friction.changes:
        friction = TrackSchedule(
            friction.initial,
            friction.patches,
            tuple(c for c in friction.changes if c.time < duration),
        )
    notches = tuple(c for c in scenario.notch_changes if c.time < duration)
    return scenario.replace(
        duration=duration,
        phases=phases,
        friction=friction,
        settling_time=settling,
        notch_changes=notches,
    )


def build(
    base: Scenario,
    params: LocomotiveParameters,
    overrides: dict,
    drive: str,
    fidelity: str = "averaged",
    options: dict | None = None,
) -> Case:
    """One validated Case from the base and its overrides (ValueError naming the field)."""
    scenario_changes, param_changes, run, opts = (
        {},
        {},
        {"drive": drive, "fidelity": fidelity},
        dict(options or {}),
    )
    conveniences = {}
    for name, value in overrides.items():
        kind, target = _target(name)
        if kind == "scenario":
            scenario_changes[target] = value
        elif kind == "params":
            param_changes[target] = value
        elif kind == "run":
            run[target] = value
        elif kind == "option":
            opts[target] = value
        elif kind in PREFIXED.values():
            opts.setdefault(kind, {})[target] = value
        else:
            conveniences[target] = value
    where = f"sweep case {overrides}"
    if "speed_kmh" in conveniences:
        if "initial_speed" in scenario_changes:
            raise ValueError(f"{where}: give speed_kmh or initial_speed, not both")
        speed = conveniences["speed_kmh"]
        if isinstance(speed, bool) or not isinstance(speed, (int, float)):
            raise ValueError(f"{where}: speed_kmh must be a number, got {speed!r}")
        scenario_changes["initial_speed"] = speed * KMH
    drive = run["drive"]
    if drive not in DRIVES:
        raise ValueError(f"{where}: drive = {drive!r} must be one of {', '.join(DRIVES)}")
    if run["fidelity"] not in FIDELITIES:
        raise ValueError(
            f"{where}: fidelity = {run['fidelity']!r} must be one of {', '.join(FIDELITIES)}"
        )
    if drive != "ac" and run["fidelity"] != "averaged":
        raise ValueError(f"{where}: drive {drive!r} has only fidelity 'averaged'")
    try:
        opts = {k: _check_option(k, v) for k, v in opts.items()}
        _check_components(drive, run["fidelity"], opts)
        sc = base
        friction = scenario_changes.pop("friction", sc.friction)
        if isinstance(friction, dict):
            from exuloco.inputs.scenario import schedule_from_dict

            friction = schedule_from_dict(friction)
        if "wet_condition" in conveniences:
            friction = _replace_wet(friction, conveniences["wet_condition"])
        if "wet_patch_length_m" in conveniences:
            friction = _patch_length(friction, conveniences["wet_patch_length_m"])
        if "duration" in scenario_changes and "phases" not in scenario_changes:
            sc = cut(
                sc.replace(friction=friction),
                scenario_changes.pop("duration"),
                scenario_changes.get("settling_time"),
            )
            friction = sc.friction
        sc = sc.replace(friction=friction, **scenario_changes)
        p = params.replace(**param_changes) if param_changes else params
    except (TypeError, ValueError, KeyError) as err:
        raise ValueError(f"{where}: {err}") from None
    return Case(case_id(overrides, drive), dict(overrides), drive, run["fidelity"], sc, p, opts)


def base_inputs(base_scenario, params) -> tuple[Scenario, LocomotiveParameters]:
    """The base Scenario (or preset name) and parameter set (or name, or None = default)."""
    from exuloco.inputs.scenario_files import scenario_or_file

    sc = scenario_or_file(base_scenario) if isinstance(base_scenario, str) else base_scenario
    if not isinstance(sc, Scenario):
        raise ValueError(
            f"base_scenario must be a Scenario or a preset name, got {type(sc).__name__}"
        )
    p = parameter_set(params) if isinstance(params, str) else (params or LocomotiveParameters())
    if not isinstance(p, LocomotiveParameters):
        raise ValueError(
            f"params must be LocomotiveParameters, a set name or None, got {type(p).__name__}"
        )
    return sc, p


def resolve_measure(measure: str):
    """The function named "module:function"; ValueError naming what is missing."""
    import importlib

    module, _, name = str(measure).partition(":")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError) as err:
        raise ValueError(
            f"measure = {measure!r} must name a function as 'module:function' "
            f"({type(err).__name__}: {err})"
        ) from None


def plan(
    base_scenario,
    cases,
    drive="dc",
    params=None,
    fidelity: str = "averaged",
    options: dict | None = None,
    measure: str | None = None,
) -> list[Case]:
    """All cases, validated: each override dict x each drive (a case's own ``drive`` is not
    crossed). Raises ValueError for an unknown name (listing the allowed ones), a bad value,
    two cases with the same overrides and drive, or a ``measure`` that names no function."""
    if measure is not None:
        resolve_measure(measure)
    sc, p = base_inputs(base_scenario, params)
    drives = [drive] if isinstance(drive, str) else list(drive)
    if not drives:
        raise ValueError("sweep drive: give at least one of " + ", ".join(DRIVES))
    overrides = expand(cases)
    if not overrides:
        raise ValueError("sweep cases: no case given (an empty list)")
    for o in overrides:
        check_names(o)
    for name in options or {}:
        if name not in OPTION_NAMES:
            raise ValueError(
                f"sweep options: unknown simulate option {name!r}; allowed: "
                f"{', '.join(OPTION_NAMES)}"
            )
    planned, seen = [], {}
    for o in overrides:
        for d in [o["drive"]] if "drive" in o else drives:
            case = dataclasses.replace(build(sc, p, o, d, fidelity, options), measure=measure)
            if case.case_id in seen:
                raise ValueError(f"sweep cases: {o} with drive {d!r} is given twice")
            seen[case.case_id] = case
            planned.append(case)
    return planned
