"""The locomotive's start: the quasi-static state of the steadily accelerating train.

``set_initial_state`` puts a built ``exuloco.locomotive.model.LocomotiveModel`` into the state of its
initial torque at its initial speed (the model docstring's "Statics"): the acceleration from
the longitudinal balance, each axle's creep from the Polach law at its normal force, and the
displacements from a Newton solve of Exudyn's own ODE2 right-hand side with d'Alembert forces.
With ``start_creep`` an axle whose torque its adhesion cannot hold is capped at that creep
(``_start_torque``: the load transfer from two light probes, then a continuation), so a start
beyond adhesion begins limited instead of being refused. Below the creep floor the law is in
slip-velocity form and a steady start keeps the slip velocity, not the creep.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from contact.friction import FrictionCondition
from contact.polach import polach_law
from exuloco.locomotive.model import (
    N_AXLES,
    WHEEL_SPIN,
    X_COORDS,
    LocomotiveModel,
    _grade_forces,
    creep_stiffness,
    exu,
)


def _axle_force(cond: FrictionCondition, axle_load: float, creep, speed, C):
    return 2 * polach_law(
        axle_load / 2, creep, speed, cond.kA, cond.kS, cond.mu0, cond.A, cond.B, C
    )


def solve_creep(
    cond: FrictionCondition, axle_load: float, force: float, speed: float, creep_stiffness: float
) -> float:
    """Creep at which 2 x Polach (half the axle load per wheel) gives the axle force ``force``.

    Raises ValueError naming the condition when the force exceeds the adhesion peak.
    """
    if force == 0:
        return 0.0
    sgn = 1.0 if force > 0 else -1.0
    target = abs(force)
    f = lambda s: float(_axle_force(cond, axle_load, s, speed, creep_stiffness)) - target
    grid = np.geomspace(1e-7, 1.0, 200)
    vals = [f(s) for s in grid]
    for j, val in enumerate(vals):
        if val >= 0:
            lo = grid[j - 1] if j else 0.0
            return sgn * brentq(f, lo, grid[j], xtol=1e-15, rtol=1e-14)
    raise ValueError(
        f"axle tangential force {force:.4g} N exceeds the adhesion peak of "
        f"condition {cond.name!r} at axle load {axle_load:.4g} N"
    )


def _guess_creep(cond, axle_load, force, speed, C) -> float:
    """``solve_creep`` at the static load as a first guess; a force beyond the static load's
    peak (an axle the load transfer loads) starts from the peak's creep instead."""
    try:
        return solve_creep(cond, axle_load, force, speed, C)
    except ValueError:
        return math.copysign(_rising_side_creep(cond, axle_load, speed, C, 1.0), force)


class _Residual:
    """Exudyn's ODE2 right-hand side f(q, q') at a given state (MainSolverStatic)."""

    def __init__(self, model):
        self.model = model
        self.solver = exu.MainSolverStatic()
        self.settings = _quiet_settings()

    def __call__(self, q, v):
        sd = self.model.mbs.systemData
        for cfg in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
            sd.SetODE2Coordinates(list(q), configuration=cfg)
            sd.SetODE2Coordinates_t(list(v), configuration=cfg)
        _push_variables(self.model, 0.0, q, v)
        self.solver.InitializeSolver(self.model.mbs, self.settings)
        self.solver.ComputeODE2RHS(self.model.mbs)
        r = np.array(self.solver.GetSystemResidual())[: len(q)]
        self.solver.FinalizeSolver(self.model.mbs, self.settings)
        return r


def _push_variables(model, t, q, v):
    """Set the named symbolic values (normal force, patch, speed, friction, torque) from a state."""
    model._prestep(model.mbs, t)


def _quiet_settings():
    s = exu.SimulationSettings()
    s.solution.file.write = False
    s.linearSolver.solverType = exu.LinearSolverType.EigenDense
    s.staticSolver.verboseMode = 0
    s.timeIntegration.verboseMode = 0
    return s


def _mass_matrix(model) -> np.ndarray:
    solver = exu.MainSolverStatic()
    s = _quiet_settings()
    solver.InitializeSolver(model.mbs, s)
    solver.ComputeMassMatrix(model.mbs)
    M = np.array(solver.GetSystemMassMatrix())
    solver.FinalizeSolver(model.mbs, s)
    return M


