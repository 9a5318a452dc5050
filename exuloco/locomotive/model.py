"""The 21-DOF Exudyn model of the Co-Co locomotive (Liu et al., Wear 2016, Fig. 1b), plus the train.

``build_locomotive`` turns a :class:`~exuloco.inputs.parameters.LocomotiveParameters` set, a friction
provider, a torque hook and a start speed into a :class:`LocomotiveModel` (the Exudyn system,
its simulation settings and the index maps), started in quasi-static equilibrium;
``run`` integrates it and returns numpy arrays. Everything is rebuilt from plain data: a model
is never pickled.

Axes and signs
--------------
Exudyn's 2-D items live in the x-y plane, so the paper's vertical z is Exudyn's y. x points
forward (direction of travel, towards axle 1), y up, pitch is the Exudyn rotation about z:
positive = nose up (the leading end rises). Exudyn coordinates are displacements from the
reference configuration, which is the Table 1 geometry *at rest under gravity* (every spring
carries its static preload there; see "Statics" below). Axles are numbered 1-6 from the leading
end; bogie 1 is the leading bogie (axles 1-3).

DOF map (``LocomotiveModel.dof_labels``; index = Exudyn ODE2 coordinate index)
--------------------------------------------------------------------------------
==========  ==========================================  ===================================
index       Exudyn coordinate                           paper DOF
==========  ==========================================  ===================================
0, 1, 2     car body NodeRigidBody2D x, y, phi          body x, z, pitch
3, 4, 5     bogie 1 NodeRigidBody2D x, y, phi           bogie 1 x, z, pitch
6, 7, 8     bogie 2 NodeRigidBody2D x, y, phi           bogie 2 x, z, pitch
9 ... 14    wheelset i Node1D + ObjectMass1D (along y)  wheelset i z (i = 1..6)
15 ... 20   wheelset i Node1D + ObjectRotationalMass1D  wheelset i rotation (Exudyn sign:
                                                        negative when rolling forward)
21          train Node1D + ObjectMass1D (along x)       not a locomotive DOF: the load mass
==========  ==========================================  ===================================

Indices 0-20 are exactly the paper's 21 mechanical DOF; index 21 is the lumped train.

Modelling choices where the paper is ambiguous (each also in ``LocomotiveModel.choices``)
-------------------------------------------------------------------------------------------
- Wheelset longitudinal motion: the wheelset rides with its bogie at the bogie point at the
  wheel centre, 1.0015 m below the bogie mass centre, so its mass adds ``m_w [[1, e], [e, e^2]]``
  to the bogie (x, pitch) block (an ``ObjectGenericODE2`` mass matrix on the bogie node,
  e = bogie CG height - wheel radius); its vertical motion is its own DOF; its weight acts on
  that DOF.
- Body-bogie ("primary", Zb1-2, ``body_bogie_stiffness``/``_damping``): one vertical
  spring-damper per bogie, at the bogie centre, between the bogie top and the body bottom.
  Pitch of the bogie relative to the body is therefore not restrained at this level.
- Longitudinal shear stiffness (Xb1-2, ``body_bogie_shear_stiffness``): one horizontal spring
  per bogie at the bogie centre, both ends at mid-height of the body-bogie gap (the plane of the
  body-bogie springs), so that its two forces are collinear.
- Traction rods: one horizontal spring-damper per bogie at ``traction_rod_height``, between
  the bogie centre and the body; ``traction_rod_damping`` is its rubber bushes' (the paper
  gives none).
- Bogie-wheelset ("secondary", Zw1-6): one vertical spring-damper per wheelset at the axle
  position, acting at the wheel-centre height of the bogie frame (axle box).
- Wheel-rail normal contact: ``contact_stiffness`` and ``rail_damping`` per wheelset (both
  wheels lumped), a coordinate spring-damper from ground to the wheelset's vertical coordinate
  whose symbolic user function never pulls: N = max(0, N0 - k z - d z'). ``linearize``
  switches the user function off while it differentiates (every wheel must be in contact,
  where the law is linear): Exudyn's numerical derivative of the min() law loses 1e-8 to
  round-off against the 219 kN preload. (A split into a linear connector plus a symbolic
  lift-off correction is exact too, but cost 1.5 s per 50 s simulated.)
- Tangential force: per axle 2 x Polach (``contact.polach_law``, written once, here built with
  ``exudyn.symbolic``) at half the axle's normal force, with Kalker's coefficient from the
  Hertz patch of that load (G a b c11 scales as Q^(2/3) because a, b scale as Q^(1/3) and the
  ellipse shape does not change). It acts through one ``ObjectConnectorCoordinateSpringDamperExt``
  between a ``MarkerBodiesRelativeTranslationCoordinate`` (ground to the bogie point at the
  wheel centre, along x) and the spin coordinate (factor0 = -1, factor1 = R): its velocity is
  v_x + R phi' = -(slip velocity), including the bogie pitch-rate term, and the force lands at
  the wheel centre. The motor torque T acts on the spin and its reaction +T on the bogie frame
  (the motor sits on the bogie): the bogie pitch moment of one axle is then F e + T = F (e + R)
  at steady rolling, the classical "force at rail height" lever counted once.
  Normal forces, speed and friction values reach the C++ law as named ``esym.Real`` values set
  in the pre-step function (a one-step lag).
- Creep uses the car-body longitudinal speed as vehicle speed V, floored at ``min_speed``
  (default 1 m/s, ``exuloco.defaults.DEFAULT_MIN_SPEED``) so that the law stays finite at standstill.
- Train: the load mass is a 1-D mass joined to the rear of the body at ``coupler_height`` by a
  stiff coupler spring (default 1e9 N/m, damping ratio about 0.2 against the locomotive:
  assumed, not in the paper); the load force acts on the load mass. The coupler force
  (= load force + load mass x acceleration) therefore acts on the body at coupler height, which
  is what decides the load transfer between the bogies (putting the load inertia at the body CG
  instead shifted about 11 kN per axle on a 21-DOF planning prototype of this model). Adding the
  load mass rigidly to the body would also add m_L (h_cg - h_c)^2 = 2.4e7 kg m^2 to the body
  pitch inertia, which a pinned coupler does not do; the spring avoids that at the cost of one
  extra (fast) DOF.
- Motor rotor inertia is in the wheelset's effective spin inertia (Table 1); the rotor's share of
  the bogie pitch rate is neglected.

Statics (``exuloco.locomotive.statics``)
----------------------------------------
The reference configuration carries the gravity preloads (offsets of every spring), so at rest
all coordinates start at zero. With traction (or a load force) the start is the quasi-static
state of the steadily accelerating train: acceleration a from the longitudinal balance
(sum of tangential forces - load force = (total + load mass) a, wheel spin inertia included),
tangential forces F_i = (T_i - J_w a (1 + s_i) / R) / R, creep s_i from the Polach law at the
current normal force (solved with ``brentq``), and the displacements from a Newton solve of
Exudyn's own ODE2 right-hand side with d'Alembert forces (so no settling transient at all).
"""

