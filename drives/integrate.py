"""One compiled fixed-step integrator for any power circuit: the circuit brings its rates.

A power circuit (``drives.circuits``) is one flat state vector ``x`` with a right-hand side
kernel ``rates(t, x, held, c, dx, torque)`` that writes the state derivatives into ``dx`` and
the motor torque of every axle into ``torque``, for the terms ``held`` over the step (the
inputs: commands, motor speeds) and the constants ``c`` (float arrays). ``step`` advances it
over one held-input step in ``substeps`` RK4 or forward-Euler sub-steps and returns the state
and each axle's step-mean torque (RK4: the stages' quadrature, as ``drives.compiled``).

The integrator is compiled once per rates kernel: ``stepper(rates)`` is ``step`` with the
kernel bound (``step`` is inlined into it, so the kernel is called directly). Passing the
kernel as an argument on every call would cost about 25 us a call in numba's typing of the
function argument. A new topology supplies its kernel; nothing here changes.

What is cached where
--------------------
* The rates kernels (``drives._kernel.kernel``): numba's on-disk cache, beside their module
  (``__pycache__``) or under ``NUMBA_CACHE_DIR``.
* The stepper of a kernel defined at module level in an importable module (the circuits'
  ``drives.dc_series.series_circuit_rates``, ``drives.ac_bogie.bogie_rates``): a small
  generated module (``stepper_source``) that imports ``step`` and the kernel and compiles
  ``run`` with ``numba.njit(cache=True)``, written once to ``cache_folder()``
  (``$NUMBA_CACHE_DIR/exuloco_steppers`` if set, else ``$XDG_CACHE_HOME/exuloco/steppers``,
  by default ``~/.cache/exuloco/steppers``); numba caches its machine code beside it
  (``__pycache__``) or under ``NUMBA_CACHE_DIR``. The first process compiles it (1.2-1.7 s
  for a circuit), later ones load it (0.02 s; ``benchmarks/bench_stepper_cache.py``). numba
  checks only the generated file for changes, not the functions it calls, so the file's name
  carries a hash (``stepper_module_name``) of the source files of ``step``, of the kernel and
  of every compiled function they call by name (transitively, ``dependency_files``), and of
  numba's, numpy's and Python's versions: an edit to any of them gives a new file, hence a new
  compilation, and the older files of the same kernel and checkout are removed.
* Any other kernel (a local function, as in the example, one of ``__main__``, numba
  disabled), or no writable folder: the stepper is compiled in the process, once (about
  1.5 s), and not stored.

numba's own cache refreshes a kernel when its own file changes, not when a compiled function
it calls in another file does; ``drives._kernel.kernel`` removes a package's cached kernels
when any of its source files changed (``refresh_cache``), so the kernels a new stepper links
are current.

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

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
import types

import numba
import numpy as np

METHODS = {"rk4": 0, "euler": 1}


@numba.njit(inline="always")
def step(rates, t, x, held, c, dt, substeps, method, axles):
    """(x at t + dt, step-mean torque per axle) for ``rates``; ``method`` 0 RK4, 1 Euler.

    Inlined into its callers (numba IR), so ``rates`` is called directly: a compiled function
    that passed a kernel on as a value would hold its address and could not be cached."""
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

#: the generated module (``stepper_source``); a change here changes every module's name
_TEMPLATE = '''\
"""Generated by drives.integrate.stepper for {module}.{name}; do not edit."""
import numba
from {step_module} import step
from {module} import {name} as rates


@numba.njit(cache=True)
def run(t, x, held, c, dt, substeps, method, axles):
    return step(rates, t, x, held, c, dt, substeps, method, axles)
'''


def stepper(rates):
    """``step`` with ``rates`` bound: ``run(t, x, held, c, dt, substeps, method, axles)``,
    made once per process and kernel; cached on disk where it can be (module docstring)."""
    run = _STEPPERS.get(rates)
    if run is None:
        run = disk_stepper(rates)
        if run is None:
            run = closure_stepper(rates)
        _STEPPERS[rates] = run
    return run


def closure_stepper(rates):
    """``step`` with ``rates`` bound in a closure, compiled in the process and not stored."""

    @numba.njit
    def run(t, x, held, c, dt, substeps, method, axles):
        return step(rates, t, x, held, c, dt, substeps, method, axles)

    return run


def cache_folder() -> str:
    """Where the generated stepper modules go: ``$NUMBA_CACHE_DIR/exuloco_steppers`` if numba
    has a cache directory, else ``$XDG_CACHE_HOME/exuloco/steppers`` (``~/.cache/...``)."""
    if numba.config.CACHE_DIR:
        return os.path.join(numba.config.CACHE_DIR, "exuloco_steppers")
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "exuloco", "steppers")


def importable(rates) -> tuple[str, str] | None:
    """(module, name) of a compiled kernel that ``from module import name`` gives back, else
    None (a local or ``__main__`` function, a plain Python one, numba disabled)."""
    py = getattr(rates, "py_func", None)
    if py is None or not hasattr(rates, "stats"):
        return None
    module, name = getattr(py, "__module__", None), py.__qualname__
    if not module or module == "__main__" or not name.isidentifier():
        return None
    loaded = sys.modules.get(module)
    if loaded is None or getattr(loaded, name, None) is not rates:
        return None
    return module, name


def stepper_source(module: str, name: str) -> str:
    """The source of the generated module binding the kernel ``module.name``."""
    return _TEMPLATE.format(module=module, name=name, step_module=__name__)


def _code_names(code) -> set:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _code_names(const)
    return names


def dependency_files(*functions) -> list[str]:
    """The source files of ``functions`` and of every compiled function they call by a global
    name, a module attribute or a closure variable, transitively (plain Python functions too
    if they are of the same top-level package), sorted."""

    def package(f):
        return (getattr(f, "__module__", None) or "").partition(".")[0]

    packages = {package(f) for f in functions}
    files, seen, todo = set(), set(), list(functions)
    while todo:
        f = todo.pop()
        py = getattr(f, "py_func", f)
        if not inspect.isfunction(py) or id(py) in seen:
            continue
        if f is py and package(py) not in packages:  # a plain function of another package
            continue
        seen.add(id(py))
        try:
            files.add(os.path.abspath(inspect.getfile(py)))
        except TypeError:
            continue
        names = _code_names(py.__code__)
        values = [py.__globals__.get(n) for n in names]
        for cell in py.__closure__ or ():
            try:
                values.append(cell.cell_contents)
            except ValueError:  # an empty cell
                pass
        for v in values:
            if isinstance(v, types.ModuleType):
                todo.extend(getattr(v, n, None) for n in names)
            elif v is not None and (hasattr(v, "py_func") or inspect.isfunction(v)):
                todo.append(v)
    return sorted(files)


def stepper_module_name(rates, source: str, files) -> str:
    """``stepper_<kernel>_<checkout>_<hash>``: ``<checkout>`` a hash of the kernel's file path
    (steppers of two checkouts do not replace each other), ``<hash>`` of ``source``, the
    contents of ``files`` and numba's, numpy's and Python's versions."""
    digest = hashlib.sha256()
    for part in (source, numba.__version__, np.__version__, sys.version):
        digest.update(part.encode() + b"\0")
    for path in files:
        with open(path, "rb") as f:
            digest.update(f.read() + b"\0")
    where = hashlib.sha256(os.path.abspath(inspect.getfile(rates.py_func)).encode())
    return f"stepper_{rates.py_func.__name__}_{where.hexdigest()[:8]}_{digest.hexdigest()[:20]}"


