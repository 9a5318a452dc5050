"""``kernel``: compile a drive formula with numba, once, for floats and for arrays.

A drive's equations are written once, as module-level functions in numpy's ufunc style
(``np.minimum``, ``np.sqrt``, arithmetic; no Python objects). ``kernel`` compiles such a
function with ``numba.njit(cache=True)``: the class methods call it with arrays of any shape
(one column per axle), and the batch steppers of ``drives.compiled`` call it with floats, one
axle at a time, inside compiled loops, where the per-call cost of numpy (about 1 us an
operation on a row of six numbers) disappears. Compiled code is cached on disk beside the
module, so the first run compiles (a few seconds) and later runs load it.

numba refreshes a function's cache when the function's own file changes, not when a compiled
function it calls from another file does: an edit to ``series_motor.flux_constant`` would
leave ``dc_series.series_circuit_rates``' cached machine code, with the old formula inlined,
in use. So the first kernel of a package in a process compares a hash of the package's
source files (and numba's version) with the stamp kept in the cache folder; when they differ
it removes the cached kernels of the package's modules there and writes the new stamp. Any
edit in the package then costs one recompilation of its kernels (a few seconds), never a
stale result.

``NUMBA_DISABLE_JIT=1`` in the environment runs every kernel as plain Python (for a debugger).
"""

from __future__ import annotations

import hashlib
import inspect
import os
from pathlib import Path

import numba

#: (cache folder, package folder) pairs already checked in this process
_CHECKED: set = set()


def kernel(function):
    """The compiled version of ``function`` (``numba.njit(cache=True)``), its package's stale
    cached kernels removed first (``refresh_cache``)."""
    dispatcher = numba.njit(cache=True)(function)
    refresh_cache(dispatcher, function)
    return dispatcher


def sources_digest(package: Path) -> str:
    """A hash of the ``*.py`` files of folder ``package`` (names and bytes) and numba's
    version."""
    digest = hashlib.sha256(numba.__version__.encode())
    for path in sorted(Path(package).glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def refresh_cache(dispatcher, function) -> bool:
    """Remove the cached kernels of ``function``'s package from ``dispatcher``'s cache folder
    when the package's sources changed since they were cached; True if it removed them.
    Once per cache folder and package in a process; nothing without a disk cache
    (``NUMBA_DISABLE_JIT``) or where the folder cannot be written."""
    folder = getattr(getattr(dispatcher, "_cache", None), "_cache_path", None)
    if folder is None:
        return False
    package = Path(inspect.getfile(function)).resolve().parent
    key = (str(folder), str(package))
    if key in _CHECKED:
        return False
    _CHECKED.add(key)
    digest = sources_digest(package)
    stamp = Path(folder) / f"{package.name}.kernels-stamp"
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    modules = {path.stem for path in package.glob("*.py")}
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
        for path in Path(folder).iterdir():
            if path.suffix in (".nbi", ".nbc") and path.name.split(".")[0] in modules:
                path.unlink(missing_ok=True)
        temporary = stamp.with_name(f"{stamp.name}.{os.getpid()}")
        temporary.write_text(digest)
        os.replace(temporary, stamp)
    except OSError:
        return False  # an unwritable cache: numba itself then compiles in the process
    return True