from __future__ import annotations

import contextlib
import io
import itertools
import math
import os
import sys
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from contact.friction import FrictionCondition
from contact.friction import condition as _condition
from contact.hertz import hertz_patch
from contact.polach import polach_law
from exuloco.inputs.parameters import LocomotiveParameters

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")

# Exudyn prints on import: stdout is data, and the NOTE answers our own setting above, so it
# is dropped; anything else it says goes to stderr
with contextlib.redirect_stdout(io.StringIO()) as _said:
    import exudyn as exu  # noqa: E402
for _line in _said.getvalue().splitlines():
    if _line.strip() and not _line.startswith("NOTE: EXUDYN_SUPPRESS_UI_WINDOW_OPEN"):
        print(_line, file=sys.stderr)
from exudyn.advancedUtilities import CreateSymbolicUserFunction  # noqa: E402
from exudyn.itemInterface import (  # noqa: E402
    LoadCoordinate,
    LoadMassProportional,
    MarkerBodiesRelativeTranslationCoordinate,
    MarkerBodyMass,
    MarkerBodyPosition,
    MarkerNodeCoordinate,
    Node1D,
    NodePointGround,
    NodeRigidBody2D,
    ObjectConnectorCartesianSpringDamper,
    ObjectConnectorCoordinateSpringDamper,
    ObjectConnectorCoordinateSpringDamperExt,
    ObjectGenericODE2,
    ObjectGround,
    ObjectMass1D,
    ObjectRigidBody2D,
    ObjectRotationalMass1D,
)

esym = exu.symbolic
_OVT = exu.OutputVariableType

N_LOCO_DOF = 21
from exuloco.defaults import AXLES, DEFAULT_MIN_SPEED, PAPER_LOAD_FORCE, PAPER_TRAIN_MASS  # noqa: E402

N_AXLES = AXLES  # the locomotive's wheelsets (exuloco.defaults)

#: Exudyn ODE2 index of each named coordinate (see the module docstring)
DOF_LABELS: tuple[str, ...] = (
    (
        "body_x",
        "body_z",
        "body_pitch",
        "bogie1_x",
        "bogie1_z",
        "bogie1_pitch",
        "bogie2_x",
        "bogie2_z",
        "bogie2_pitch",
    )
    + tuple(f"wheelset{i}_z" for i in range(1, 7))
    + tuple(f"wheelset{i}_rotation" for i in range(1, 7))
    + ("train_x",)
)
BODY = slice(0, 3)
BOGIE = (slice(3, 6), slice(6, 9))
WHEEL_Z = slice(9, 15)
WHEEL_SPIN = slice(15, 21)
TRAIN_X = 21
X_COORDS = (0, 3, 6, TRAIN_X)  # coordinates that move with the train

_ROT_X_TO_Y = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]  # Mass1D along global y
_model_ids = itertools.count()


class ModelDivergence(RuntimeError):
    """A run produced NaN or diverged; the message names the time and the quantity."""


# --------------------------------------------------------------------------------------------
# geometry as plain data
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Layout:
    """Heights and local attachment points derived from the parameters (metres, x forward)."""

    wheel_radius: float
    body_cg_height: float
    bogie_cg_height: float
    bogie_x: tuple[float, float]  # bogie centres relative to the body centre
    axle_x: tuple[float, ...]  # six axles relative to the body centre
    axle_offset: tuple[float, float, float]  # axles relative to their bogie centre
    wheel_centre_below_bogie: float  # e: bogie CG height - wheel radius
    body_bottom_local: float  # body bottom, relative to body CG (negative)
    bogie_top_local: float  # bogie top, relative to bogie CG
    shear_height: float  # absolute height of the shear springs
    rod_height: float
    coupler_height: float
    coupler_x_local: float  # rear end of the body, relative to the body centre

    @classmethod
    def from_parameters(cls, p: LocomotiveParameters) -> Layout:
        shear = 0.5 * (p.bogie_top_height + p.body_bottom_height)
        return cls(
            wheel_radius=p.wheel_radius,
            body_cg_height=p.body_cg_height,
            bogie_cg_height=p.bogie_cg_height,
            bogie_x=tuple(p.bogie_positions),
            axle_x=tuple(p.axle_positions),
            axle_offset=tuple(p.axle_offsets),
            wheel_centre_below_bogie=p.bogie_cg_height - p.wheel_radius,
            body_bottom_local=p.body_bottom_height - p.body_cg_height,
            bogie_top_local=p.bogie_top_height - p.bogie_cg_height,
            shear_height=shear,
            rod_height=p.traction_rod_height,
            coupler_height=p.coupler_height,
            coupler_x_local=-p.body_length / 2,
        )


def static_preloads(p: LocomotiveParameters) -> dict[str, float]:
    """Spring forces at rest under gravity [N]: body-bogie per bogie, bogie-wheelset and
    contact per wheelset (both wheels)."""
    g = p.gravity
    body_bogie = p.body_mass * g / 2
    bogie_wheelset = (body_bogie + p.bogie_mass * g) / 3
    contact = bogie_wheelset + p.wheelset_mass * g
    return {"body_bogie": body_bogie, "bogie_wheelset": bogie_wheelset, "contact": contact}


# --------------------------------------------------------------------------------------------
# friction and torque providers
# --------------------------------------------------------------------------------------------
def _constant_provider(conds):
    def provider(t, x):
        return conds

    provider.constant = True
    return provider


def _friction_provider(friction) -> Callable[[float, np.ndarray], tuple]:
    """Normalise ``friction`` into a callable (t, x_positions[6]) -> 6 FrictionConditions.

    Accepts a name or FrictionCondition (everywhere, always), a sequence of six of them (per
    axle), an object with a ``conditions(t, positions)`` method (``exuloco.inputs.scenario``
    schedules), or a callable (t, positions) returning six names or conditions.
    """
    if isinstance(friction, (str, FrictionCondition)):
        cond = (_condition(friction),) * N_AXLES
        return _constant_provider(cond)
    if hasattr(friction, "conditions") and callable(friction.conditions):
        func = friction.conditions
    elif callable(friction):
        func = friction
    else:
        conds = tuple(_condition(c) for c in friction)
        if len(conds) != N_AXLES:
            raise ValueError(
                f"friction: expected {N_AXLES} conditions (one per axle), got {len(conds)}"
            )
        return _constant_provider(conds)
    cache: dict = {}

    def provider(t, x):
        raw = tuple(func(t, x))
        hit = cache.get(raw)
        if hit is None:
            if len(raw) != N_AXLES:
                raise ValueError(
                    f"friction provider returned {len(raw)} conditions at t = {t} s;"
                    f" expected {N_AXLES}"
                )
            hit = tuple(_condition(c) for c in raw)
            if all(isinstance(c, str) for c in raw):  # names only: a bounded set to cache
                cache[raw] = hit
        return hit

    return provider


