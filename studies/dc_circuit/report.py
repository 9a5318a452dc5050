"""The DC-circuit study's report: the sweep's table, the creep figure and the reading of it
(:mod:`studies.dc_circuit`).

Template format
---------------
The prose is ``report.md.in`` beside this module (installed as package data, loaded with
``importlib.resources``), in Python's :class:`string.Template` syntax: ``$name`` or ``${name}``
is a field (use the braces when a letter, digit or ``_`` follows), ``$$`` is a literal ``$``.

* The template holds all fixed prose.
* :func:`numbers` computes every field from the rows and the AC reference
  (:func:`~studies.dc_circuit.analysis.run_cases`) and the study's wall time, as a string:
  each number already formatted and the table rendered.
* :func:`fill` substitutes them with ``Template.substitute`` (a field the dict lacks is a
  ``KeyError``); ``tests/studies/test_dc_circuit_report_template.py`` also checks that no
  computed field is left unused.

:func:`render` is ``fig_creep`` -> ``numbers`` -> ``fill``. The study stores no rows beside
its report, so a published report renders only from a run.
"""

from __future__ import annotations

import time
from pathlib import Path
from string import Template

import matplotlib.pyplot as plt
import numpy as np

from exuloco.plotting.figures import save_figure
from studies import _template
from studies.dc_circuit.analysis import SCENARIO

#: the template's file name inside the package ``studies.dc_circuit``
TEMPLATE = _template.TEMPLATE

#: the creep figure's file name (beside the report; the template links it)
FIGURE = "dc_circuit_creep.png"

#: a settling time the run never reaches
NOT_SETTLED = "not within the run"

#: AC / DC wet-steady traction within this of 1 in every case reads as "the same"
SAME_TRACTION = 1e-3

#: the reading's wordings: the circuits' traction differs ("differs"), or the wet rail holds
#: the whole request on every axle in every case ("same")
NOTES = {
    "differs": (
        "across the plausible ranges AC (an inverter per axle, its request shared by axle "
        "load) pulls {gain_low} % to {gain_high} % more than the DC circuit in the wet steady "
        "phase and wears {wear_low}-{wear_high} of its rail. The series motors' natural "
        "stiffness and the current regulation redistribute the current from the slipping "
        "leading axles to the others; one excitation for six motors cannot share the request "
        "by load, and that, not the motors, sets the difference."
    ),
    "same": (
        "in every case AC (an inverter per axle, its request shared by axle load) and the DC "
        "circuit pull the same wet-steady traction (AC / DC within {within} %): "
        "the wet rail holds the whole notch-8 request on every axle, no axle's creep above "
        "{creep_max} % (30-50 s) against the controller's {threshold} % threshold, so no "
        "parameter of the circuit moves the traction. AC wears {wear_low}-{wear_high} of the "
        "DC circuit's rail for the same force: each circuit puts its torque on other axles "
        "(AC by axle load, the series motors by their characteristic), and the wear rate is "
        "not linear in creep. The verdict hangs on how far the leading axles unload, set by "
        "the assumed traction-rod height (`traction_rod_height`, {rod} m, plausible "
        "{rod_low}-{rod_high} m: docs/ASSUMPTIONS.md). Over that range it does not move the "
        "wet-traction ratio (its Sobol' indices 0.00, docs/reports/uncertainty); above it, "
        "with the rod at the bogie frame's mass centre ({high_rod} m, the `gt46ace-high-rod` "
        "set, docs/LOCOMOTIVES.md), the series circuit's leading axles reach the threshold "
        "and the circuits part."
    ),
}


def fig_creep(rows: list, out: Path) -> Path:
    """The leading axle of the rear bogie's creep over time, one line per case with the
    designed controller."""
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for row in (r for r in rows if r["gains"] is None):  # the designed controller's runs
        ax.plot(
            row["t"],
            row["creep4"] * 100,
            lw=1 if row["label"] != "defaults" else 2,
            label=row["label"],
        )
    ax.axhline(4.0, color="0.3", ls="--", lw=0.8)
    ax.set_xlim(8, 30)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("creep, axle 4 [%]")
    ax.set_title(
        "dc-series, dry -> Polach wet at 10 s: the leading axle of the rear bogie", fontsize=10
    )
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, Path(out) / FIGURE)


