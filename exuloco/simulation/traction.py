"""The traction chain of all axles: notch envelope -> ramp -> creep controller -> drive -> torque.

``TractionChain`` joins ``drives`` to a mechanical model without knowing which one (the
Exudyn locomotive or the single-wheelset rig). Once per mechanical step h it is called with
the state at the start of the step and returns the wheel torque of every axle for the step:

1. every ``sample_period`` (1 ms, the controller's) the envelope request is read at the
   vehicle speed, rate-limited, and each axle's ``CreepController`` turns it into a motor
   torque command from that axle's creep (zero-order hold until the next sample; with
   h = 2 ms two samples fall in a step and both see the creep of the step start);
2. the drives (one identical drive per axle) are integrated over h with the compiled batch
   stepper ``drives.compiled`` (RK4 or forward Euler in sub-steps, ``INTEGRATOR`` and
   ``SUBSTEP_TIME``; ``drives.stepping`` in numpy for the exponential integrator), the motor
   speed held at gear_ratio x wheel angular speed of the step start (zero-order hold: the
   wheel speed changes by far less than 1e-3 over a step);
3. the torque applied to the wheels over the step is gear_ratio x the step-mean motor torque
   (the integrator's own quadrature of the torque), not the end-of-step sample.

The co-simulation error is set by h; ``tests/exuloco/test_simulation.py`` checks that
halving h changes the phase statistics by under 1 %.

Example
-------
>>> import numpy as np
>>> from exuloco.simulation.traction import TractionChain
>>> chain = TractionChain("dc", axles=2, notch=8)
>>> torque = chain.start(speed=12.5, angular_speed=np.full(2, 12.5 / 0.508))
>>> bool(np.allclose(torque, torque[0])), round(float(torque[0]))
(True, 18830)
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from drives import (
    ACDrive,
    DCDrive,
    EnvelopeParameters,
    EnvelopeTable,
    RampLimiter,
    circuits,
    creep,
)
from drives._parameters import Parameters
from drives.adhesion_control import Sander, SandingParameters, make_controller
from drives.ratings import check_top_speed, derive_options
from drives.slip_gains import DESIGNED_GAINS, PAPER_GAINS, schedule_factor, split_gains
from exuloco._fields import lookup
from exuloco.inputs.parameters import LocomotiveParameters
from exuloco.simulation.config import TractionConfig

PER_AXLE_DRIVES = {"dc": DCDrive, "ac": ACDrive}
#: Drive sub-step [s] and integrator of the per-axle drives by kind and fidelity
#: (``drives.circuits``; measured in drives/stepping.py: worst torque error against a 1-5 us
#: reference with held inputs, 1 ms steps):
#: DC, RK4 one step per ms: 8.5e-5 % of a torque step (fastest pole -126 1/s);
#: AC averaged, RK4 at 1 ms: 7e-2 % of a torque step, 7e-2 % in the step that leaves a
#: voltage limit (exponential Euler has 16 % there); in the
#: coupled dry-wet-dry run the phase statistics at 1 ms equal those at 0.25 ms to 1e-7
#: (the current loops follow the command within the step either way);
#: AC switching, forward Euler at 5 us: the PWM edges make any fixed step first order, and
#: Euler at 5 us matches RK4 at 10 us (worst step-mean torque 1.4 % against 1.2 %, six axles
#: at 60-130 rad/s, 0.5 us reference) at half the cost.
#: RK4 and Euler run compiled (``drives.compiled``: the same formulas, numba loops), which
#: makes the sub-steps cheap: six AC drives over 2 ms in RK4 x 2 cost about 15 us.
SUBSTEP_TIME, INTEGRATOR, STEPPERS = circuits.SUBSTEP_TIME, circuits.INTEGRATOR, circuits.STEPPERS
#: slip control: each actuator's own cut ("axle", an inverter or converter per axle), or the
#: worst cut of the locomotive for all axles ("common": one main generator for all motors);
#: None: what the power circuit has (``slip_actuator``)
SLIP_CONTROL = ("axle", "common")


def make_drive(kind: str, fidelity: str = "averaged", envelope: EnvelopeParameters | None = None):
    """A DC or AC drive by name ("dc" | "ac"), its motor and converter fitted to ``envelope``'s
    ratings (``drives.ratings``; default the GT46C-ACe's); the DC drive has no switching model."""
    cls = lookup(PER_AXLE_DRIVES, kind, "drive", "drives")
    parts = circuits.split_parameters(
        derive_options(kind, envelope) if envelope is not None else {},
        circuits.COMPONENTS[kind],
        kind,
    )
    if cls is DCDrive:
        if fidelity not in ("averaged",):
            raise ValueError(
                f"fidelity = {fidelity!r} applies to the AC drive only (the DC drive "
                "has no inverter)"
            )
        return DCDrive(**parts)
    return ACDrive(fidelity=fidelity, **parts)


#: the fields whose change makes another creep plant (mass, wheel, gear, rotating inertia): a
#: locomotive that differs in one of them, or whose ratings derive other motors, gets its
#: controller designed for it; variations of the others (the uncertainty study's) keep the
#: nominal design, as a controller is designed once for the nominal plant
PLANT_FIELDS = (
    "total_mass",
    "wheel_radius",
    "gear_ratio",
    "wheelset_spin_inertia",
    "wheelset_mass",
    "bogie_mass",
)


def designed_gains(kind: str, params: LocomotiveParameters, envelope: EnvelopeParameters):
    """The circuit's designed PI gains (``drives.slip_gains.LoopGains``) for this locomotive:
    the table's for the GT46C-ACe's plant, else designed on its own plant with the table's
    crossover and margin (``exuloco.simulation.slip_design.design``, about 2 s, once per process)."""
    table = DESIGNED_GAINS.get(kind)
    reference = LocomotiveParameters()
    if table is None or (
        not derive_options(kind, envelope)
        and all(getattr(params, f) == getattr(reference, f) for f in PLANT_FIELDS)
    ):
        return table
    return _own_design(kind, params)


@functools.lru_cache(maxsize=32)
def _own_design(kind: str, params: LocomotiveParameters):
    from drives.slip_gains import LoopGains
    from exuloco.simulation.slip_design import DESIGN_POINT, design, loop_point

    table = DESIGNED_GAINS[kind]
    options = derive_options(kind, params.envelope())
    d = design(kind, table.crossover, table.phase_margin, params=params, drive_params=options)
    request = loop_point(kind, *DESIGN_POINT[:3], params).request
    return LoopGains(
        d.kp,
        d.ki,
        table.crossover,
        table.phase_margin,
        request,
        table.design_speed,
        f"designed for {params.name!r} on its own plant (exuloco.simulation.slip_design)",
        table.min_factor,
    )


def make_sander(sanding, axles: int):
    """A ``Sander`` from None/False (none), True (defaults), a dict of ``SandingParameters``
    fields or the parameters themselves."""
    if sanding is None or sanding is False:
        return None
    if sanding is True:
        return Sander(SandingParameters(), axles)
    if isinstance(sanding, dict):
        return Sander(SandingParameters().replace(**sanding), axles)
    if isinstance(sanding, SandingParameters):
        return Sander(sanding, axles)
    raise TypeError(f"sanding must be None, a bool, a dict or SandingParameters, got {sanding!r}")


def slip_groups(circuit, slip_control: str | None) -> tuple:
    """The axle groups that share one slip-control cut: the circuit's actuators (None), each
    axle ("axle", only where the circuit has an actuator per axle) or all ("common")."""
    if slip_control is None:
        return circuit.actuator_groups
    if slip_control not in SLIP_CONTROL:
        raise ValueError(
            f"slip_control = {slip_control!r}; valid names: None, "
            + ", ".join(repr(k) for k in SLIP_CONTROL)
        )
    if slip_control == "common":
        return (tuple(range(circuit.axles)),)
    if circuit.slip_actuator != "axle":
        raise ValueError(
            f"slip_control = 'axle' needs an actuator per axle; drive "
            f"{circuit.name!r} has one per {circuit.slip_actuator}: use None or "
            "'common'"
        )
    return tuple((a,) for a in range(circuit.axles))


def can_allocate(circuit) -> bool:
    """Whether ``circuit`` can share the request by axle load: it has more than one slip
    actuator (an inverter or converter per axle, or per bogie, which then shares by bogie;
    one main alternator for six series motors cannot)."""
    return len(circuit.actuator_groups) > 1


@dataclass
class TractionParts:
    """The built components a ``TractionChain`` joins (``build_parts`` makes them from a
    ``TractionConfig``; a caller may build its own, e.g. a circuit of its own class with the
    ``drives.circuits`` interface: ``axles``, ``initial_state``, ``step``, ``torque``,
    ``protect``, ``series``, ``actuator_groups``, ``slip_actuator``, ``name``).

    Attributes
    ----------
    circuit : object
        The power circuit of all axles (``drives.circuits.make_circuit``).
    controller : object
        The adhesion controller bank (``drives.adhesion_control.make_controller``).
    sander : Sander or None
        Automatic sanding (``make_sander``), or None.
    schedule : LoopGains or None
        The PI's gain schedule with speed and request (``drives.slip_gains``); None keeps the
        controller's gains fixed.
    gain_set : str
        "designed" or "paper": which PI gains the controller was given.
    """

    circuit: object
    controller: object
    sander: object = None
    schedule: object = None
    gain_set: str = "designed"


def build_circuit(config: TractionConfig, axles: int, params: LocomotiveParameters):
    """The power circuit of ``config`` for ``params``' locomotive: its motors and converters
    fitted to the locomotive's ratings (``drives.ratings``), the user's ``drive_params`` over
    them; refused (ValueError) if it cannot carry the rated power at the top speed."""
    envelope = params.envelope()
    options = {
        **derive_options(config.drive, envelope, config.drive_params),
        **config.drive_params,
    }
    circuit = circuits.make_circuit(
        config.drive, axles, config.fidelity, config.substep, config.integrator, options
    )
    check_top_speed(circuit, envelope, f"locomotive {params.name!r}: ")
    return circuit


def build_controller(config: TractionConfig, params: LocomotiveParameters):
    """(controller, schedule, gain_set): ``config``'s adhesion controller by name or
    parameters (the paper's threshold law by default; its threshold, set point or detection
    creep ``params.creep_threshold``) with the PI gains designed on the circuit's own creep
    loop and scheduled with speed and request (``drives.slip_gains``), or the paper's fixed
    ones (``controller_params["gains"] = "paper"``). A parameter object is taken as it is
    (no schedule)."""
    gain_set, law_params = split_gains(config.controller_params)
    designed = (
        designed_gains(config.drive, params, params.envelope()) if gain_set == "designed" else None
    )
    kp, ki = (designed.kp, designed.ki) if designed is not None else PAPER_GAINS
    controller = make_controller(
        config.controller or "threshold",
        law_params,
        defaults={
            "threshold": params.creep_threshold,
            "set_point": params.creep_threshold,
            "detection": params.creep_threshold,
            "wheel_radius": params.wheel_radius,
            "gear_ratio": params.gear_ratio,
            "wheel_inertia": params.wheelset_spin_inertia,
            "proportional_gain": kp,
            "integral_gain": ki,
        },
    )
    scheduled = controller.gain_slots and not isinstance(config.controller, Parameters)
    return controller, (designed if scheduled else None), gain_set


def build_parts(
    config: TractionConfig, axles: int = 6, params: LocomotiveParameters | None = None
) -> TractionParts:
    """The circuit, controller (with its schedule) and sander of ``config`` for ``axles``
    axles of ``params``' locomotive.

    Parameters
    ----------
    config : TractionConfig
        The traction options.
    axles : int
        Number of driven axles (the circuit's).
    params : LocomotiveParameters, optional
        The locomotive (ratings, wheel, gear, creep threshold); default the GT46C-ACe.

    Returns
    -------
    TractionParts
        The parts, for ``TractionChain(config, axles, ..., parts=...)``.

    Examples
    --------
    >>> parts = build_parts(TractionConfig("dc-series"))
    >>> parts.circuit.name, parts.controller.name, parts.sander is None
    ('dc-series', 'threshold', True)
    """
    params = params if params is not None else LocomotiveParameters()
    circuit = build_circuit(config, int(axles), params)  # refused first: before any design
    controller, schedule, gain_set = build_controller(config, params)
    return TractionParts(
        circuit=circuit,
        controller=controller,
        sander=make_sander(config.sanding, int(axles)),
        schedule=schedule,
        gain_set=gain_set,
    )


class TractionChain:
    """Envelope, ramp, creep control and the power circuit for ``axles`` identical axles.

    The chain joins parts (``TractionParts``: circuit, controller, sander), built from
    ``config`` by ``build_parts`` unless given; the options that are policies of the chain
    itself (``creep_control``, ``slip_control``, ``weight_transfer``) are read from
    ``config``.

    Parameters
    ----------
    config : TractionConfig or str
        The traction options (``exuloco.simulation.config.TractionConfig``: the circuit by
        name, ``drives.circuits.CIRCUITS``; its fidelity, controller and its parameters,
        drive parameters, creep control, sub-step, integrator, slip control, weight transfer,
        sanding), or a circuit's name with those options as keywords (the shorthand).
    axles : int
        Number of driven axles.
    notch : int
        Throttle notch 0-8 at the start.
    params : LocomotiveParameters, optional
        The locomotive (wheel radius [m], gear ratio [1], ratings); default the GT46C-ACe.
    notch_changes : sequence, optional
        The driver's throttle after the start: ``(time [s], notch)`` pairs or objects with
        ``time`` and ``notch`` (``Scenario.notch_changes``).
    parts : TractionParts, optional
        Built components to join instead of building them from ``config``; their circuit
        must have ``axles`` axles.
    **options
        With a circuit's name as ``config``: the ``TractionConfig`` fields.
    """

    def __init__(
        self,
        config: TractionConfig | str = "dc",
        axles: int = 6,
        notch: int = 8,
        params: LocomotiveParameters | None = None,
        notch_changes=(),
        parts: TractionParts | None = None,
        **options,
    ):
        # a TractionConfig, or a drive name with its options (the shorthand)
        if not isinstance(config, TractionConfig):
            config = TractionConfig(config, **options)
        elif options:
            raise ValueError(
                "give the traction options in the TractionConfig, or a drive "
                "name with options, not both: " + ", ".join(options)
            )
        self.config = config
        self.kind = config.drive
        self.fidelity = config.fidelity
        self.axles = int(axles)
        self.params = p = params if params is not None else LocomotiveParameters()
        # each axle gets its share of the locomotive's six-axle envelope, also on a rig
        self.envelope = p.envelope()
        if parts is None:
            parts = build_parts(config, self.axles, p)
        elif parts.circuit.axles != self.axles:
            raise ValueError(
                f"parts.circuit has {parts.circuit.axles} axles, the chain {self.axles}"
            )
        self.circuit = parts.circuit
        #: the per-axle drive of a "dc" or "ac" circuit (None for shared circuits)
        self.drive = getattr(self.circuit, "drive", None)
        self.notch = notch
        # the driver's throttle: (time [s], notch) changes after the initial notch; each
        # notch's request tabulated once (validates the notches now)
        self.notch_changes = tuple(
            (float(t), int(n))
            for t, n in ((c.time, c.notch) if hasattr(c, "notch") else c for c in notch_changes)
        )
        self._tables = {
            n: EnvelopeTable(n, self.envelope) for n in {notch, *(n for _, n in self.notch_changes)}
        }
        self._envelope_request = self._tables[notch]
        self._next_change = 0
        self.controller = parts.controller
        self._schedule = parts.schedule
        self.gain_set = parts.gain_set
        self.controller_params = self.controller.params
        self.creep_control = bool(config.creep_control)
        slip_control = config.slip_control
        self.groups = slip_groups(self.circuit, slip_control)
        self.slip_control = (
            slip_control
            if slip_control is not None
            else ("axle" if self.circuit.slip_actuator == "axle" else self.circuit.slip_actuator)
        )
        self._per_axle = all(len(g) == 1 for g in self.groups)
        self._group_index = [np.array(g) for g in self.groups]  # built once, used every step
        weight_transfer = config.weight_transfer
        if weight_transfer is None:  # the circuit's own allocation
            weight_transfer = can_allocate(self.circuit)
        self.weight_transfer = bool(weight_transfer)
        #: automatic sanding (``drives.adhesion_control.Sander``) or None; sanded axles
        self.sander = parts.sander
        self.sanded = np.zeros(self.axles, dtype=bool)
        #: each axle's share of the request (mean 1): 1 without weight-transfer compensation
        self.load_shares = np.ones(self.axles)
        self.substep = getattr(self.circuit, "substep", None)
        self.integrator = getattr(self.circuit, "integrator", "rk4")
        # the ramp acts on the locomotive's tractive effort; per motor torque it scales
        self.ramp = RampLimiter(
            self.envelope.effort_ramp_rate
            / self.envelope.axle_count
            * p.wheel_radius
            / p.gear_ratio
        )
        self._gear = p.gear_ratio
        self._omega_m = np.empty(self.axles)
        self._radius = p.wheel_radius
        self._floor = self.controller_params.crossover_speed
        self._period = self.controller_params.sample_period

    # ------------------------------------------------------------------------------------
    def set_load_shares(self, normal_forces) -> None:
        """Weight-transfer feedforward: each axle's request in proportion to its estimated
        normal force (a fixed calibration, as locomotives carry; here the 21-DOF model's
        quasi-static start under the notch's traction). The total request is kept.

        Parameters
        ----------
        normal_forces : array_like
            Each axle's normal force [N], ``axles`` positive numbers.
        """
        if not self.weight_transfer:
            return
        n = np.asarray(normal_forces, dtype=float)
        if n.shape != (self.axles,) or not np.all(np.isfinite(n)) or np.any(n <= 0):
            raise ValueError(f"normal_forces must be {self.axles} positive numbers, got {n}")
        self.load_shares = n / n.mean()

    def start(self, speed: float, angular_speed, cut=None) -> np.ndarray:
        """Steady state at the start: the full request and the controller's cut.

        Parameters
        ----------
        speed : float
            Vehicle speed [m/s].
        angular_speed : array_like
            Each wheelset's angular speed [rad/s].
        cut : array_like, optional
            Each axle's cut [1] (default none: a start the adhesion cannot hold begins with
            the cut that holds it, ``exuloco.simulation.run``).

        Returns
        -------
        ndarray
            The wheel torques [N m].
        """
        self._envelope_request = self._tables[self.notch]
        self._next_change = 0
        request = self._envelope_request(speed)
        self.ramp.reset(request)
        self.controller.reset(self.axles)  # one state per axle: the law runs on the bank
        self.request = request
        cut = (
            np.zeros(self.axles)
            if cut is None
            else np.clip(np.broadcast_to(np.asarray(cut, float), (self.axles,)), 0.0, 1.0)
        )
        self.cut = cut.copy()
        if np.any(cut > 0):
            if not self.creep_control:
                raise ValueError("a start cut needs the creep controller (creep_control=True)")
            self.controller.hold_cut(cut)
        self.command = self._group_command(request, cut)
        omega_m = self._gear * np.asarray(angular_speed, float)
        self.x = self.circuit.initial_state(self.command, omega_m)
        self.t = 0.0
        self._samples_taken = 0
        self.torque = self._gear * np.asarray(self.circuit.torque(self.x), dtype=float)
        return self.torque.copy()

    def sample(self, t: float, speed: float, creeps, samples: int = 1, wheel_speeds=None) -> None:
        """Controller samples with the speed and the creeps held: envelope, ramp and the
        adhesion controller per axle (one compiled call of the law's kernel,
        ``drives.adhesion_control``).

        Parameters
        ----------
        t : float
            Time of the first sample [s] (the notch changes due by then apply).
        speed : float
            Vehicle speed [m/s].
        creeps : array_like
            Each axle's creep [1].
        samples : int
            Number of samples of ``sample_period`` to take.
        wheel_speeds : array_like, optional
            Each wheelset's angular speed [rad/s] (the observer laws read it).
        """
        dt = self._period
        while (
            self._next_change < len(self.notch_changes)
            and self.notch_changes[self._next_change][0] <= t + 1e-12
        ):
            self._envelope_request = self._tables[self.notch_changes[self._next_change][1]]
            self._next_change += 1
        target = self._envelope_request(speed)
        if not self.creep_control:
            for _ in range(samples):
                self.request = self.ramp.step(dt, target)
            self.command = self.request * self.load_shares
            return
        ctl = self.controller
        if self._schedule is not None:
            ctl.schedule(schedule_factor(self._schedule, target, speed, self._floor))
        self.request = self.ramp.value = ctl.samples(
            samples, dt, creeps, target, self.ramp.value, self.ramp.rate, wheel_speeds
        )
        self.cut = ctl.cut.copy()
        if self._per_axle:
            self.command = self.request * self.load_shares * (1.0 - self.cut)
        else:
            self.command = self._group_command(self.request, self.cut)

    def _group_command(self, request: float, cut) -> np.ndarray:
        """Motor torque commands [N m]: one actuator per group, the group's worst cut for all
        its axles."""
        command = np.empty(self.axles)
        for g in self._group_index:
            command[g] = request * self.load_shares[g] * (1.0 - float(cut[g].max()))
        return command

    def advance(self, t_end: float, speed: float, angular_speed) -> np.ndarray:
        """Integrate from ``self.t`` to ``t_end`` with the mechanics of the step start.

        Parameters
        ----------
        t_end : float
            End of the step [s].
        speed : float
            Vehicle speed at the step start [m/s].
        angular_speed : array_like
            Each wheelset's angular speed at the step start [rad/s].

        Returns
        -------
        ndarray
            The wheel torques [N m] to apply over the step.
        """
        h = t_end - self.t
        if h <= 0:
            return self.torque
        omega = np.asarray(angular_speed, float)
        if self._samples_taken * self._period <= self.t + 1e-12:
            # the creep of the step start, held over the step (zero-order hold), for every
            # controller sample that falls in this step; sample k is at k x period (counted,
            # not summed: a sum of 1 ms steps drifts past the tolerance within seconds)
            samples = 0
            while self._samples_taken * self._period <= self.t + 1e-12:
                samples += 1
                self._samples_taken += 1
            creeps = creep(omega, self._radius, speed, self._floor)
            self.sample(self.t, speed, creeps, samples, omega)
            if self.sander is not None:
                self.sanded = self.sander.update(creeps, speed, self.t)
        np.multiply(omega, self._gear, out=self._omega_m)
        x, mean_torque = self.circuit.step(self.t, self.x, self.command, self._omega_m, h)
        self.circuit.protect(t_end, x)  # a NaN, or a trip (the AC inverter's over-current)
        self.x, self.t = x, t_end
        self.torque = self._gear * mean_torque
        return self.torque
