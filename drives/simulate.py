"""A fixed-step integrator for drive blocks with switched (discontinuous) right-hand sides.

Adaptive solvers stall on PWM edges; a fixed step well below the carrier period (e.g. 1/100
of it) resolves the switched voltages and costs a known number of evaluations.

Example
-------
>>> import numpy as np
>>> t, x = integrate_fixed_step(lambda t, x: -x, (0.0, 1.0), np.array([1.0]), 1e-2)
>>> round(float(x[-1, 0]), 6), len(t)
(0.367879, 101)
"""
from __future__ import annotations

from typing import Callable

import numpy as np


def integrate_fixed_step(fun: Callable, t_span: tuple[float, float], x0, dt: float,
                         method: str = "rk4") -> tuple[np.ndarray, np.ndarray]:
    """Integrate ``dx/dt = fun(t, x)`` with a fixed step.

    Parameters
    ----------
    fun : callable
        ``fun(t, x) -> dx/dt``.
    t_span : (float, float)
        Start and end time [s].
    x0 : array
        Initial state.
    dt : float
        Step [s]; the last step is shortened to land on the end time.
    method : {"rk4", "euler"}

    Returns
    -------
    t : ndarray, shape (n,)
    x : ndarray, shape (n, len(x0))
    """
    if method not in ("rk4", "euler"):
        raise ValueError(f"unknown method {method!r}; valid names: 'rk4', 'euler'")
    if not dt > 0:
        raise ValueError(f"dt = {dt!r} s is outside the allowed range (0, inf)")
    t0, t1 = t_span
    n = int(np.ceil((t1 - t0) / dt - 1e-9))
    times = np.minimum(t0 + dt * np.arange(n + 1), t1)
    out = np.empty((n + 1, len(x0)))
    x = out[0] = np.asarray(x0, dtype=float)
    for k in range(n):
        t, h = times[k], times[k + 1] - times[k]
        if method == "euler":
            x = x + h * fun(t, x)
        else:
            k1 = fun(t, x)
            k2 = fun(t + h / 2, x + h / 2 * k1)
            k3 = fun(t + h / 2, x + h / 2 * k2)
            k4 = fun(t + h, x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[k + 1] = x
    return times, out
