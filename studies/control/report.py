"""The control study's report: the runs' table, the traction-against-wear plane over the
set-point fronts, the wet window's table, the findings, and the wear-aware weight swept with
its equal-traction search (:mod:`studies.control`).

Template format
---------------
The prose is ``report.md.in`` beside this module (installed as package data, loaded with
``importlib.resources``), in Python's :class:`string.Template` syntax: ``$name`` or ``${name}``
is a field (use the braces when a letter, digit or ``_`` follows), ``$$`` is a literal ``$``.

* The template holds all fixed prose.
* :func:`numbers` computes every field from the runs (``analysis.run_cases``' rows, placed on
  their fronts by ``analysis.place_on_fronts``), the weight sweep (``analysis.weight_front``)
  and the wall times: each number formatted, each table rendered, and each sentence that
  depends on them already chosen (``quick``, ``findings``, ``saved``, ``gained``; their fixed
  wordings in :data:`NOTES` here, the findings' in :func:`findings`, whose sentences follow
  the numbers).
* :func:`fill` substitutes them with ``Template.substitute`` (a field the dict lacks is a
  ``KeyError``); ``tests/studies/test_control_report_template.py`` also checks that no
  computed field is left unused.

:func:`render` is ``figures`` -> ``numbers`` -> ``fill``. ``summary.json`` keeps only part of
a run's numbers (``analysis.SUMMARY_KEYS``): the report renders from the runs themselves.
"""

from __future__ import annotations

import math
from pathlib import Path
from string import Template

import matplotlib.pyplot as plt
import numpy as np

from drives.adhesion_control import SandingParameters
from exuloco.plotting.figures import save_figure
from studies import _template
from studies.control.analysis import (
    CASES,
    CHECK_CASES,
    DRIVES,
    DURATION,
    EQUAL,
    LAW_DRIVES,
    PAPER,
    SANDING,
    SCENARIOS,
    SWEEP_DRIVE,
    THRESHOLD_CASES,
    equal_traction,
    find,
    spread,
    sweep_reference,
)

#: the template's file name inside the package ``studies.control``
TEMPLATE = _template.TEMPLATE

#: the sentences chosen by the numbers (fields of :func:`numbers`)
NOTES = {
    "quick": " (**quick mode**)",
    "not_recovered": "not within the run",
    "no_gains": "-",
    "by_load": "by axle load",
    "equal": "equal",
    "other_friction": "other friction",
    "no_weight": "no weight on the swept range",
    "saved": "{change:.1f} % {direction} wear (weight {weight:.1f})",
    "less": "less",
    "more": "more",
    "gained": "{change:+.1f} % traction",
}

#: the tables' header rows
RUNS_HEADER = (
    "| scenario | circuit | controller | gains | request | traction [kN] | adhesion "
    "utilisation | slip energy [kJ] | wear mass [g] | slip events (> 4.5 %) | wet -> dry "
    "recovery [s] |\n|---|---|---|---|---|---|---|---|---|---|---|"
)
WET_HEADER = (
    "| circuit | controller | wet traction [kN] | change | wet wear rate [g/s] | change | "
    "below its front [kN] |\n|---|---|---|---|---|---|---|"
)
FRONT_HEADER = "| weight w | traction [kN] | wear mass [g] |\n|---|---|---|"


# --------------------------------------------------------------------------------------------
# the figures
# --------------------------------------------------------------------------------------------
def fig_plane(runs: list, front_of: dict, out: Path) -> Path:
    """The wet window's traction against wear per circuit, over its set-point fronts."""
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    for ax, drive in zip(axes.flat, DRIVES):
        for (d, allocated), front in front_of.items():
            if d == drive:
                ax.plot(
                    front[1],
                    front[0],
                    "k-" if allocated else "k--",
                    lw=1.0,
                    label="front, " + ("allocated request" if allocated else "equal request"),
                )
        for r in runs:
            if r["scenario"] == SCENARIOS[0] and r["drive"] == drive:
                ax.plot(
                    r["wet_wear_rate_g_s"],
                    r["wet_traction_kN"],
                    "s" if r["controller"] in (EQUAL, PAPER) else "o",
                    label=r["controller"],
                )
        ax.set_title(drive, fontsize=10)
        ax.set_xlabel("locomotive wear rate, wet 14-20 s [g/s]")
        ax.set_ylabel("locomotive traction, wet 14-20 s [kN]")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:  # a quick run leaves some circuits' panels empty
            ax.legend(fontsize=6.5, ncol=2)
    fig.suptitle(
        "Traction against wear in the wet (dry-wet-dry-polach): each circuit's "
        "controllers and the steady front a creep set point reaches on the contact "
        "model",
        fontsize=10,
    )
    fig.tight_layout()
    return save_figure(fig, out / "traction_wear_plane.png")


