"""numba's disk cache of ``drives._kernel.kernel`` never serves a kernel compiled against an
older version of a function it calls from another file of its package: the exact failure mode
(a callee edited, the caller's file untouched) is run end to end in fresh processes."""

import json
import subprocess
import sys
import textwrap
import uuid
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _package(tmp_path: Path, value: float) -> str:
    """A package whose kernel ``caller.twice`` calls ``callee.value`` from another file."""
    name = "kernel_pkg_" + uuid.uuid4().hex[:8]
    pkg = tmp_path / name
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "callee.py").write_text(
        textwrap.dedent(f"""\
        from drives._kernel import kernel

        @kernel
        def value(x):
            return {value!r} + 0.0 * x
        """)
    )
    (pkg / "caller.py").write_text(
        textwrap.dedent(f"""\
        from drives._kernel import kernel
        from {name}.callee import value

        @kernel
        def twice(x):
            return 2.0 * value(x)
        """)
    )
    return name


def _run(name: str, tmp_path: Path) -> dict:
    code = (
        f"import json; from {name}.caller import twice; "
        "print(json.dumps({'y': twice(1.0), "
        "'hits': sum(twice.stats.cache_hits.values())}))"
    )
    env = {
        "NUMBA_CACHE_DIR": str(tmp_path / "numba"),
        "PYTHONPATH": f"{tmp_path}:{ROOT}",
        "PATH": "/usr/bin:/bin",
    }
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_an_edited_callee_recompiles_its_callers(tmp_path):
    name = _package(tmp_path, 1.0)
    assert _run(name, tmp_path) == {"y": 2.0, "hits": 0}
    assert _run(name, tmp_path) == {"y": 2.0, "hits": 1}  # untouched: loaded from the cache
    callee = tmp_path / name / "callee.py"
    callee.write_text(callee.read_text().replace("return 1.0", "return 5.0"))
    # numba alone would load twice's cache here (its own file unchanged) and print 2.0
    assert _run(name, tmp_path) == {"y": 10.0, "hits": 0}
    assert _run(name, tmp_path) == {"y": 10.0, "hits": 1}
