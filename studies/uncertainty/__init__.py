"""The AC-against-DC verdicts with their uncertainty: Morris screening, then Sobol' indices.

``write_report(out)`` runs the study into ``out`` (its runs cached in ``out/morris`` and
``out/sobol``, a rerun resumes) and writes ``out/uncertainty_report.md`` with ``summary.json``,
``morris.png`` and ``sobol.png`` beside it: Morris screening over every assumed parameter the
headline runs read (the assumption register, ``exuloco.inputs.assumptions``), then Sobol'
indices on the most influential few, on Dask; the verdicts' bands and the assumptions that
decide them.

The package:

* :mod:`studies.uncertainty.analysis`: the computation (the factors, the cases, the runs'
  measures, :func:`~studies.uncertainty.analysis.analyse`, whose summary is what
  ``summary.json`` stores). It never imports the report.
* :mod:`studies.uncertainty.report`: the figures, ``numbers()`` (every number and table the
  report shows, as template fields) and ``render()``, which fills ``report.md.in`` (the prose,
  a :class:`string.Template`); also ``published_summary()`` and ``verdict()``, read by the
  wear and start studies.

Run: ``exuloco study uncertainty --out DIR [--quick]`` or
``python -m studies.uncertainty --out DIR [--quick]``
(``studies._uncertainty_report`` is the old name of the report module, kept as an alias).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from exuloco.io import write_text
from exuloco.sweeps.gsa import factor  # noqa: F401  (the tests read it through the package)
from studies import _template
from studies.uncertainty.analysis import (
    DEFAULT_BUDGET,
    DRIVES,
    DWD,
    DWD_DURATION,
    NOT_ACTING,
    NOT_SAMPLED,
    OUTPUTS,
    QUICK_BUDGET,
    QUICK_KEYS,
    START,
    STUDY_DRIVES,
    STUDY_RANGES,
    UNITS,
    WET_STEADY,
    WET_TO_DRY,
    Budget,
    _case_key,  # noqa: F401  (the tests read it through the package)
    _cases,  # noqa: F401
    _overrides,  # noqa: F401
    analyse,
    measure,
    outputs_of,
    run_design,
    screened_factors,
    unit_of,
)

#: the report's names the package re-exports, imported on first use (``__getattr__``): importing
#: the analysis through the package (the Dask workers' ``studies.uncertainty:measure``) leaves
#: the report unimported
_FROM_REPORT = ("published_summary", "verdict", "deciding", "DECIDING", "FLAT", "PUBLISHED")

__all__ = [
    "write_report",
    "render_summary",
    "main",
    "analyse",
    "run_design",
    "outputs_of",
    "screened_factors",
    "measure",
    "unit_of",
    "Budget",
    "DEFAULT_BUDGET",
    "QUICK_BUDGET",
    "QUICK_KEYS",
    "DRIVES",
    "DWD",
    "START",
    "DWD_DURATION",
    "WET_STEADY",
    "WET_TO_DRY",
    "NOT_SAMPLED",
    "NOT_ACTING",
    "STUDY_DRIVES",
    "STUDY_RANGES",
    "OUTPUTS",
    "UNITS",
    *_FROM_REPORT,
]


__getattr__ = _template.lazy_report(__name__, _FROM_REPORT)


def render_summary(summary: dict, out) -> Path:
    """``summary.json``, ``uncertainty_report.md`` and its figures into ``out``; return the
    report's path.

    Parameters
    ----------
    summary : the study's summary (:func:`~studies.uncertainty.analysis.analyse`)
    out : folder (created)
    """
    from studies.uncertainty.report import render

    out = Path(out)
    write_text(out / "summary.json", json.dumps(summary, indent=2, allow_nan=True) + "\n")
    return write_text(out / "uncertainty_report.md", render(summary, out))


def write_report(out, quick: bool = False, client=None, workers=None) -> Path:
    """Run the study into ``out`` (its runs cached in ``out/morris`` and ``out/sobol``) and
    write ``uncertainty_report.md``, its figures and ``summary.json``; return the report path.

    Parameters
    ----------
    out : folder (created)
    quick : the smoke-test budget (``QUICK_BUDGET``: two factors, about 3 minutes) instead of
        ``DEFAULT_BUDGET`` (about 20 minutes on 2 cores)
    client, workers : a Dask client to run on, or the number of workers of a local cluster
    """
    budget = QUICK_BUDGET if quick else DEFAULT_BUDGET
    summary = analyse(Path(out), budget, client=client, workers=workers)
    return render_summary(summary, out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m studies.uncertainty", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--out", required=True)
    parser.add_argument(
        "--quick", action="store_true", help="smoke-test budget: two factors, about 3 minutes"
    )
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)
    print(write_report(args.out, quick=args.quick, workers=args.workers))
    return 0