@dataclass
class ModelState:
    """What a torque hook sees once per step (axles 1-6, leading first)."""

    t: float
    speed: float  # car body longitudinal speed [m/s]
    angular_speed: np.ndarray  # wheel angular speed, positive rolling forward [rad/s]
    creep: np.ndarray  # longitudinal creep at the wheel centre [1]
    normal_force: np.ndarray  # axle normal force (both wheels) [N]
    position: np.ndarray  # axle position along the track [m]


def _torque_hook(torque):
    """(constant 6-vector or None, callable or None) from a number, 6 numbers or a callable."""
    if callable(torque):
        return None, torque
    values = np.broadcast_to(np.asarray(torque, dtype=float), (N_AXLES,)).copy()
    if not np.all(np.isfinite(values)):
        raise ValueError(f"torque must be finite, got {torque!r}")
    return values, None


# --------------------------------------------------------------------------------------------
# the model object
# --------------------------------------------------------------------------------------------
@dataclass
class LocomotiveModel:
    """An assembled Exudyn locomotive: the system, its settings and the index maps.

    Built by :func:`build_locomotive`; never pickled (rebuild it from the parameters).
    """

    params: LocomotiveParameters
    layout: Layout
    SC: object
    mbs: object
    settings: object
    dof_labels: tuple[str, ...]
    nodes: dict
    objects: dict
    markers: dict
    loads: dict
    variables: dict
    initial: dict
    choices: tuple[str, ...]
    coupler_stiffness: float
    coupler_damping: float
    min_speed: float
    load_force: float
    creep_stiffness_ref: tuple[float, float]  # (wheel load Q_ref [N], G a b c11 at Q_ref [N])
    resistance: object = None  # exuloco.inputs.scenario.TrainResistance or None
    grade: object = None  # exuloco.inputs.schedules.GradeProfile or None
    train_length: float = 760.0  # [m]
    stop_speed: float | None = None  # [m/s]
    _keep: list = field(default_factory=list, repr=False)
    _prestep: Callable | None = field(default=None, repr=False)
    _friction: Callable | None = field(default=None, repr=False)
    _torque_const: np.ndarray | None = field(default=None, repr=False)
    _torque_func: Callable | None = field(default=None, repr=False)
    _state_c: tuple = field(init=False, repr=False)  # constants of the state formula
    _static: bool = field(default=False, repr=False)  # torque held (the start is being solved)
    _record_every: int = field(default=1, repr=False)  # keep every n-th step (``run``)
    _inverse_step: float = field(default=1.0, repr=False)

    def __post_init__(self) -> None:
        p, lay = self.params, self.layout
        self._state_c = (
            p.wheel_radius,
            lay.wheel_centre_below_bogie,
            tuple(lay.axle_x),
            self.initial["contact_preload"],
            p.contact_stiffness,
            p.rail_damping,
        )

    @property
    def n_coordinates(self) -> int:
        return len(self.dof_labels)

    def state_from_coordinates(self, t, q, v) -> ModelState:
        """A :class:`ModelState` from ODE2 coordinates and velocities (lists or numpy arrays).

        Works on plain floats: it also runs once per step in the pre-step function, where six
        numbers per quantity make numpy's per-call overhead the larger cost.
        """
        q = q.tolist() if hasattr(q, "tolist") else q
        v = v.tolist() if hasattr(v, "tolist") else v
        R, e, (x1, x2, x3, x4, x5, x6), N0, kc, dc = self._state_c
        speed = v[0]
        vs = abs(speed) if abs(speed) > self.min_speed else self.min_speed
        omega = [-w for w in v[15:21]]
        vx1, vx2 = v[3] + e * v[5], v[6] + e * v[8]
        creep = [
            (R * omega[0] - vx1) / vs,
            (R * omega[1] - vx1) / vs,
            (R * omega[2] - vx1) / vs,
            (R * omega[3] - vx2) / vs,
            (R * omega[4] - vx2) / vs,
            (R * omega[5] - vx2) / vs,
        ]
        normal = [max(0.0, N0 - kc * z - dc * zd) for z, zd in zip(q[9:15], v[9:15])]
        b1, b2 = q[3], q[6]
        pos = [x1 + b1, x2 + b1, x3 + b1, x4 + b2, x5 + b2, x6 + b2]
        return ModelState(
            t, float(speed), np.array(omega), np.array(creep), np.array(normal), np.array(pos)
        )

    def apply_torque(self, torque) -> None:
        """Apply the wheel torques ``torque`` [N m, one per axle] from now on (the torque hook
        replaces them at the next step); used by the statics and to start a run."""
        self._apply_torque(torque)

    def current_state(self) -> ModelState:
        sd = self.mbs.systemData
        return self.state_from_coordinates(
            sd.GetTime(), np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())
        )


