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


class TractionChain:
    """Envelope, ramp, creep control and the power circuit for ``axles`` identical axles.

    Parameters
    ----------
    drive : a power circuit by name, ``drives.circuits.CIRCUITS`` ("dc", "ac", "dc-series")
    axles : number of driven axles
    notch : throttle notch 0-8
    params : LocomotiveParameters (wheel radius [m], gear ratio [1])
    fidelity : "averaged" | "switching" (AC only)
    controller : an adhesion controller by name (``drives.adhesion_control.CONTROLLERS``:
        "threshold", the paper's, the default; "pi"; "readhesion"; "observer"; "peak-seeking";
        "wear-aware") or its parameter object
        (a ``CreepControllerParameters`` is the threshold law); the threshold, set point or
        detection creep defaults to ``params.creep_threshold``
    controller_params : overrides {field: value} of the controller's parameters, and
        ``gains``: "designed" (default: the circuit's own PI gains, scheduled with speed and
        request, ``drives.slip_gains``) or "paper" (the paper's 20 and 200 /s, fixed)
    sanding : automatic sanding (``make_sander``): None/False, True, a dict or parameters
    weight_transfer : None (default: the circuit's own torque allocation, on wherever it has
        more than one actuator: per axle for "dc" and "ac", per bogie for "ac-bogie"; "dc-series"
        cannot allocate, its six motors share one bus by their characteristic), True, or False.
        On: share the request among the axles by their estimated load
        (``set_load_shares``: the normal forces of the start, the load transfer of the
        traction included), keeping the total; off: the same request on every axle
    creep_control : False runs without the creep controller (torque = request)
    substep : sub-step of the drives [s] (default by drive, ``SUBSTEP_TIME``)
    integrator : "rk4" | "exponential" | "euler" (default by drive, ``INTEGRATOR``)
    slip_control : None (what the circuit has: per axle for "dc" and "ac", one excitation for
        "dc-series"), "axle", or "common" (the largest cut applies to every axle: the
        approximation of a shared main generator on a per-axle drive; "dc-series" models it)
    drive_params : parameter overrides of the circuit's components {field: value}
        (``drives.circuits.make_circuit``)
    """

    def __init__(
        self,
        config: TractionConfig | str = "dc",
        axles: int = 6,
        notch: int = 8,
        params: LocomotiveParameters | None = None,
        notch_changes=(),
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
        drive, fidelity, controller = config.drive, config.fidelity, config.controller
        creep_control, substep, integrator = (
            config.creep_control,
            config.substep,
            config.integrator,
        )
        slip_control, drive_params = config.slip_control, config.drive_params
        controller_params, weight_transfer, sanding = (
            config.controller_params,
            config.weight_transfer,
            config.sanding,
        )
        self.kind = drive
        self.fidelity = fidelity
        self.axles = int(axles)
        self.params = p = params if params is not None else LocomotiveParameters()
        # each axle gets its share of the locomotive's six-axle envelope, also on a rig
        self.envelope = p.envelope()
        # the motors and converters fitted to the locomotive's ratings (``drives.ratings``),
        # what the user sets over them; refused here if they cannot carry the top speed
        self.drive_params = {
            **derive_options(self.kind, self.envelope, drive_params),
            **(drive_params or {}),
        }
        self.circuit = circuits.make_circuit(
            self.kind, self.axles, fidelity, substep, integrator, self.drive_params
        )
        check_top_speed(self.circuit, self.envelope, f"locomotive {p.name!r}: ")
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
        # the adhesion controller by name or parameters (the paper's threshold law by
        # default; its threshold is a locomotive parameter, Table 1); one law over the bank
        # the PI gains: designed on this circuit's own creep loop and scheduled with speed
        # and request (``drives.slip_gains``), or the paper's by name (gains = "paper")
        self.gain_set, law_params = split_gains(controller_params)
        designed = (
            designed_gains(self.kind, p, self.envelope) if self.gain_set == "designed" else None
        )
        kp, ki = (designed.kp, designed.ki) if designed is not None else PAPER_GAINS
        self.controller = make_controller(
            controller or "threshold",
            law_params,
            defaults={
                "threshold": p.creep_threshold,
                "set_point": p.creep_threshold,
                "detection": p.creep_threshold,
                "wheel_radius": p.wheel_radius,
                "gear_ratio": p.gear_ratio,
                "wheel_inertia": p.wheelset_spin_inertia,
                "proportional_gain": kp,
                "integral_gain": ki,
            },
        )
        # a parameter object is taken as it is (no schedule)
        self._schedule = (
            designed
            if (self.controller.gain_slots and not isinstance(controller, Parameters))
            else None
        )
        self.controller_params = self.controller.params
        self.creep_control = bool(creep_control)
        self.groups = slip_groups(self.circuit, slip_control)
        self.slip_control = (
            slip_control
            if slip_control is not None
            else ("axle" if self.circuit.slip_actuator == "axle" else self.circuit.slip_actuator)
        )
        self._per_axle = all(len(g) == 1 for g in self.groups)
        self._group_index = [np.array(g) for g in self.groups]  # built once, used every step
        if weight_transfer is None:  # the circuit's own allocation
            weight_transfer = can_allocate(self.circuit)
        self.weight_transfer = bool(weight_transfer)
        #: automatic sanding (``drives.adhesion_control.Sander``) or None; sanded axles
        self.sander = make_sander(sanding, self.axles)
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
        normal force [N] (a fixed calibration, as locomotives carry; here the 21-DOF model's
        quasi-static start under the notch's traction). The total request is kept."""
        if not self.weight_transfer:
            return
        n = np.asarray(normal_forces, dtype=float)
        if n.shape != (self.axles,) or not np.all(np.isfinite(n)) or np.any(n <= 0):
            raise ValueError(f"normal_forces must be {self.axles} positive numbers, got {n}")
        self.load_shares = n / n.mean()

    def start(self, speed: float, angular_speed, cut=None) -> np.ndarray:
        """Steady state at the start: the full request, and the controller's cut ``cut`` (per
        axle, default none: a start the adhesion cannot hold begins with the cut that holds
        it, ``exuloco.simulation.run``); returns wheel torques [N m]."""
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
        """``samples`` controller samples from time t with the speed and the creeps held:
        envelope, ramp and the adhesion controller per axle (one compiled call of the law's
        kernel, ``drives.adhesion_control``)."""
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
        """Integrate from ``self.t`` to ``t_end`` with the mechanics of the step start; return
        the wheel torques [N m] to apply over that step."""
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