def _set_initial_state(
    model: LocomotiveModel, V0: float, equilibrium: bool, start_creep=None
) -> None:
    p, mbs = model.params, model.mbs
    sd = mbs.systemData
    n = model.n_coordinates
    R = p.wheel_radius
    q = np.zeros(n)
    v = np.zeros(n)
    for i in X_COORDS:
        v[i] = V0
    v[WHEEL_SPIN] = -V0 / R

    def store(q, v):
        sd.SetODE2Coordinates(list(q), configuration=exu.ConfigurationType.Initial)
        sd.SetODE2Coordinates_t(list(v), configuration=exu.ConfigurationType.Initial)
        sd.SetODE2Coordinates(list(q), configuration=exu.ConfigurationType.Current)
        sd.SetODE2Coordinates_t(list(v), configuration=exu.ConfigurationType.Current)

    store(q, v)
    info = {"acceleration": 0.0, "creep": np.zeros(N_AXLES), "residual": 0.0}
    torque0 = model._torque_const
    if torque0 is None:
        state = model.state_from_coordinates(0.0, q, v)
        torque0 = np.asarray(model._torque_func(0.0, state), float)
    torque0 = np.asarray(torque0, float).copy()
    requested = torque0.copy()
    model.apply_torque(torque0)
    model._static = True  # the hook is not asked again while the start is solved
    try:
        _push_variables(model, 0.0, q, v)
        loaded = model.load_force != 0 or model.resistance is not None or model.grade is not None
        if equilibrium and (np.any(torque0 != 0) or loaded):
            if start_creep is not None:
                torque0 = _start_torque(model, V0, torque0, start_creep, q, v)
                model.apply_torque(torque0)
            warm = model.initial.pop("warm", None)
            try:
                q, v, info = _quasi_static(model, V0, torque0, q, v, warm=warm)
            except ValueError as beyond:
                # Newton from the unstrained state can step across an adhesion peak at a high
                # effort (dry, 500 kN held at standstill) though the start is well inside it:
                # continue in the torque from half of it, each solve warm from the last; a
                # start that is beyond adhesion fails there too, and the full torque's message
                # (its axles, its torque) is the one to report
                try:
                    q, v, info = _continued(model, V0, torque0, q, v)
                except ValueError:
                    raise beyond from None
            info.pop("warm")
            store(q, v)
            _push_variables(model, 0.0, q, v)
    finally:
        model._static = False
    info["requested_torque"] = requested
    model.initial.update(
        q=q.copy(), v=v.copy(), torque=np.asarray(torque0, float).copy(), speed=V0, **info
    )


def _external_resistance(model, V0: float) -> float:
    """The train's resistance [N] at the start speed: the load force, the Davis resistance
    (moving: its static part at standstill, as the train breaks away) and the grade."""
    total = model.load_force
    if model.resistance is not None:
        r = model.resistance
        total += r.a + r.b * V0 + r.c * V0 * V0
    if model.grade is not None:
        total -= sum(_grade_forces(model)(0.0))
    return total


def _rising_side_creep(cond, axle_load, Vc, C, fraction=0.95) -> float:
    """The creep [1] on the rising side of the axle's adhesion curve where the force first
    reaches ``fraction`` of its peak (the start must stay on the rising side)."""
    grid = np.geomspace(1e-5, 1.0, 400)
    force = _axle_force(cond, axle_load, grid, Vc, C)
    k = int(np.argmax(force))
    j = int(np.argmax(force[: k + 1] >= fraction * force[k]))
    return float(grid[j])