def _seconds(v: float) -> str:
    return NOT_SETTLED if not np.isfinite(v) else f"{v:.1f} s"


def _row(r: dict, ac: dict) -> str:
    """One case's table row."""
    settle = NOT_SETTLED if not np.isfinite(r["settle"]) else f"{r['settle']:.1f}"
    overrides = ", ".join(f"{k} = {v:.4g}" for k, v in r["params"].items()) or "-"
    g = r["gains"]
    ctl = (
        "designed (defaults)"
        if g is None
        else f"re-designed: kp {g['kp']:.3g}, ki {g['ki']:.3g} /s, {g['crossover']:.2g} rad/s"
    )
    return (
        f"| {r['label']} | {overrides} | {ctl} | {r['traction'] / 1e3:.1f} | "
        f"{ac['traction'] / r['traction']:.3f} | {r['wear_mass'] * 1e3:.1f} | "
        f"{ac['wear_mass'] / r['wear_mass']:.3f} | {settle} | "
        f"{r['hunt_hz']:.2f} | {100 * r['creep_min_leading']:.2f}-"
        f"{100 * r['creep_max']:.2f} |"
    )


def numbers(rows: list, ac: dict, wall: float = float("nan")) -> dict[str, str]:
    """Every field of the template, formatted.

    Parameters
    ----------
    rows : the cases' rows (:func:`~studies.dc_circuit.analysis.run_cases`; the traces are
        not read)
    ac : the AC reference (traction [N], wear_mass [kg], settle [s])
    wall : the study's wall time [s]
    """
    from exuloco.inputs.parameters import LocomotiveParameters

    gains = [ac["traction"] / r["traction"] - 1 for r in rows]
    wear = [ac["wear_mass"] / r["wear_mass"] for r in rows]
    spread = {
        "gain_low": f"{100 * min(gains):+.1f}",
        "gain_high": f"{100 * max(gains):+.1f}",
        "wear_low": f"{min(wear):.3f}",
        "wear_high": f"{max(wear):.3f}",
    }
    same = max(abs(g) for g in gains) < SAME_TRACTION
    reading = NOTES["same" if same else "differs"].format(
        **spread,
        within=f"{100 * SAME_TRACTION:.1f}",
        **_template.rod_heights(),
        creep_max=f"{100 * max(r['creep_max'] for r in rows):.2f}",
        threshold=f"{100 * LocomotiveParameters().creep_threshold:.2f}",
    )
    settle = [r["settle"] for r in rows if r["gains"] is None]
    settle_re = [r["settle"] for r in rows if r["gains"] is not None]
    return {
        "wall": f"{wall:.0f}",
        "scenario": SCENARIO,
        "ac_traction": f"{ac['traction'] / 1e3:.1f}",
        "ac_wear_mass": f"{ac['wear_mass'] * 1e3:.1f}",
        "ac_settle": f"{ac['settle']:.1f}",
        "table_rows": "\n".join(_row(r, ac) for r in rows),
        "figure": FIGURE,
        "reading": reading,
        "settle_low": _seconds(min(settle)),
        "settle_high": _seconds(max(settle)),
        "settle_redesigned_low": _seconds(min(settle_re)),
        "settle_redesigned_high": _seconds(max(settle_re)),
    }


def template() -> Template:
    """The report's prose with its fields (``report.md.in`` of the package)."""
    return _template.load("studies.dc_circuit")


def fill(fields: dict) -> str:
    """The template with ``fields`` substituted (KeyError when one is missing)."""
    return _template.fill("studies.dc_circuit", fields)


def render(rows: list, ac: dict, out: Path, started: float | None = None) -> str:
    """Write the creep figure into ``out`` (created) and return the report's Markdown
    (``dc_circuit_report.md``, written beside it by the caller).

    Parameters
    ----------
    rows, ac : :func:`numbers`'s, the rows with their traces
    out : folder
    started : the study's ``time.perf_counter()`` at its start: the wall time is taken after
        the figure (None: not known)
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fig_creep(rows, out)
    wall = float("nan") if started is None else time.perf_counter() - started
    return fill(numbers(rows, ac, wall))