# --------------------------------------------------------------------------------------------
# builder
# --------------------------------------------------------------------------------------------
def _contact_force_uf(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
    """Contact spring-damper that never pulls; Exudyn applies -f to the wheelset coordinate."""
    return esym.min(stiffness * (displacement - offset) + damping * velocity, 0.0)


def _add_variable_load(mbs, marker, value, keep):
    """A LoadCoordinate whose value is the named symbolic ``value`` (set with ``SetValue``:
    0.7 us a call against 2.8 us for ``SetLoadParameter``)."""

    def load_uf(mbs, t, load):
        return value + 0.0 * load

    uf = CreateSymbolicUserFunction(mbs, load_uf, "loadUserFunction", itemTypeName="LoadCoordinate")
    keep.append(uf)
    return mbs.AddLoad(LoadCoordinate(markerNumber=marker, load=0.0, loadUserFunction=uf))


def creep_stiffness(wheel_load, Q_ref: float, C_ref: float):
    """Kalker's G a b c11 [N] at ``wheel_load`` [N] from its value ``C_ref`` at ``Q_ref``:
    a, b ~ Q^(1/3) and a/b (so c11) fixed give Q^(2/3). Floats, arrays or Exudyn symbolic."""
    return C_ref * (wheel_load * (1.0 / Q_ref)) ** (2.0 / 3.0)


def _make_creep_uf(var, Q_ref: float, C_ref: float):
    Q, V = var["Q"], var["V"]
    kA, kS, mu0, A, B = var["kA"], var["kS"], var["mu0"], var["A"], var["B"]
    C = creep_stiffness(Q, Q_ref, C_ref)  # of the current wheel load

    def creep_uf(
        mbs,
        t,
        itemNumber,
        displacement,
        velocity,
        stiffness,
        damping,
        offset,
        velocityOffset,
        dynamicFrictionForce,
        staticFrictionOffsetForce,
        exponentialDecayStatic,
        viscousFrictionFactor,
        frictionProportionalZone,
    ):
        # velocity = v_x + R phi' = -(slip velocity); Exudyn applies -f on x, -R f on the spin,
        # so f = -(axle tangential force) = 2 polach(Q, velocity / V) (the law is odd in creep)
        return 2 * polach_law(Q, velocity / V, V, kA, kS, mu0, A, B, C, math=esym)

    return creep_uf


def default_settings(step: float = 1e-3, end_time: float = 1.0):
    """Generalized-alpha with tuned Newton settings (Exudyn 1.13.6 documentation,
    SimulationSettings: timeIntegration.newton; the tolerance measured below); no solution file."""
    s = exu.SimulationSettings()
    s.solution.file.write = False
    s.solution.sensors.writePeriod = step
    s.timeIntegration.numberOfSteps = max(1, int(round(end_time / step)))
    s.timeIntegration.endTime = end_time
    s.timeIntegration.verboseMode = 0
    # 1e-4: against 1e-6 the phase statistics of dry-wet-dry move by under 1e-5 relative (the
    # 2 ms step's own error is 1e-4), with 1.3 instead of 2.3 Newton iterations per step
    s.timeIntegration.newton.relativeTolerance = 1e-4
    s.timeIntegration.newton.modifiedNewtonContractivity = 0.1
    s.timeIntegration.generalizedAlpha.spectralRadius = 0.9
    s.parallel.numberOfThreads = 1
    s.show.globalTimers = False
    s.show.statistics = False
    s.show.computationTime = False
    return s


def build_locomotive(
    params: LocomotiveParameters | None = None,
    friction="dry",
    torque=0.0,
    initial_speed: float = 12.5,
    *,
    load_force: float | None = None,
    load_mass: float | None = None,
    coupler_stiffness: float = 1e9,
    coupler_damping_ratio: float = 0.2,
    min_speed: float = DEFAULT_MIN_SPEED,
    equilibrium: bool = True,
    resistance=None,
    grade=None,
    train_length: float = 760.0,
    stop_speed: float | None = None,
    start_creep=None,
) -> LocomotiveModel:
    """Build the locomotive + train in Exudyn, started in quasi-static equilibrium.

    Parameters
    ----------
    params : LocomotiveParameters, optional
        The locomotive (default: the GT46Ace set).
    friction : str, FrictionCondition, sequence, schedule or callable
        A condition name / FrictionCondition, six of them (axles 1-6), an
        ``exuloco.inputs.scenario`` schedule (``.conditions(t, positions)``), or a callable
        (t, axle_positions[6]) -> six names or FrictionConditions; evaluated once per step.
    torque : float, sequence or callable
        Motor torque per axle at the wheel [N m], positive = traction: a number, six numbers,
        or a callable (t, ModelState) -> six torques, evaluated once per step (zero-order
        hold). The reaction acts on the bogie frame.
    initial_speed : float
        Start speed [m/s], >= 0.
    load_force : float, optional
        Train resistance [N] acting backwards on the load mass (default the paper's 480 kN,
        ``exuloco.defaults.PAPER_LOAD_FORCE``).
    load_mass : float, optional
        [kg] (default the paper's train, 4.5e6 kg, ``PAPER_TRAIN_MASS``).
    coupler_stiffness : float
        [N/m].
    coupler_damping_ratio : float
        Of the locomotive on the coupler [1].
    min_speed : float
        Floor of the vehicle speed in the creep definition [m/s]: below it the creep law is in
        slip-velocity form, s = w / min_speed (the documented low-speed regularisation,
        docs/CONTACT.md "Standstill").
    equilibrium : bool
        Start in the quasi-static state of the initial torque (else at the unstrained
        reference with zero creep).
    resistance : TrainResistance, optional
        Davis train resistance (``exuloco.inputs.scenario.TrainResistance``: a + b v + c v^2,
        regularised at standstill) on the load mass, or None.
    grade : GradeProfile, optional
        ``exuloco.inputs.schedules.GradeProfile`` or None: the locomotive's weight component
        at its centre's gradient on the body, the load's at the mean gradient over
        ``train_length`` [m] behind the coupler on the load mass.
    train_length : float
        Length of the trailing train [m] (see ``grade``).
    stop_speed : float, optional
        End the run after the step in which the car body reaches it [m/s] (None: run to the
        end time).
    start_creep : float or sequence, optional
        None, or a creep [1] (one or six): the initial torque of each axle is capped at what
        holds it at that creep at its start normal force (``initial["torque"]``), so a request
        beyond adhesion starts limited instead of being refused.
    """
    p = params if params is not None else LocomotiveParameters()
    if not (math.isfinite(initial_speed) and initial_speed >= 0):
        raise ValueError(f"initial_speed must be finite and >= 0 m/s, got {initial_speed!r}")
    F_load = PAPER_LOAD_FORCE if load_force is None else float(load_force)
    m_load = PAPER_TRAIN_MASS if load_mass is None else float(load_mass)
    if not (math.isfinite(F_load) and F_load >= 0):
        raise ValueError(f"load_force must be finite and >= 0 N, got {load_force!r}")
    if not (math.isfinite(m_load) and m_load > 0):
        raise ValueError(f"load_mass must be finite and > 0 kg, got {load_mass!r}")
    if not coupler_stiffness > 0:
        raise ValueError(f"coupler_stiffness must be > 0 N/m, got {coupler_stiffness!r}")
    if not min_speed > 0:
        raise ValueError(f"min_speed must be > 0 m/s, got {min_speed!r}")
    if stop_speed is not None and not (math.isfinite(stop_speed) and stop_speed > initial_speed):
        raise ValueError(
            f"stop_speed = {stop_speed!r} m/s must be finite and > initial_speed "
            f"= {initial_speed!r} m/s"
        )
    friction_of = _friction_provider(friction)
    torque_const, torque_func = _torque_hook(torque)

    lay = Layout.from_parameters(p)
    pre = static_preloads(p)
    R, e, g = p.wheel_radius, lay.wheel_centre_below_bogie, p.gravity
    mid = next(_model_ids)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    ground_node = mbs.AddNode(NodePointGround())
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))

    nodes, objects, markers, loads = {}, {}, {}, {}
    # --- nodes in the order of DOF_LABELS ------------------------------------------------
    nodes["body"] = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0, lay.body_cg_height, 0]))
    nodes["bogie"] = [
        mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[xb, lay.bogie_cg_height, 0]))
        for xb in lay.bogie_x
    ]
    nodes["wheel_z"] = [mbs.AddNode(Node1D(referenceCoordinates=[0.0])) for _ in range(N_AXLES)]
    nodes["wheel_spin"] = [mbs.AddNode(Node1D(referenceCoordinates=[0.0])) for _ in range(N_AXLES)]
    nodes["train"] = mbs.AddNode(Node1D(referenceCoordinates=[0.0]))

    objects["body"] = mbs.AddObject(
        ObjectRigidBody2D(nodeNumber=nodes["body"], mass=p.body_mass, inertia=p.body_pitch_inertia)
    )
    objects["bogie"] = [
        mbs.AddObject(
            ObjectRigidBody2D(nodeNumber=n, mass=p.bogie_mass, inertia=p.bogie_pitch_inertia)
        )
        for n in nodes["bogie"]
    ]
    # wheelsets ride longitudinally with their bogie, at the wheel centre (lever e below CG)
    mw3 = 3 * p.wheelset_mass
    objects["wheelset_x_mass"] = [
        mbs.AddObject(
            ObjectGenericODE2(
                nodeNumbers=[n],
                massMatrix=[[mw3, 0, mw3 * e], [0, 0, 0], [mw3 * e, 0, mw3 * e * e]],
            )
        )
        for n in nodes["bogie"]
    ]
    objects["wheel_z"] = [
        mbs.AddObject(
            ObjectMass1D(
                nodeNumber=n,
                mass=p.wheelset_mass,
                referencePosition=[x, R, 0],
                referenceRotation=_ROT_X_TO_Y,
            )
        )
        for n, x in zip(nodes["wheel_z"], lay.axle_x)
    ]
    objects["wheel_spin"] = [
        mbs.AddObject(ObjectRotationalMass1D(nodeNumber=n, inertia=p.wheelset_spin_inertia))
        for n in nodes["wheel_spin"]
    ]
    objects["train"] = mbs.AddObject(
        ObjectMass1D(
            nodeNumber=nodes["train"],
            mass=m_load,
            referencePosition=[lay.coupler_x_local, lay.coupler_height, 0],
        )
    )

    # --- gravity (the load mass runs on its own wheels: no gravity there) -----------------
    for ob in [objects["body"]] + objects["bogie"]:
        mk = mbs.AddMarker(MarkerBodyMass(bodyNumber=ob))
        mbs.AddLoad(LoadMassProportional(markerNumber=mk, loadVector=[0, -g, 0]))
    markers["wheel_z"] = [
        mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0)) for n in nodes["wheel_z"]
    ]
    for mk in markers["wheel_z"]:
        mbs.AddLoad(LoadCoordinate(markerNumber=mk, load=-p.wheelset_mass * g))

    def body_point(ob, x, y):
        return mbs.AddMarker(MarkerBodyPosition(bodyNumber=ob, localPosition=[x, y, 0]))

    # --- body-bogie: vertical spring-damper, traction rod, shear spring --------------------
    objects["body_bogie"], objects["traction_rod"], objects["shear"] = [], [], []
    gap = p.body_bogie_gap
    for xb, ob in zip(lay.bogie_x, objects["bogie"]):
        m0 = body_point(ob, 0.0, lay.bogie_top_local)
        m1 = body_point(objects["body"], xb, lay.body_bottom_local)
        # Exudyn: f = k (p1 - p0 - offset), applied -f on marker 1: preload pushes the body up
        objects["body_bogie"].append(
            mbs.AddObject(
                ObjectConnectorCartesianSpringDamper(
                    markerNumbers=[m0, m1],
                    stiffness=[0, p.body_bogie_stiffness, 0],
                    damping=[0, p.body_bogie_damping, 0],
                    offset=[0, gap + pre["body_bogie"] / p.body_bogie_stiffness, 0],
                )
            )
        )
        m0 = body_point(ob, 0.0, lay.rod_height - lay.bogie_cg_height)
        m1 = body_point(objects["body"], xb, lay.rod_height - lay.body_cg_height)
        objects["traction_rod"].append(
            mbs.AddObject(
                ObjectConnectorCartesianSpringDamper(
                    markerNumbers=[m0, m1],
                    stiffness=[p.traction_rod_stiffness, 0, 0],
                    damping=[p.traction_rod_damping, 0, 0],
                )
            )
        )
        m0 = body_point(ob, 0.0, lay.shear_height - lay.bogie_cg_height)
        m1 = body_point(objects["body"], xb, lay.shear_height - lay.body_cg_height)
        objects["shear"].append(
            mbs.AddObject(
                ObjectConnectorCartesianSpringDamper(
                    markerNumbers=[m0, m1], stiffness=[p.body_bogie_shear_stiffness, 0, 0]
                )
            )
        )

    # --- bogie-wheelset vertical spring-dampers, normal contact, creep, torques -----------
    objects["bogie_wheelset"], objects["contact"], objects["creep"] = [], [], []
    markers["spin"], markers["creep_x"], loads["motor"] = [], [], []
    variables = {"V": esym.Real(f"exuloco{mid}_V", max(initial_speed, min_speed))}
    keep = []
    Q_ref = pre["contact"] / 2
    C_ref = float(
        hertz_patch(
            Q_ref, R, p.rail_crown_radius, p.youngs_modulus, p.poisson_ratio
        ).creep_stiffness
    )
    contact_uf = CreateSymbolicUserFunction(
        mbs,
        _contact_force_uf,
        "springForceUserFunction",
        itemTypeName="ObjectConnectorCoordinateSpringDamper",
    )
    keep.append(contact_uf)
    for i in range(N_AXLES):
        k = i // 3
        ob, xa = objects["bogie"][k], lay.axle_offset[i % 3]
        m0 = body_point(ob, xa, -e)
        m1 = body_point(objects["wheel_z"][i], 0.0, 0.0)
        objects["bogie_wheelset"].append(
            mbs.AddObject(
                ObjectConnectorCartesianSpringDamper(
                    markerNumbers=[m1, m0],
                    stiffness=[0, p.bogie_wheelset_stiffness, 0],
                    damping=[0, p.bogie_wheelset_damping, 0],
                    offset=[
                        0,
                        (lay.bogie_cg_height - e - R)
                        + pre["bogie_wheelset"] / p.bogie_wheelset_stiffness,
                        0,
                    ],
                )
            )
        )
        contact_args = dict(
            markerNumbers=[m_ground, markers["wheel_z"][i]],
            stiffness=p.contact_stiffness,
            damping=p.rail_damping,
            offset=pre["contact"] / p.contact_stiffness,
        )
        objects["contact"].append(
            mbs.AddObject(
                ObjectConnectorCoordinateSpringDamper(
                    **contact_args, springForceUserFunction=contact_uf
                )
            )
        )
        cond = friction_of(0.0, np.asarray(lay.axle_x))[i]
        var = {
            "Q": esym.Real(f"exuloco{mid}_Q{i}", Q_ref),
            "V": variables["V"],
            "T": esym.Real(f"exuloco{mid}_T{i}", 0.0),
        }
        for name in ("kA", "kS", "mu0", "A", "B"):
            var[name] = esym.Real(f"exuloco{mid}_{name}{i}", getattr(cond, name))
        variables[i] = var
        mx = mbs.AddMarker(
            MarkerBodiesRelativeTranslationCoordinate(
                bodyNumbers=[ground, ob],
                localPosition0=[0, 0, 0],
                localPosition1=[xa, -e, 0],
                axis0=[1, 0, 0],
            )
        )
        ms = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes["wheel_spin"][i], coordinate=0))
        markers["creep_x"].append(mx)
        markers["spin"].append(ms)
        uf = CreateSymbolicUserFunction(
            mbs,
            _make_creep_uf(var, Q_ref, C_ref),
            "springForceUserFunction",
            itemTypeName="ObjectConnectorCoordinateSpringDamperExt",
        )
        keep.append(uf)
        objects["creep"].append(
            mbs.AddObject(
                ObjectConnectorCoordinateSpringDamperExt(
                    markerNumbers=[mx, ms], factor0=-1.0, factor1=R, springForceUserFunction=uf
                )
            )
        )
        loads["motor"].append(_add_variable_load(mbs, ms, var["T"], keep))
    markers["bogie_pitch"] = [
        mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=2)) for n in nodes["bogie"]
    ]
    variables["reaction"] = [esym.Real(f"exuloco{mid}_reaction{k}", 0.0) for k in range(2)]
    loads["motor_reaction"] = [
        _add_variable_load(mbs, mk, v, keep)
        for mk, v in zip(markers["bogie_pitch"], variables["reaction"])
    ]

    # --- train: coupler spring at coupler height, load force on the load mass --------------
    m_loco = p.total_mass
    m_eff = m_loco * m_load / (m_loco + m_load)
    coupler_damping = 2 * coupler_damping_ratio * math.sqrt(coupler_stiffness * m_eff)
    m0 = body_point(objects["body"], lay.coupler_x_local, lay.coupler_height - lay.body_cg_height)
    m1 = body_point(objects["train"], 0.0, 0.0)
    objects["coupler"] = mbs.AddObject(
        ObjectConnectorCartesianSpringDamper(
            markerNumbers=[m1, m0],
            stiffness=[coupler_stiffness, 0, 0],
            damping=[coupler_damping, 0, 0],
        )
    )
    markers["train"] = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes["train"], coordinate=0))
    loads["load_force"] = mbs.AddLoad(LoadCoordinate(markerNumber=markers["train"], load=-F_load))
    if resistance is not None:
        # Davis, on the train's speed, set once per step (a one-step lag): as a connector in
        # the implicit system its standstill slope a / v_s (4.5e6 N s/m) stayed in the one
        # Jacobian of the run and cost a second Newton iteration on every later step
        variables["resistance"] = esym.Real(f"exuloco{mid}_resistance", 0.0)
        loads["resistance"] = _add_variable_load(
            mbs, markers["train"], variables["resistance"], keep
        )
    if grade:  # weight components along the track, set once per step (they change slowly)
        variables["grade"] = [esym.Real(f"exuloco{mid}_grade{k}", 0.0) for k in range(2)]
        markers["body_x"] = mbs.AddMarker(
            MarkerNodeCoordinate(nodeNumber=nodes["body"], coordinate=0)
        )
        loads["grade"] = [
            _add_variable_load(mbs, mk, v, keep)
            for mk, v in zip((markers["body_x"], markers["train"]), variables["grade"])
        ]

    model = LocomotiveModel(
        params=p,
        layout=lay,
        SC=SC,
        mbs=mbs,
        settings=default_settings(),
        dof_labels=DOF_LABELS,
        nodes=nodes,
        objects=objects,
        markers=markers,
        loads=loads,
        variables=variables,
        initial={"contact_preload": pre["contact"]},
        choices=_CHOICES,
        coupler_stiffness=coupler_stiffness,
        coupler_damping=coupler_damping,
        min_speed=min_speed,
        load_force=F_load,
        creep_stiffness_ref=(Q_ref, C_ref),
        _keep=keep,
        resistance=resistance,
        grade=grade if grade else None,
        train_length=float(train_length),
        stop_speed=stop_speed,
        _friction=friction_of,
        _torque_const=torque_const,
        _torque_func=torque_func,
    )
    model.initial["load_mass"] = m_load
    mbs.Assemble()
    for i, n in enumerate(nodes["wheel_z"] + nodes["wheel_spin"]):
        assert mbs.GetNodeODE2Index(n) == 9 + i, "unexpected ODE2 ordering"
    assert mbs.GetNodeODE2Index(nodes["train"]) == TRAIN_X

    _install_prestep(model)
    from exuloco.locomotive.statics import _set_initial_state  # statics builds on this module

    _set_initial_state(model, initial_speed, equilibrium, start_creep)
    return model


