"""One compiled fixed-step integrator for any power circuit: the circuit brings its rates.

A power circuit (``drives.circuits``) is one flat state vector ``x`` with a right-hand side
kernel ``rates(t, x, held, c, dx, torque)`` that writes the state derivatives into ``dx`` and
the motor torque of every axle into ``torque``, for the terms ``held`` over the step (the
inputs: commands, motor speeds) and the constants ``c`` (float arrays). ``step`` advances it
over one held-input step in ``substeps`` RK4 or forward-Euler sub-steps and returns the state
and each axle's step-mean torque (RK4: the stages' quadrature, as ``drives.compiled``).

The integrator is compiled once per rates kernel (``stepper(rates)``: a compiled function with
the kernel bound, made once per process, about 0.5 s; the rates kernels themselves are cached
on disk). Passing the kernel as an argument on every call would cost about 25 us a call in
numba's typing of the function argument. A new topology supplies its kernel; nothing here
changes.

Example
-------
>>> import numba, numpy as np
>>> @numba.njit
... def decay(t, x, held, c, dx, torque):
...     dx[0] = -c[0] * x[0]
...     torque[0] = x[0]
>>> run = stepper(decay)
>>> x, mean = run(0.0, np.array([1.0]), np.zeros(0), np.array([2.0]), 1.0, 100, 0, 1)
>>> round(float(x[0]), 6), round(float(mean[0]), 6)   # e^-2, (1 - e^-2)/2
(0.135335, 0.432332)
"""
from __future__ import annotations

import numba
import numpy as np

METHODS = {"rk4": 0, "euler": 1}


@numba.njit
def step(rates, t, x, held, c, dt, substeps, method, axles):
    """(x at t + dt, step-mean torque per axle) for ``rates``; ``method`` 0 RK4, 1 Euler."""
    m = x.shape[0]
    xa = x.copy()
    y = np.empty(m)
    k1, k2, k3, k4 = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    q1, q2, q3, q4 = np.empty(axles), np.empty(axles), np.empty(axles), np.empty(axles)
    mean = np.zeros(axles)
    h = dt / substeps
    for k in range(substeps):
        tk = t + k * h
        rates(tk, xa, held, c, k1, q1)
        if method == 1:
            for i in range(m):
                xa[i] += h * k1[i]
            for a in range(axles):
                mean[a] += q1[a]
            continue
        for i in range(m):
            y[i] = xa[i] + 0.5 * h * k1[i]
        rates(tk + 0.5 * h, y, held, c, k2, q2)
        for i in range(m):
            y[i] = xa[i] + 0.5 * h * k2[i]
        rates(tk + 0.5 * h, y, held, c, k3, q3)
        for i in range(m):
            y[i] = xa[i] + h * k3[i]
        rates(tk + h, y, held, c, k4, q4)
        for i in range(m):
            xa[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        for a in range(axles):
            mean[a] += (q1[a] + 2.0 * (q2[a] + q3[a]) + q4[a]) / 6.0
    for a in range(axles):
        mean[a] /= substeps
    return xa, mean


_STEPPERS: dict = {}


def stepper(rates):
    """``step`` with ``rates`` bound: ``run(t, x, held, c, dt, substeps, method, axles)``,
    compiled once per process and kernel."""
    if rates not in _STEPPERS:
        @numba.njit
        def run(t, x, held, c, dt, substeps, method, axles):
            return step(rates, t, x, held, c, dt, substeps, method, axles)
        _STEPPERS[rates] = run
    return _STEPPERS[rates]


def check_method(method: str) -> int:
    """The integer code of ``method`` ("rk4" or "euler"), or ValueError naming the choices."""
    if method not in METHODS:
        raise ValueError(f"method = {method!r}; valid names: "
                         + ", ".join(repr(k) for k in METHODS))
    return METHODS[method]