def _write_once(path: str, text: str) -> None:
    """``text`` into ``path`` unless already there, atomically (a temporary file renamed)."""
    try:
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                return
    except FileNotFoundError:
        pass
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), prefix=".tmp-", suffix=".py")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, 0o644)  # mkstemp's 0o600 otherwise
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _remove_older(folder: str, name: str, numba_cache: str | None) -> None:
    """Remove the generated modules of the same kernel and checkout as ``name`` but another
    hash, and their bytecode and numba cache files."""
    prefix = name[: name.rindex("_") + 1]
    try:
        old = [
            f[:-3]
            for f in os.listdir(folder)
            if f.startswith(prefix) and f.endswith(".py") and f[:-3] != name
        ]
    except OSError:
        return
    places = [os.path.join(folder, "__pycache__")] + ([numba_cache] if numba_cache else [])
    for module in old:
        doomed = [os.path.join(folder, module + ".py")]
        for place in places:
            try:
                doomed += [
                    os.path.join(place, f) for f in os.listdir(place) if f.startswith(module + ".")
                ]
            except OSError:
                pass
        for path in doomed:
            try:
                os.unlink(path)
            except OSError:
                pass


def disk_stepper(rates, folder: str | None = None):
    """The stepper of ``rates`` from a generated module in ``folder`` (``cache_folder()``)
    compiled with ``cache=True``, or None if ``rates`` is not importable by module and name or
    the module cannot be written or loaded."""
    where = importable(rates)
    if where is None:
        return None
    folder = cache_folder() if folder is None else folder
    try:
        source = stepper_source(*where)
        name = stepper_module_name(rates, source, dependency_files(step, rates))
        path = os.path.join(folder, name + ".py")
        os.makedirs(folder, exist_ok=True)
        _write_once(path, source)
        module = sys.modules.get(name)
        if getattr(module, "__file__", None) != path:  # (another folder's: a test's)
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            sys.modules[name] = module  # numba imports it by name to load its cache
        run = module.run
    except Exception:  # an unwritable folder, no numba cache locator: compile in the process
        return None
    _remove_older(folder, name, run.stats.cache_path)
    return run


def check_method(method: str) -> int:
    """The integer code of ``method`` ("rk4" or "euler"), or ValueError naming the choices."""
    if method not in METHODS:
        raise ValueError(
            f"method = {method!r}; valid names: " + ", ".join(repr(k) for k in METHODS)
        )
    return METHODS[method]