_CHOICES = tuple(
    s.strip()
    for s in """
wheelset longitudinal mass rides with the bogie at the wheel centre (mass matrix on bogie x/pitch)
body-bogie vertical spring-damper: one per bogie at the bogie centre, bogie top to body bottom
shear stiffness Xb: one horizontal spring per bogie, both ends at mid-height of the body-bogie gap
traction rod: one horizontal spring-damper per bogie at traction_rod_height (its rubber bushes' damping)
bogie-wheelset spring-damper: one per axle at the axle position, wheel-centre height
normal contact: contact_stiffness + rail_damping per wheelset, never pulls (max(0, ...))
tangential force: 2 x Polach per axle at half the axle load, patch stiffness ~ Q^(2/3), at the wheel centre; motor reaction on the bogie
vehicle speed for creep: car body longitudinal speed, floored at min_speed
train: load mass as a 1-D mass on a stiff coupler spring at coupler_height; load force on the load mass
""".strip().splitlines()
)


# --------------------------------------------------------------------------------------------
# pre-step: push normal forces, patch stiffness, speed, friction and torque
# --------------------------------------------------------------------------------------------
def _install_prestep(model: LocomotiveModel) -> None:
    p, lay, mbs = model.params, model.layout, model.mbs
    sd = mbs.systemData
    var = model.variables
    Vvar = var["V"]
    Qvars = [var[i]["Q"] for i in range(N_AXLES)]
    fvars = [[var[i][n] for n in ("kA", "kS", "mu0", "A", "B")] for i in range(N_AXLES)]
    N0, kc, dc = model.initial["contact_preload"], p.contact_stiffness, p.rail_damping
    vmin = model.min_speed
    axle_x = list(lay.axle_x)
    friction_of = model._friction
    friction_constant = getattr(friction_of, "constant", False)
    torque_func = model._torque_func
    motor = [var[i]["T"] for i in range(N_AXLES)]
    reaction = var["reaction"]
    last = {"friction": None, "torque": None, "state": None}
    rng = range(N_AXLES)
    model._record = None  # type: ignore[attr-defined]
    stop_speed = model.stop_speed if model.stop_speed is not None else math.inf
    grade_forces = _grade_forces(model) if model.grade is not None else None
    grade_vars = var.get("grade")
    resistance = model.resistance
    resistance_var = var.get("resistance")

    def apply_friction(conds):
        if conds is last["friction"]:
            return
        for i, c in enumerate(conds):
            prev = None if last["friction"] is None else last["friction"][i]
            if c is not prev:
                for v, val in zip(fvars[i], (c.kA, c.kS, c.mu0, c.A, c.B)):
                    v.SetValue(val)
        last["friction"] = conds

    def apply_torque(tq):
        last["torque"] = tq
        t1, t2, t3, t4, t5, t6 = tq.tolist() if hasattr(tq, "tolist") else tq
        for var, value in zip(motor, (t1, t2, t3, t4, t5, t6)):
            var.SetValue(-value)
        reaction[0].SetValue(t1 + t2 + t3)
        reaction[1].SetValue(t4 + t5 + t6)

    def prestep(mbs_, t):
        q = sd.GetODE2Coordinates().tolist()
        v = sd.GetODE2Coordinates_t().tolist()
        speed = v[0]
        if speed != speed:
            raise ModelDivergence(f"NaN car body speed at t = {t:.6g} s")
        Vvar.SetValue(speed if speed > vmin else (vmin if speed > -vmin else -speed))
        for i in rng:
            n = N0 - kc * q[9 + i] - dc * v[9 + i]
            Qvars[i].SetValue(0.5 * n if n > 1e-3 else 5e-4)
        if not friction_constant:
            x1, x2 = q[3], q[6]
            apply_friction(
                friction_of(
                    t,
                    [
                        axle_x[0] + x1,
                        axle_x[1] + x1,
                        axle_x[2] + x1,
                        axle_x[3] + x2,
                        axle_x[4] + x2,
                        axle_x[5] + x2,
                    ],
                )
            )
        if torque_func is not None and not model._static:
            tq = np.asarray(torque_func(t, model.state_from_coordinates(t, q, v)), float)
            if tq.shape != (N_AXLES,) or not math.isfinite(float(tq.sum())):
                raise ModelDivergence(f"torque hook returned {tq!r} at t = {t:.6g} s")
            apply_torque(tq)
        if resistance is not None:
            resistance_var.SetValue(-resistance.force(v[TRAIN_X]))
        if grade_forces is not None:
            f_loco, f_train = grade_forces(q[0])
            grade_vars[0].SetValue(f_loco)
            grade_vars[1].SetValue(f_train)
        rec = model._record
        if rec is not None:
            if model._record_every == 1:
                rec.append((t, q, v, last["torque"]))
            else:  # every n-th step, with the previous step's state (the force's lagged load)
                if round(t * model._inverse_step) % model._record_every == 1:
                    rec.append((t, q, v, last["torque"], last["state"]))
                last["state"] = (q, v)
        return speed < stop_speed  # False ends the run after this step

    model._prestep = prestep
    model._prestep_state = lambda: last["state"]  # type: ignore[attr-defined]
    model._last_torque = lambda: last["torque"]  # type: ignore[attr-defined]
    model._apply_torque = apply_torque  # type: ignore[attr-defined]
    model._apply_friction = apply_friction  # type: ignore[attr-defined]
    mbs.SetPreStepUserFunction(prestep)
    apply_friction(friction_of(0.0, np.asarray(axle_x)))
    if model._torque_const is not None:
        apply_torque(model._torque_const)


