"""``simulate``: one scenario, one drive, end to end -> ``Results``.

A Simulation ties together the parameter set (``LocomotiveParameters``), the scenario
(``Scenario``: speed, duration, notch, load, friction schedule, phases), the drive ("dc" |
"ac", fidelity "averaged" | "switching") and the solver settings (mechanical step h). It
builds the Exudyn locomotive from that plain data (``exuloco.locomotive.model``), lets the model call the
traction chain (``exuloco.simulation.traction``) once per step through its torque hook (a documented
co-simulation: drives stepped by ``drives.stepping`` over each step, zero-order hold on the
wheel speed, controller sampled at 1 kHz), and turns the record into a ``Results`` with the
wear series.

Everything the run needs is validated before Exudyn starts; a run that diverges or produces
NaN raises ``SimulationDiverged`` naming the time, the axle and the quantity, and nothing is
written (``Results.save`` is the only writer, and it writes each file atomically).

Example
-------
>>> from exuloco import simulate
>>> from exuloco.inputs.scenario import Scenario
>>> r = simulate(Scenario("short", duration=0.2, settling_time=0.0), drive="dc")
>>> r["creep"].shape[1], round(float(r["vehicle_speed"][0] * 3.6), 3)
(6, 45.0)
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable

import numpy as np

from contact import CONDITIONS
from exuloco.defaults import (
    AXLES,
    DEFAULT_MIN_SPEED,
    DEFAULT_STEP,
    MEMORY_LIMIT,
    memory_note,
    run_memory,
)
from exuloco.inputs.parameters import LocomotiveParameters, parameter_set
from exuloco.inputs.scenario import Scenario, TimeSchedule
from exuloco.inputs.scenario import scenario as _preset
from exuloco.simulation.config import TractionConfig
from exuloco.simulation.recorder import Recorder, SimulationDiverged
from exuloco.simulation.results import Results, add_wear, condition_names
from exuloco.simulation.traction import TractionChain


def _check_step(name: str, value: float, low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if not low <= value <= high:
        raise ValueError(f"{name} = {value!r} s is outside the allowed range [{low}, {high}] s")
    return float(value)


def simulate(
    scenario: Scenario | str,
    drive: str = "dc",
    params: LocomotiveParameters | str | None = None,
    fidelity: str = "averaged",
    *,
    config: TractionConfig | None = None,
    step: float = DEFAULT_STEP,
    output_step: float | None = None,
    max_creep: float = 0.5,
    progress: Callable[[float, float], None] | None = None,
    **traction,
) -> Results:
    """Run ``scenario`` with the ``drive`` on the locomotive ``params``; return ``Results``.

    The traction options are one ``TractionConfig`` (``config``), or, as a shorthand, its
    fields as keywords (``drive``, ``fidelity`` and ``controller``, ``controller_params``,
    ``creep_control``, ``substep``, ``integrator``, ``slip_control``, ``drive_params``,
    ``weight_transfer``, ``sanding``), not both.

    Parameters
    ----------
    scenario : Scenario or str
        The scenario, or a preset's name ("dry-wet", "dry-wet-dry", ...).
    drive : str
        A power circuit, ``drives.circuits.CIRCUITS``: "dc" (the paper's fixed-field motor, a
        current loop per axle), "ac" (an inverter per axle), "dc-series" (six series motors on
        one main alternator), "ac-bogie" (an inverter per bogie).
    params : LocomotiveParameters or str, optional
        The locomotive, or a parameter-set name (default "gt46ace").
    fidelity : {"averaged", "switching"}
        The AC inverter's model (DC has only "averaged").
    config : TractionConfig, optional
        All the traction options at once (then none of the keywords below).
    step : float
        Mechanical step h [s], 1e-4 ... 5e-3 (default ``DEFAULT_STEP`` = 2 ms; the creep
        controller samples every 1 ms, from the state held over the step).
    output_step : float, optional
        Spacing of the stored series [s], a multiple of ``step`` (default: ``step``; the phase
        statistics use the stored series, and decimating a sharp transient such as the
        wet-to-dry wear spike moves its standard deviation by up to 1.5 % of the mean).
    max_creep : float
        ``|creep|`` above this on any axle stops the run as diverged [1]. Below 1 m/s
        (``exuloco.defaults.DEFAULT_MIN_SPEED``) creep is slip velocity per 1 m/s, so at a
        start the default 0.5 stops a wheel slipping at 0.5 m/s, which a creep controller with
        a crossover speed above 12.5 m/s still holds (0.04 x crossover); starts with such a
        controller want a higher guard (the studies use 10).
    progress : callable, optional
        Called as ``progress(t, duration)`` about every 0.5 s simulated.
    **traction
        The fields of ``TractionConfig`` as keywords (below).

    Other Parameters
    ----------------
    controller : str or parameter object
        The adhesion controller by name ("threshold", the paper's, the default; "pi";
        "readhesion"; "observer"; "peak-seeking"; "wear-aware";
        ``drives.adhesion_control.CONTROLLERS``) or its parameter object.
    controller_params : dict
        Overrides {field: value} of the controller's parameters (e.g. ``{"set_point": 0.03}``
        for "pi"); unknown fields and bad values are refused first.
    creep_control : bool
        False disables the creep controller (torque = envelope request).
    substep : float
        Sub-step of the drives [s] (default per drive, ``traction.SUBSTEP_TIME``).
    integrator : {"rk4", "exponential", "euler"}
        The drives' integrator (default per drive, ``traction.INTEGRATOR``).
    slip_control : {None, "axle", "common"}
        None (the power circuit's own actuators: per axle for "dc" and "ac", one excitation
        for "dc-series"), "axle" (each axle cut on its own) or "common" (the worst axle's cut
        for all six: the approximation of one main generator on a per-axle drive;
        ``traction.TractionChain``).
    drive_params : dict
        Overrides {field: value} of the drive's parameters (the circuit's motor, converter
        and controller dataclasses, e.g. ``{"excitation_time_constant": 0.1}`` for
        "dc-series"); an unknown field or a value out of range is refused before the run.
    weight_transfer : bool or None
        Weight-transfer compensation: each axle's request in proportion to its normal force
        at the quasi-static start (the traction's load transfer included), the total kept
        (``TractionChain.set_load_shares``); None (default): on wherever the circuit can
        allocate ("dc", "ac" per axle; "ac-bogie" per bogie; not "dc-series").
    sanding : bool, dict, SandingParameters or None
        Automatic sanding on slip: None or False (off), True (the defaults), a dict of
        ``SandingParameters`` fields, or a ``drives.adhesion_control.SandingParameters``: a
        bogie's axles run on the sanded variant of their condition (``sanded-<name>``; no gain
        on dry rail) from the delay after a slip until the hold time after it.

    Returns
    -------
    Results
        SI units: series ``vehicle_speed`` [m/s], ``train_speed``, body and bogie motions
        (``body_x`` [m], ``body_z``, ``body_pitch`` [rad], ``bogie1_*``, ``bogie2_*``), per axle
        (n, 6): ``creep`` [1], ``normal_force`` [N], ``tangential_force`` [N], ``angular_speed``
        [rad/s], ``wheel_torque`` (applied, at the wheel) [N m], ``motor_torque`` (air gap) [N m],
        ``torque_command`` (motor) [N m], ``creep_cut`` [1], ``position`` [m], ``friction_code``,
        ``wear_index`` [Pa], ``wear_regime``, ``wear_rate`` [kg/s], ``wear_rate_t_gamma`` [kg/s],
        ``motor_current`` [A] (DC armature current; AC stator current amplitude, phase peak);
        "dc"/"ac": ``drive_<state>`` per drive state, "ac" ``stator_frequency`` [Hz]; "dc-series"
        (n,): ``bus_voltage`` [V], ``bus_current`` [A], ``excitation_emf`` [V] (the alternator's
        open-circuit EMF, proportional to its field current), ``excitation_integrator`` [V]; and
        ``torque_request`` (n,) [N m, motor].
    """
    from exuloco.locomotive.model import ModelDivergence, build_locomotive, run

    sc = _preset(scenario) if isinstance(scenario, str) else scenario
    if not isinstance(sc, Scenario):
        raise TypeError(f"scenario must be a Scenario or a preset name, got {type(sc).__name__}")
    p = parameter_set(params) if isinstance(params, str) else (params or LocomotiveParameters())
    step = _check_step("step", step, 1e-4, 5e-3)
    output_step = _check_step(
        "output_step", step if output_step is None else output_step, step, 1.0
    )
    every = round(output_step / step)
    if abs(every * step - output_step) > 1e-9 * output_step:
        raise ValueError(f"output_step = {output_step} s must be a multiple of step = {step} s")
    if run_memory(sc.duration, output_step) > MEMORY_LIMIT:
        raise ValueError(
            f"Scenario.duration = {sc.duration:g} s is too long to store: "
            + memory_note(sc.duration, output_step)
        )
    if not 0 < max_creep <= 10:
        raise ValueError(f"max_creep = {max_creep!r} is outside the allowed range (0, 10]")
    options = TractionConfig.option_names()
    unknown = sorted(set(traction) - set(options))
    if unknown:
        raise TypeError(
            f"simulate: unknown option(s) {', '.join(unknown)}; valid: step, "
            "output_step, max_creep, progress, config, " + ", ".join(options)
        )
    if config is None:
        config = TractionConfig(drive, fidelity, **traction)
    elif traction or (drive, fidelity) != ("dc", "averaged"):
        raise ValueError("simulate: give the traction options in config or as keywords, not both")
    chain = TractionChain(config, AXLES, sc.notch, p, notch_changes=sc.notch_changes)
    drive_params, controller_params = config.drive_params, config.controller_params
    fidelity = config.fidelity

    # one row per output_step (memory: duration / output_step rows)
    hook = Recorder(chain, max_creep, every, step, progress, sc.duration)

    chain.start(sc.initial_speed, np.full(AXLES, sc.initial_speed / p.wheel_radius))
    # track positions count from axle 1 at t = 0 (TrackSchedule); the model's from the body CG
    origin = p.axle_positions[0]

    schedule = sc.friction
    if isinstance(schedule, TimeSchedule):  # the same for every wheel: positions not needed

        def base_friction(t, positions):
            return (schedule.condition_at(t),) * AXLES
    else:

        def base_friction(t, positions):
            return schedule.conditions(t, [x - origin for x in positions])

    if chain.sander is None:
        friction = base_friction
    else:  # sand on the rail where the sander acts: the sanded variant of the condition

        def friction(t, positions):
            return tuple(
                f"sanded-{c}" if on and f"sanded-{c}" in CONDITIONS else c
                for c, on in zip(base_friction(t, positions), chain.sanded)
            )

    train = dict(
        initial_speed=sc.initial_speed,
        load_force=sc.constant_load(),
        load_mass=sc.load_mass,
        resistance=sc.resistance,
        grade=sc.grade_profile() or None,
        train_length=sc.train_length,
        stop_speed=sc.stop_speed,
    )
    # a request the adhesion cannot hold at the start is capped at the controller's creep
    # limit: the start begins with the cut that holds it (never refused)
    limit = start_creep_limit(chain, sc.initial_speed) if chain.creep_control else None

    def build(start_creep=None):
        return build_locomotive(p, friction=friction, torque=hook, start_creep=start_creep, **train)

    model = build(limit)
    start_cut = _start_cut(model, chain)
    if chain.weight_transfer:
        # the shares from the start's load transfer; the start is then found again with them
        chain.set_load_shares(model.current_state().normal_force)
        chain.start(sc.initial_speed, model.current_state().angular_speed)
        model = build(limit)
        start_cut = _start_cut(model, chain)
    if start_cut is not None:  # the cut through the circuit's actuators, then the start again
        chain.start(sc.initial_speed, model.current_state().angular_speed, cut=start_cut)
        model = build(limit)  # binds no more: the start solved by the same continuation
    start = model.current_state()
    # the drives at the equilibrium wheel speeds
    chain.start(start.speed, start.angular_speed, cut=start_cut)
    model.apply_torque(chain.torque)
    t0 = _time.perf_counter()
    try:
        out = run(model, sc.duration, step, record_every=every)
    except ModelDivergence as err:
        if hook.interrupted:
            raise KeyboardInterrupt from None
        if hook.failure is not None:
            raise hook.failure from None
        raise SimulationDiverged(str(err)) from None
    wall = _time.perf_counter() - t0
    record = hook.finish()
    if progress is not None:
        progress(sc.duration, sc.duration)
    series = _series(out, record, chain, 1, origin, p)  # recorded at output_step already
    from exuloco.simulation.plausibility import undelivered, warn

    short = []
    if "torque_command" in series and "motor_torque" in series:
        short = undelivered(
            series["t"], series["torque_command"], series["motor_torque"], chain.kind
        )
        warn(short, chain.kind)
    from exuloco.simulation.plausibility import CONTINUOUS_CURRENT, over_rating, warn_over_rating

    over = []
    if chain.kind in CONTINUOUS_CURRENT and "motor_current" in series:
        allowed = p.short_time_duration
        over = over_rating(
            series["t"],
            series["motor_current"],
            CONTINUOUS_CURRENT[chain.kind](chain.circuit),
            allowed,
        )
        warn_over_rating(over, chain.kind, allowed)
    from exuloco.simulation.plausibility import unreached_patches, warn_unreached

    if "position" in series:
        warn_unreached(
            unreached_patches(sc.friction, series["position"]),
            (float(np.min(series["position"])), float(np.max(series["position"]))),
        )
    return Results(
        series.pop("t"),
        series,
        sc,
        drive=chain.kind,
        fidelity=fidelity,
        params=p,
        wall_time=wall,
        slip_control=chain.slip_control,
        drive_params=dict(drive_params or {}),
        controller=chain.controller.name,
        controller_params=dict(controller_params or {}),
        weight_transfer=chain.weight_transfer,
        gains=chain.gain_set,
        undelivered=short,
        over_rating=over,
        config=config,
    )


def start_creep_limit(chain: TractionChain, speed: float) -> float:
    """The creep [1, the model's definition, ``exuloco.locomotive.model``] at which the start is capped:
    the adhesion controller's limit (its threshold, set point or detection creep, in its own
    definition with its speed floor) re-expressed at the model's floor (slip velocity kept)."""
    params = chain.controller_params
    limit = next(
        (
            getattr(params, name)
            for name in ("threshold", "set_point", "detection")
            if hasattr(params, name)
        ),
        chain.params.creep_threshold,
    )
    slip_velocity = limit * max(speed, chain.controller_params.crossover_speed)
    return slip_velocity / max(speed, DEFAULT_MIN_SPEED)