def fig_front(front_runs: list, reference: dict, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(
        [f["wear_mass_g"] for f in front_runs],
        [f["traction_kN_mean"] for f in front_runs],
        "o-",
        label="wear-aware, weight swept",
    )
    for f in front_runs:
        ax.annotate(
            f"w={f['weight']:g}",
            (f["wear_mass_g"], f["traction_kN_mean"]),
            fontsize=7,
            xytext=(3, 3),
            textcoords="offset points",
        )
    ax.plot(
        reference["wear_mass_g"],
        reference["traction_kN_mean"],
        "r*",
        ms=12,
        label=f"threshold 4 %, {SWEEP_DRIVE} defaults",
    )
    ax.set_xlabel("wear mass after settling, locomotive [g]")
    ax.set_ylabel("mean traction after settling [kN]")
    ax.set_title(f"dry-wet-dry-polach, {SWEEP_DRIVE}", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "wear_aware_front.png")


def figures(runs: list, front_of: dict, front_runs: list, out: Path) -> dict:
    """The traction-against-wear plane over the fronts and the weight sweep's front into
    ``out``; return {name: file name}."""
    return {
        "plane": fig_plane(runs, front_of, out).name,
        "front": fig_front(front_runs, sweep_reference(runs), out).name,
    }


# --------------------------------------------------------------------------------------------
# the findings and the tables
# --------------------------------------------------------------------------------------------


def _pct(new: float, old: float, digits: int = 1) -> str:
    return f"{100 * (new / old - 1):+.{digits}f} %"


def findings(runs: list, front_runs: list, best: dict) -> list[str]:
    """The report's findings from the runs (``metrics`` with ``below_front_kN`` and
    ``above_equal_front_kN``), the weight sweep and ``equal_traction``'s result."""
    polach = SCENARIOS[0]
    out = []
    laws = [label for label, _, _ in CASES[:7]]
    for d in LAW_DRIVES:
        rs = [
            r
            for r in runs
            if (r["scenario"], r["drive"]) == (polach, d) and r["controller"] in laws
        ]
        ref = find(runs, polach, d, "threshold")
        if len(rs) < 2 or ref is None:
            continue
        if max(spread(rs, "wet_traction_kN"), spread(rs, "wet_wear_rate_g_s")) < 1e-3:
            out.append(
                f"- **On {d} the {len(rs)} laws give the same numbers** (wet traction "
                f"{ref['wet_traction_kN']:.1f} kN, wet wear {ref['wet_wear_rate_g_s']:.2f} g/s, "
                f"to 0.1 %): "
                + (
                    "with the allocation by axle load "
                    if ref.get("weight_transfer")
                    else "with the low traction links (0.35 m) "
                )
                + f"no axle reaches a creep limit in the wet (largest creep "
                f"{100 * ref['wet_max_creep']:.1f} %), so no law acts. "
                "The point lies on the set-point front of its allocation "
                f"({abs(ref['below_front_kN']):.1f} kN from it). The laws differ only where an "
                "axle is held at its limit: on a rail or a locomotive that unloads the leading "
                "axles more (the parameter set `gt46ace-high-rod`; docs/reports/wear)."
            )
        else:
            low = min(rs, key=lambda r: r["wet_wear_rate_g_s"])
            high = max(rs, key=lambda r: r["wet_traction_kN"])
            gaps = [r["below_front_kN"] for r in rs]
            text = (
                f"- **On {d} the laws differ** (its threshold law: largest wet creep "
                f"{100 * ref['wet_max_creep']:.1f} %, an axle at its limit). Against the "
                f"threshold law, {low['controller']} changes the wet traction by "
                f"{_pct(low['wet_traction_kN'], ref['wet_traction_kN'])} for "
                f"{_pct(low['wet_wear_rate_g_s'], ref['wet_wear_rate_g_s'], 0)} wet wear, "
                f"{high['controller']} by "
                f"{_pct(high['wet_traction_kN'], ref['wet_traction_kN'])} for "
                f"{_pct(high['wet_wear_rate_g_s'], ref['wet_wear_rate_g_s'], 0)}. The "
                f"points lie {min(gaps):.1f} to {max(gaps):.1f} kN below the set-point "
                "front"
            )
            if d == "dc-series":
                text += (
                    ": one excitation cuts all six axles with the worst one, where the "
                    "front lets each axle take its own creep, so a law that holds the "
                    "worst axle lower costs the other five their traction too"
                )
            out.append(text + ".")
    bogie = find(runs, polach, "ac-bogie", "threshold")
    if bogie and math.isfinite(bogie.get("below_front_kN", math.nan)):
        text = (
            f"- **The per-bogie inverter lies {-bogie['below_front_kN']:.1f} kN above its "
            "front** (which gives each axle its bogie's share): on one stator frequency the "
            "three motors share a bogie's torque by their slips, the loaded axles taking "
            "more, an allocation of the circuit's own"
        )
        equal = find(runs, polach, "ac-bogie", EQUAL)
        if equal:
            text += (
                "; the request shared by load between the two bogies changes the wet "
                f"traction by {_pct(bogie['wet_traction_kN'], equal['wet_traction_kN'])}"
            )
        out.append(text + ".")
    # allocation on (the default) against off (the paper's equal request)
    pairs = [(d, find(runs, polach, d, "threshold"), find(runs, polach, d, EQUAL)) for d in DRIVES]
    pairs = [(d, a, b) for d, a, b in pairs if a and b]
    if pairs:
        text = (
            "- **Allocation by axle load, the default now, against the equal request (the "
            "paper's), both on the threshold law with the designed gains.** Wet window: "
            + "; ".join(
                f"{d} {_pct(a['wet_traction_kN'], b['wet_traction_kN'])} traction, "
                f"{_pct(a['wet_wear_rate_g_s'], b['wet_wear_rate_g_s'], 0)} wear"
                for d, a, b in pairs
            )
            + ". Over the run: "
            + "; ".join(
                f"{d} {_pct(a['traction_kN_mean'], b['traction_kN_mean'])} traction, "
                f"{_pct(a['wear_mass_g'], b['wear_mass_g'], 0)} wear mass"
                for d, a, b in pairs
            )
            + ". With the equal request the unloaded leading axles reach the creep limit "
            "(largest wet creep "
            + ", ".join(f"{100 * b['wet_max_creep']:.1f} % ({d})" for d, a, b in pairs)
            + "); "
            "asked for less, they stay below it and the loaded axles carry the rest at "
            "lower creep"
        )
        above = [
            (d, a["above_equal_front_kN"])
            for d, a, b in pairs
            if math.isfinite(a.get("above_equal_front_kN", math.nan)) and d != "ac-bogie"
        ]
        if above:
            text += (
                "; the allocated point lies "
                + ", ".join(f"{x:.1f} kN ({d})" for d, x in above)
                + " above the equal-request front, "
                "which no law on equal requests can pass"
            )
        out.append(text + ". dc-series cannot allocate (one excitation for six motors).")
    papers = [(d, find(runs, polach, d, "threshold"), find(runs, polach, d, PAPER)) for d in DRIVES]
    papers = [(d, a, b) for d, a, b in papers if a and b]
    if papers:

        def rec(r):
            return (
                "not within the run"
                if not math.isfinite(r["recovery_s"])
                else f"{r['recovery_s']:.1f} s"
            )

        out.append(
            "- **The paper's controller (gains 20 and 200 /s, equal request) against each "
            "circuit's defaults**, over the run: "
            + "; ".join(
                f"{d} {_pct(b['traction_kN_mean'], a['traction_kN_mean'])} traction, "
                f"{_pct(b['wear_mass_g'], a['wear_mass_g'], 0)} wear mass, "
                f"{b['slip_events']} slip events against {a['slip_events']}, wet-to-dry "
                f"recovery {rec(b)} against {rec(a)}"
                for d, a, b in papers
            )
            + "."
        )
    sands = [
        (d, find(runs, polach, d, "threshold"), find(runs, polach, d, SANDING)) for d in DRIVES
    ]
    sands = [(d, a, b) for d, a, b in sands if a and b]
    if sands:
        out.append(
            "- **Sanding on slip** changes the wet traction and wear by "
            + "; ".join(
                f"{_pct(b['wet_traction_kN'], a['wet_traction_kN'])} and "
                f"{_pct(b['wet_wear_rate_g_s'], a['wet_wear_rate_g_s'], 0)} ({d})"
                for d, a, b in sands
            )
            + f": it acts only where an axle's creep passes the trigger "
            f"({100 * SandingParameters().trigger:.1f} %). The sanded contact is given the dry wear coefficient (assumed: no measured one "
            "is public), so its wear cost rests on that assumption."
        )
    paper_set = [r for r in runs if r["scenario"] == SCENARIOS[1]]
    if paper_set:
        by = {}
        for r in paper_set:
            by.setdefault(r["drive"], []).append(r)
        out.append(
            f"- **On the paper's own wet set (`{SCENARIOS[1]}`)** no axle reaches a creep "
            "limit (largest wet creep " + f"{100 * max(r['wet_max_creep'] for r in paper_set):.1f}"
            " %): allocation and gains move the mean traction by at most "
            + ", ".join(f"{100 * spread(v, 'traction_kN_mean'):.1f} % ({d})" for d, v in by.items())
            + ", the wear mass by up to "
            + ", ".join(f"{100 * spread(v, 'wear_mass_g'):.0f} % ({d})" for d, v in by.items())
            + " (the defaults against the paper's set-up): the allocation lowers the creep of "
            "the unloaded axles even below the limit."
        )
    if len(front_runs) > 1:
        t = np.array([f["traction_kN_mean"] for f in front_runs])
        m = np.array([f["wear_mass_g"] for f in front_runs])
        text = (
            f"- **The wear-aware weight on {SWEEP_DRIVE}** moves the run from "
            f"{t[0]:.1f} kN and {m[0]:.1f} g (w = {front_runs[0]['weight']:g}) to "
            f"{t[-1]:.1f} kN and {m[-1]:.1f} g (w = {front_runs[-1]['weight']:g}). The "
            "trackers (peak-seeking, wear-aware) learn the curve only while traction is "
            "limited, here 10 s of wet rail"
        )
        flat = next(
            (
                i
                for i in range(len(t) - 1)
                if np.all(np.abs(t[i:] - t[i]) < 0.05) and np.all(np.abs(m[i:] - m[i]) < 0.05)
            ),
            None,
        )
        if flat is not None:
            text += (
                f"; above w = {front_runs[flat]['weight']:g} the sweep saturates (the set "
                "point cannot move further in ten dither periods)"
            )
        out.append(text + ".")
    return out


def _recovery(r: dict) -> str:
    """The wet-to-dry recovery of a run [s], or that it does not recover within the run."""
    return (
        NOTES["not_recovered"] if not math.isfinite(r["recovery_s"]) else f"{r['recovery_s']:.1f}"
    )


def _runs_table(runs: list) -> str:
    lines = [RUNS_HEADER]
    for r in runs:
        params = ", ".join(f"{k} = {v:g}" for k, v in r["params"].items())
        name = r["controller"] + (f" ({params})" if params else "")
        gains = NOTES["no_gains"] if r["controller"] in ("readhesion", "fuzzy") else r["gains"]
        lines.append(
            f"| {r['scenario']} | {r['drive']} | {name} | {gains} | "
            f"{NOTES['by_load'] if r['weight_transfer'] else NOTES['equal']} | "
            f"{r['traction_kN_mean']:.1f} | {r['adhesion_utilisation']:.3f} | "
            f"{r['slip_energy_kJ']:.0f} | {r['wear_mass_g']:.1f} | {r['slip_events']} | "
            f"{_recovery(r)} |"
        )
    return "\n".join(lines)


def _wet_table(runs: list) -> str:
    lines = [WET_HEADER]
    for d in DRIVES:
        base = find(runs, SCENARIOS[0], d, "threshold")
        for r in runs:
            if base is None or r["scenario"] != SCENARIOS[0] or r["drive"] != d:
                continue
            gap = (
                NOTES["other_friction"]
                if r["controller"] == SANDING
                else f"{r['below_front_kN']:.1f}"
            )
            lines.append(
                f"| {d} | {r['controller']} | {r['wet_traction_kN']:.1f} | "
                f"{_pct(r['wet_traction_kN'], base['wet_traction_kN'])} | "
                f"{r['wet_wear_rate_g_s']:.2f} | "
                f"{_pct(r['wet_wear_rate_g_s'], base['wet_wear_rate_g_s'], 0)} | {gap} |"
            )
    return "\n".join(lines)


def _front_table(front_runs: list) -> str:
    rows = [
        f"| {f['weight']:g} | {f['traction_kN_mean']:.1f} | {f['wear_mass_g']:.1f} |"
        for f in front_runs
    ]
    return "\n".join([FRONT_HEADER, *rows])


def _lines(lines: list[str]) -> str:
    """A list's lines, each ending its line (an empty list leaves its blank line alone)."""
    return "".join(line + "\n" for line in lines)


# --------------------------------------------------------------------------------------------
# every number and table of the report, as template fields
# --------------------------------------------------------------------------------------------
def numbers(
    runs: list,
    front_runs: list,
    cases_wall: float = float("nan"),
    wall: float = float("nan"),
    quick: bool = False,
) -> dict[str, str]:
    """Every field of the template, formatted: {field name: text} (see the module docstring).

    Parameters
    ----------
    runs : list of dict
        The runs (``analysis.run_cases``' rows) placed on their fronts
        (``analysis.place_on_fronts``: ``below_front_kN``, ``above_equal_front_kN``).
    front_runs : list of dict
        The wear-aware weight sweep (``analysis.weight_front``).
    cases_wall : float
        The runs' wall time [s].
    wall : float
        The study's wall time [s], figures included.
    quick : bool
        The quick mode's subset (``write_report(quick=True)``).
    """
    reference = sweep_reference(runs)
    best = equal_traction(front_runs, reference)
    ref_t, ref_m = reference["traction_kN_mean"], reference["wear_mass_g"]
    change = 100 * (best["wear_g"] / ref_m - 1) if math.isfinite(best["wear_g"]) else math.nan
    saved = (
        NOTES["no_weight"]
        if not math.isfinite(change)
        else NOTES["saved"].format(
            change=abs(change),
            direction=NOTES["less"] if change < 0 else NOTES["more"],
            weight=best["weight"],
        )
    )
    gained = (
        NOTES["no_weight"]
        if not math.isfinite(best["traction_at_equal_wear_kN"])
        else NOTES["gained"].format(change=100 * (best["traction_at_equal_wear_kN"] / ref_t - 1))
    )
    return {
        "wall": f"{wall:.0f}",
        "n_runs": f"{len(runs)}",
        "cases_wall": f"{cases_wall:.0f}",
        "quick": NOTES["quick"] if quick else "",
        "duration": f"{DURATION:g}",
        "equal": EQUAL,
        "paper": PAPER,
        "law_drives": " and ".join(LAW_DRIVES),
        "threshold_cases": ", ".join(f'"{c}"' for c in THRESHOLD_CASES),
        "check_cases": ", ".join(f'"{c}"' for c in CHECK_CASES),
        "runs_table": _runs_table(runs),
        "wet_table": _wet_table(runs),
        "findings": _lines(findings(runs, front_runs, best)),
        "sweep_drive": SWEEP_DRIVE,
        "front_table": _front_table(front_runs),
        "reference_traction": f"{ref_t:.1f}",
        "reference_wear": f"{ref_m:.1f}",
        "saved": saved,
        "gained": gained,
    }


# --------------------------------------------------------------------------------------------
# the template
# --------------------------------------------------------------------------------------------
def template() -> Template:
    """The report's prose with its fields (``report.md.in`` of the package)."""
    return _template.load("studies.control")


def fill(fields: dict) -> str:
    """The template with ``fields`` substituted (KeyError when one is missing)."""
    return _template.fill("studies.control", fields)


def render(
    runs: list,
    front_of: dict,
    front_runs: list,
    out: Path,
    cases_wall: float = float("nan"),
    wall: float = float("nan"),
    quick: bool = False,
) -> str:
    """Draw the plane and the front into ``out`` and return the report's Markdown
    (``control_report.md``, written beside them by the caller); ``front_of`` the fronts
    (``analysis.place_on_fronts``'), the rest :func:`numbers`'s arguments."""
    figures(runs, front_of, front_runs, Path(out))
    return fill(numbers(runs, front_runs, cases_wall, wall, quick))