def _start_torque(model, V0, torque, start_creep, q, v) -> np.ndarray:
    """Each axle's torque capped at what holds it at ``start_creep`` (or at 95 % of its peak,
    if that comes first) at its normal force in the quasi-static start.

    The normal forces depend on the capped traction (load transfer): they are taken as linear
    in the total traction from two light quasi-static solves (10 and 20 % of the request),
    the caps found by fixed point on that line, then checked with the full solve."""
    p = model.params
    R, J = p.wheel_radius, p.wheelset_spin_inertia
    limit = np.broadcast_to(np.asarray(start_creep, float), (N_AXLES,))
    if not np.all(np.isfinite(limit)) or np.any(limit <= 0):
        raise ValueError(f"start_creep must be > 0, got {start_creep!r}")
    conds = model._friction(0.0, np.asarray(model.layout.axle_x))
    Q_ref, C_ref = model.creep_stiffness_ref
    Vc = max(V0, model.min_speed)
    m_all = p.total_mass + model.initial["load_mass"]

    def hold(N):
        out = np.empty(N_AXLES)
        for i in range(N_AXLES):
            C = creep_stiffness(max(N[i], 1.0) / 2, Q_ref, C_ref)
            s = min(limit[i], _rising_side_creep(conds[i], N[i], Vc, C))
            out[i] = _axle_force(conds[i], N[i], s, Vc, C)
        return out

    # probes well inside every axle's adhesion at the static load: a quarter and a half of it
    base = np.minimum(torque, hold(np.full(N_AXLES, model.initial["contact_preload"])) * R)
    probes = []
    for share in (0.25, 0.5):
        model.apply_torque(share * base)
        qq, vv, info = _quasi_static(model, V0, share * base, q, v)
        probes.append(
            (share * np.sum(base) / R, model.state_from_coordinates(0.0, qq, vv).normal_force)
        )
    warm0 = info["warm"]
    (F1, N1), (F2, N2) = probes
    slope = (N2 - N1) / (F2 - F1) if F2 != F1 else np.zeros(N_AXLES)
    capped = torque.copy()
    for _ in range(50):
        N = np.maximum(N1 + slope * (np.sum(capped) / R - F1), 1.0)
        a = max(
            (np.sum(capped) / R - _external_resistance(model, V0)) / (m_all + N_AXLES * J / R**2),
            0.0,
        )
        new = np.minimum(torque, hold(N) * R + J * a / R)
        if np.allclose(new, capped, rtol=1e-9, atol=1e-6):
            break
        capped = 0.5 * (capped + new)  # damped: the load transfer feeds back
    model.initial["normal_guess"] = N
    for _ in range(5):  # the line is an approximation: back off until the full solve holds
        try:  # continuation from the half-load probe in four steps: Newton stays on the
            warm = warm0  # rising side of the flat low-speed curves
            for f in (0.25, 0.5, 0.75, 1.0):
                target = 0.5 * base + f * (capped - 0.5 * base)
                model.apply_torque(target)
                warm = _quasi_static(model, V0, target, q, v, warm=warm)[2]["warm"]
            model.initial["warm"] = warm
            return capped
        except ValueError:
            capped = np.where(capped < torque, 0.97 * capped, capped)
    return capped


#: the torque fractions of the continuation (``_continued``)
CONTINUATION = (0.5, 0.7, 0.85, 0.95, 1.0)


def _continued(model, V0, torque, q, v):
    """``_quasi_static`` at growing fractions of ``torque``, each warm-started from the last;
    a torque the adhesion cannot hold still raises at the step that cannot be solved."""
    warm = None
    try:
        for fraction in CONTINUATION:
            model.apply_torque(fraction * torque)
            qq, vv, info = _quasi_static(model, V0, fraction * torque, q, v, warm=warm)
            warm = info["warm"]
    finally:
        model.apply_torque(torque)
    return qq, vv, info