def _grade_forces(model: LocomotiveModel) -> Callable[[float], tuple[float, float]]:
    """body x displacement [m] -> (force on the locomotive, on the load) [N] from the grade:
    -m g sin(theta), the locomotive at its centre's gradient, the load at the mean gradient
    over the train length behind the coupler. Track positions count from axle 1 at t = 0."""
    p, lay, profile = model.params, model.layout, model.grade
    g, m_loco, m_load = p.gravity, p.total_mass, model.initial["load_mass"]
    centre = -lay.axle_x[0]  # body CG, track coordinate at t = 0
    coupler = lay.coupler_x_local - lay.axle_x[0]
    length = model.train_length

    def sine(i):
        return i / math.sqrt(1.0 + i * i)

    def forces(body_x):
        x_c = coupler + body_x
        return (
            -m_loco * g * sine(profile.at(centre + body_x)),
            -m_load * g * sine(profile.mean(x_c - length, x_c)),
        )

    return forces


# --------------------------------------------------------------------------------------------
# run
# --------------------------------------------------------------------------------------------
def run(
    model: LocomotiveModel,
    end_time: float,
    step: float = 1e-3,
    *,
    spectral_radius: float | None = None,
    record_every: int = 1,
) -> dict:
    """Integrate the model from its initial state (generalized-alpha, tuned Newton).

    Returns a dict of numpy arrays, one row per step (t = 0 and t = end_time included), axles 1-6
    in columns: ``t``, ``q`` and ``v`` (all ODE2 coordinates and velocities, see ``dof_labels``),
    ``body``, ``bogie1``, ``bogie2`` (x, z, pitch displacements), ``speed`` (car body),
    ``train_speed``, ``normal_force`` (per axle, both wheels, as the contact law applies it),
    ``slip_velocity`` (at the wheel centre, positive in traction), ``creep``,
    ``tangential_force`` (per axle, positive = traction, as applied: from the normal force and
    speed of the previous step), ``angular_speed`` (positive rolling forward), ``wheelset_z``,
    ``torque`` (per axle, as applied), plus ``wall_time`` [s] of the solver.

    The state is recorded in the pre-step function (which fetches it anyway) rather than with
    Exudyn sensors: 45 sensors cost about 25 us per step, more than the pre-step itself.
    ``record_every`` = n keeps every n-th step (and the last): the memory of a long run then
    grows with end_time / (n step), the stored series, not with the steps integrated.
    Can be called once per model. Raises ModelDivergence naming the time and quantity on solver
    failure or NaN.
    """
    if isinstance(record_every, bool) or not isinstance(record_every, int) or record_every < 1:
        raise ValueError(f"record_every must be an integer >= 1, got {record_every!r}")
    model._record_every = record_every  # type: ignore[attr-defined]
    model._inverse_step = 1.0 / step  # type: ignore[attr-defined]
    if not (end_time > 0 and step > 0 and end_time >= step):
        raise ValueError(f"need end_time >= step > 0, got end_time={end_time!r}, step={step!r}")
    mbs = model.mbs
    res = model.resistance
    if res is not None:  # the explicit standstill slope a / v_s must stay stable over a step
        ratio = res.a * step / (res.standstill_speed * model.initial["load_mass"])
        if ratio > 1.0:
            raise ValueError(
                f"TrainResistance.standstill_speed = {res.standstill_speed:g} m/s is too small "
                f"for step = {step:g} s: a h / (v_s m_load) = {ratio:.3g} must be <= 1, so "
                f"v_s >= {res.a * step / model.initial['load_mass']:.3g} m/s"
            )
    if getattr(model, "_ran", False):
        raise RuntimeError("run(model) can be called once per model; build a new one")
    sd = mbs.systemData
    q0, v0 = model.initial["q"], model.initial["v"]
    for cfg in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
        sd.SetODE2Coordinates(list(q0), configuration=cfg)
        sd.SetODE2Coordinates_t(list(v0), configuration=cfg)
    s = default_settings(step, end_time)
    if spectral_radius is not None:
        s.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    model.settings = s
    model._ran = True  # type: ignore[attr-defined]
    record: list = []
    model._record = record  # type: ignore[attr-defined]
    t0 = _time.perf_counter()
    try:
        mbs.SolveDynamic(s, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    except Exception as err:
        q, v = np.asarray(sd.GetODE2Coordinates()), np.asarray(sd.GetODE2Coordinates_t())
        bad = [DOF_LABELS[i] for i in np.flatnonzero(~np.isfinite(np.concatenate([q, v]))) % 22]
        raise ModelDivergence(
            f"solver failed at t = {sd.GetTime():.6g} s"
            + (f" (non-finite {', '.join(bad[:4])})" if bad else "")
            + f": {err}"
        ) from err
    finally:
        model._record = None  # type: ignore[attr-defined]
    wall = _time.perf_counter() - t0
    # the pre-step function is called with the time at the end of the step it starts
    record = [(r[0] - step,) + tuple(r[1:]) for r in record]
    final = (
        sd.GetTime(),
        sd.GetODE2Coordinates().tolist(),
        sd.GetODE2Coordinates_t().tolist(),
        model._last_torque() if record else None,
    )
    if record_every > 1:
        final += (model._prestep_state(),)
    record.append(final)
    out = _results(model, record)
    out["wall_time"] = wall
    return out


def _results(model, record) -> dict:
    p, lay = model.params, model.layout
    t = np.array([r[0] for r in record])
    # the solver calls the pre-step once per step; keep the last call of each time
    keep = np.append(np.diff(t) > 0.5 * (t[-1] - t[0]) / max(len(t), 1) * 1e-3, True)
    t = t[keep]
    q = np.array([r[1] for r in record])[keep]
    v = np.array([r[2] for r in record])[keep]
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        row, col = np.argwhere(~np.isfinite(np.hstack([q, v])))[0]
        raise ModelDivergence(
            f"non-finite {DOF_LABELS[col % len(DOF_LABELS)]} at t = {t[row]:.6g} s"
        )
    R, e = p.wheel_radius, lay.wheel_centre_below_bogie
    N = np.maximum(
        0.0,
        model.initial["contact_preload"]
        - p.contact_stiffness * q[:, WHEEL_Z]
        - p.rail_damping * v[:, WHEEL_Z],
    )
    vc = np.repeat(np.column_stack([v[:, 3] + e * v[:, 5], v[:, 6] + e * v[:, 8]]), 3, axis=1)
    omega = -v[:, WHEEL_SPIN]
    slip = R * omega - vc
    V = np.maximum(np.abs(v[:, 0]), model.min_speed)
    # as applied: normal force and speed of the previous step (pre-step values)
    if len(record[0]) > 4:  # decimated: each row carries the previous step's state
        prev = [r[4] if r[4] is not None else (r[1], r[2]) for r in record]
        qp = np.array([state[0] for state in prev])[keep]
        vp = np.array([state[1] for state in prev])[keep]
        N_lag = np.maximum(
            0.0,
            model.initial["contact_preload"]
            - p.contact_stiffness * qp[:, WHEEL_Z]
            - p.rail_damping * vp[:, WHEEL_Z],
        )
        V_lag = np.maximum(np.abs(vp[:, 0]), model.min_speed)
    else:
        N_lag = np.vstack([N[:1], N[:-1]])
        V_lag = np.concatenate([V[:1], V[:-1]])
    Q = np.maximum(0.5 * N_lag, 5e-4)
    Q_ref, C_ref = model.creep_stiffness_ref
    C = creep_stiffness(Q, Q_ref, C_ref)
    x_axle = np.asarray(lay.axle_x)[None, :] + np.repeat(q[:, [3, 6]], 3, axis=1)
    # the few distinct conditions once, then gathered by index (not 5 x 6 getattr per row)
    distinct: dict = {}
    conds = [model._friction(t[j], x_axle[j]) for j in range(len(t))]
    index = np.array(
        [[distinct.setdefault(id(c), (len(distinct), c))[0] for c in row] for row in conds],
        dtype=np.intp,
    ).reshape(len(t), N_AXLES)
    table = [c for _, c in sorted(distinct.values(), key=lambda item: item[0])]
    fp = {
        name: np.array([getattr(c, name) for c in table])[index]
        for name in ("kA", "kS", "mu0", "A", "B")
    }
    Vl = V_lag[:, None]
    Ft = 2 * polach_law(Q, slip / Vl, Vl, fp["kA"], fp["kS"], fp["mu0"], fp["A"], fp["B"], C)
    out = {
        "t": t,
        "q": q,
        "v": v,
        "body": q[:, BODY],
        "bogie1": q[:, BOGIE[0]],
        "bogie2": q[:, BOGIE[1]],
        "speed": v[:, 0],
        "train_speed": v[:, TRAIN_X],
        "normal_force": N,
        "slip_velocity": slip,
        "creep": slip / V[:, None],
        "tangential_force": Ft,
        "angular_speed": omega,
        "wheelset_z": q[:, WHEEL_Z],
        "position": x_axle,
        "friction": np.array([c.name for c in table])[index],
    }
    torque = [r[3] for r in record]
    out["torque"] = np.array([np.zeros(N_AXLES) if tq is None else tq for tq in torque], float)[
        keep
    ]
    return out


# --------------------------------------------------------------------------------------------
# linearisation: moved to exuloco.locomotive.modal; re-exported here (lazily, modal imports this module)
# --------------------------------------------------------------------------------------------
#: the start's functions, moved to exuloco.locomotive.statics; re-exported here (lazily: statics imports
#: this module)
_STATICS = (
    "solve_creep",
    "_Residual",
    "_push_variables",
    "_quiet_settings",
    "_mass_matrix",
    "_axle_force",
)


def __getattr__(name):
    if name in ("linearize", "modes"):
        from exuloco.locomotive import modal

        return getattr(modal, name)
    if name in _STATICS:
        from exuloco.locomotive import statics

        return getattr(statics, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