def _start_cut(model, chain: TractionChain):
    """Per-axle cut [1] the capped start needs (None if the request holds).

    The cut acts on the command, so it is taken against the command at the wheel, or the
    delivered torque where that is larger (a series motor on a shared bus): where a motor's
    current limit delivers less than an allocated command, a cut against the delivered
    torque would leave the command above what the capped axle holds (measured: a wet start
    with the request shared by load slipped at 0.13 s)."""
    requested = model.initial["requested_torque"]
    held = model.initial["torque"]
    capped = held < requested - 1e-9 * np.abs(requested)
    if not np.any(capped):
        return None
    base = np.maximum(requested, np.asarray(chain.command, float) * chain.params.gear_ratio)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(capped & (base > 0), 1.0 - held / base, 0.0)


def _series(
    out: dict,
    record: list,
    chain: TractionChain,
    every: int,
    origin: float,
    params: LocomotiveParameters,
) -> dict:
    """Align the mechanics (one row per step start) with the chain record; decimate; add wear."""
    t = out["t"]
    rec_t = np.array([r[0] for r in record])
    # one chain record per step start t_k; the last mechanical row (t_end) has none: repeat
    idx = np.searchsorted(rec_t, t - 1e-9)
    idx = np.clip(idx, 0, len(record) - 1)
    rows = np.arange(0, len(t), every)
    if rows[-1] != len(t) - 1:
        rows = np.append(rows, len(t) - 1)
    sel = idx[rows]
    x = np.stack([record[j][1] for j in sel])  # (n, circuit state shape)
    series = {
        "t": t[rows],
        "vehicle_speed": out["speed"][rows],
        "train_speed": out["train_speed"][rows],
    }
    for part in ("body", "bogie1", "bogie2"):
        for k, name in enumerate(("x", "z", "pitch")):
            series[f"{part}_{name}"] = out[part][rows, k]
    for name in ("creep", "normal_force", "tangential_force", "angular_speed"):
        series[name] = out[name][rows]
    series["position"] = out["position"][rows] - origin  # track position, axle 1 at 0 at t = 0
    series["wheelset_z"] = out["wheelset_z"][rows]
    series["wheel_torque"] = out["torque"][rows]
    series["torque_request"] = np.array([record[j][2] for j in sel])
    series["torque_command"] = np.stack([record[j][3] for j in sel])
    series["creep_cut"] = np.stack([record[j][4] for j in sel])
    series["sanding"] = np.stack([record[j][5] for j in sel]).astype(float)
    # the circuit's own series: motor torque and current per axle, its shared states
    motor_speeds = params.gear_ratio * series["angular_speed"]
    series.update(chain.circuit.series(x, motor_speeds, series["torque_command"]))
    # the conditions the model applied (its friction provider on the same schedule), coded
    names = out["friction"][rows]
    series["friction_code"] = np.full(names.shape, -1, dtype=np.int16)
    known = condition_names()
    for code, name in enumerate(known):
        series["friction_code"][names == name] = code
    if np.any(series["friction_code"] < 0):
        unknown = sorted(set(names[series["friction_code"] < 0].tolist()))
        raise ValueError(f"friction conditions {unknown} have no code; known: " + ", ".join(known))
    if not all(np.all(np.isfinite(v)) for v in series.values()):
        name = next(k for k, v in series.items() if not np.all(np.isfinite(v)))
        row = np.argwhere(~np.isfinite(series[name]))[0]
        axle = f" on axle {row[1] + 1}" if len(row) > 1 else ""
        raise SimulationDiverged(f"non-finite {name}{axle} at t = {series['t'][row[0]]:.6g} s")
    return add_wear(series, params)