def _quasi_static(model, V0, torque, q, v, tol=1e-9, max_iter=30, warm=None):
    """Newton on Exudyn's own residual for the steadily accelerating train.

    Unknowns: all coordinates except the spins and the body x (the train's x is the reference),
    the six wheel spin rates, and the common acceleration a. Equations: M qdd(a, s) = f(q, q').
    """
    p = model.params
    R, J = p.wheel_radius, p.wheelset_spin_inertia
    n = model.n_coordinates
    M = _mass_matrix(model)[:n, :n]
    res = _Residual(model)
    spin = list(range(15, 21))
    pos_idx = [i for i in range(n) if i not in spin and i != 0]
    conds = model._friction(0.0, np.asarray(model.layout.axle_x))
    m_all = p.total_mass + model.initial["load_mass"]
    Q_ref, C_ref = model.creep_stiffness_ref
    Vc = max(V0, model.min_speed)
    # below min_speed the law is in slip-velocity form: a steady start keeps w, not the creep
    creep_rate = 1.0 if V0 >= model.min_speed else 0.0
    resist = _external_resistance(model, V0)

    # first guess from the longitudinal balance and the static axle load (or the load
    # transfer's estimate of a capped start, ``_start_torque``)
    a = (np.sum(torque) / R - resist) / (m_all + N_AXLES * J / R**2)
    N = np.asarray(
        model.initial.get("normal_guess", np.full(N_AXLES, model.initial["contact_preload"]))
    )
    s0 = np.zeros(N_AXLES)
    for _ in range(3):
        F = (torque - J * a * (1 + creep_rate * s0) / R) / R
        s = np.array(
            [
                _guess_creep(conds[i], N[i], F[i], Vc, creep_stiffness(N[i] / 2, Q_ref, C_ref))
                for i in range(N_AXLES)
            ]
        )
        a = (np.sum(torque) / R - resist) / (m_all + np.sum(J * (1 + creep_rate * s)) / R**2)
        s0 = s
    v = v.copy()
    v[spin] = -(V0 + s * Vc) / R

    def accel(a, s):
        qdd = np.zeros(n)
        for i in X_COORDS:
            qdd[i] = a
        qdd[spin] = -a * (1 + creep_rate * s) / R
        return qdd

    def unpack(z):
        qq = q.copy()
        qq[pos_idx] = z[: len(pos_idx)]
        vv = v.copy()
        vv[spin] = z[len(pos_idx) : len(pos_idx) + 6]
        return qq, vv, z[-1]

    def G(z):
        qq, vv, aa = unpack(z)
        ss = (-vv[spin] * R - V0) / max(V0, model.min_speed)
        return res(qq, vv) - M @ accel(aa, ss)

    z = np.concatenate([q[pos_idx], v[spin], [a]])
    if warm is not None:  # continuation: start from a neighbouring solution (q, v, a)
        v = warm[1].copy()
        z = np.concatenate([warm[0][pos_idx], warm[1][spin], [warm[2]]])
    scale = np.concatenate([np.full(len(pos_idx), 1e-6), np.full(6, 1e-6 * max(V0, 1) / R), [1e-6]])
    r = G(z)
    r_norm0 = np.linalg.norm(r)
    force_scale = p.total_mass * p.gravity
    Jac = None
    for it in range(max_iter):
        if np.linalg.norm(r) <= tol * force_scale:
            break
        if Jac is None or it % 4 == 0:
            Jac = np.empty((n, len(z)))
            for j in range(len(z)):
                dz = np.zeros(len(z))
                dz[j] = scale[j]
                Jac[:, j] = (G(z + dz) - G(z - dz)) / (2 * scale[j])
        try:
            dz = np.linalg.solve(Jac, r)
        except np.linalg.LinAlgError:  # an axle on a flat stretch of its curve
            dz = np.linalg.lstsq(Jac, r, rcond=None)[0]
        for _ in range(12):  # backtracking: a full step can jump across the adhesion peak
            z_new = z - dz
            r_new = G(z_new)
            if np.linalg.norm(r_new) < np.linalg.norm(r):
                break
            dz = 0.5 * dz
            Jac = None  # a step that needed damping: refresh the Jacobian
        z, r = z_new, r_new
    else:
        # a wheel whose torque no creep can balance at the normal force the load transfer
        # leaves it (at the last iterate): beyond its adhesion
        qq, vv, aa = unpack(z)
        normal = model.state_from_coordinates(0.0, qq, vv).normal_force
        beyond = []
        for i in range(N_AXLES):
            try:
                solve_creep(
                    conds[i],
                    normal[i],
                    (torque[i] - J * aa / R) / R,
                    Vc,
                    creep_stiffness(max(normal[i], 1.0) / 2, Q_ref, C_ref),
                )
            except ValueError:
                beyond.append(i)
        worst = int(np.argmax(np.abs(r)))
        if beyond or worst in spin:
            axles = beyond or [spin.index(worst)]
            names = (
                f"axle {axles[0] + 1}"
                if len(axles) == 1
                else "axles " + ", ".join(str(i + 1) for i in axles)
            )
            raise ValueError(
                f"quasi-static start: the initial torque {torque[axles[0]]:.4g} N m exceeds the "
                f"adhesion of {names} on {conds[axles[0]].name!r} rail at {V0:.4g} m/s "
                "(traction unloads the leading axle of each bogie); lower the torque or notch, "
                "or start faster"
            )
        raise RuntimeError(
            f"quasi-static start did not converge: residual {np.linalg.norm(r):.3g} N"
            f" (start {r_norm0:.3g} N)"
        )
    qq, vv, aa = unpack(z)
    creep = (-vv[spin] * R - V0) / max(V0, model.min_speed)
    # the Newton solve may land on the falling side of an adhesion curve: a start that needs
    # more creep than the peak of its axle's curve (at the solved normal force) is refused
    normal = model.state_from_coordinates(0.0, qq, vv).normal_force
    for i in range(N_AXLES):
        C = creep_stiffness(max(normal[i], 1.0) / 2, Q_ref, C_ref)
        peak = _rising_side_creep(conds[i], max(normal[i], 1.0), Vc, C, 1.0)
        if not abs(creep[i]) <= 1.02 * peak:
            raise ValueError(
                f"quasi-static start: axle {i + 1} would need creep {creep[i]:.4g} at "
                f"{V0:.4g} m/s on {conds[i].name!r} rail, beyond its adhesion peak at creep "
                f"{peak:.4g}: the initial torque is at or beyond the adhesion limit; lower the "
                "torque or notch"
            )
    return (
        qq,
        vv,
        {
            "acceleration": float(aa),
            "creep": creep,
            "warm": (qq, vv, float(aa)),
            "residual": float(np.linalg.norm(r)),
        },
    )
