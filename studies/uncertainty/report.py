"""The uncertainty study's report: the verdicts with their bands, the Morris mu*-sigma plane,
the Sobol' bars, the assumptions that decide each verdict (:mod:`studies.uncertainty`).

Template format
---------------
The prose is ``report.md.in`` beside this module (installed as package data, loaded with
``importlib.resources``), in Python's :class:`string.Template` syntax: ``$name`` or ``${name}``
is a field (use the braces when a letter, digit or ``_`` follows), ``$$`` is a literal ``$``.

* The template holds all fixed prose.
* :func:`numbers` computes every field from the summary (the dict saved as ``summary.json``),
  as a string: each number already formatted, each table and list rendered, and each
  sentence or section that depends on the summary already chosen (``quick_note``,
  ``study_ranges_section``, ``failures_section``; their wording is in :data:`NOTES` here).
* :func:`fill` substitutes them with ``Template.substitute`` (a field the dict lacks is a
  ``KeyError``); ``tests/studies/test_uncertainty_report_template.py`` also checks that no
  computed field is left unused.

:func:`render` is ``figures`` -> ``numbers`` -> ``fill``. :func:`verdict` and
:func:`published_summary` are read by the wear and start studies.
"""

from __future__ import annotations

import math
from pathlib import Path
from string import Template

import numpy as np

from exuloco.plotting.figures import save_figure
from studies import _template

#: the template's file name inside the package ``studies.uncertainty``
TEMPLATE = _template.TEMPLATE

#: the sentences and sections chosen by the summary (fields of :func:`numbers`)
NOTES = {
    "quick": (
        " **Quick budget: two factors, the methods' minimums, coarse short runs; the "
        "bands and indices are a smoke test, not a result.**"
    ),
    "study_ranges": "\n\nSampled over a narrower range than the register's:\n\n{items}",
    "failures": (
        "\n\n## Failed runs ({n})\n\n"
        "Their outputs were replaced by the median of the others before the "
        "indices (counted per output in summary.json, `filled`):\n\n{items}"
    ),
}

#: at most this many failed runs are listed
MAX_FAILURES_LISTED = 20

#: a verdict's deciding assumptions: the factors whose total Sobol' index (or, outside the
#: Sobol' set, Morris mu* share) is at least this fraction of the largest
DECIDING = 0.25


def _short(key: str) -> str:
    owner, name = key.split(".", 1)
    return (
        {
            "LocomotiveParameters": "loco",
            "MainAlternatorParameters": "alternator",
            "SeriesMotorParameters": "series motor",
            "InductionMotorParameters": "IM",
            "FOCParameters": "FOC",
            "InverterParameters": "inverter",
            "TorqueTrimParameters": "trim",
            "CreepControllerParameters": "controller",
        }.get(owner, owner)
        + "."
        + name
    )


#: an output whose 5-95 % band is narrower than this fraction of its median is flat: no
#: assumption decides it
FLAT = 0.005


def deciding(entry: dict, n: int = 3) -> list[str]:
    """The (at most ``n``) assumptions that decide an output: by total Sobol' index among the
    Sobol' factors, then by Morris mu*; each at least ``DECIDING`` of the largest. None for a
    flat output (``FLAT``)."""
    if abs(entry["p95"] - entry["p05"]) < FLAT * abs(entry["median"]):
        return []
    sob = {k: v["ST"] for k, v in entry["sobol"].items() if math.isfinite(v["ST"])}
    mor = {k: v["mu_star"] for k, v in entry["morris"].items()}
    ranked = sorted(sob, key=sob.get, reverse=True) + sorted(
        (k for k in mor if k not in sob), key=mor.get, reverse=True
    )
    top_m = max(mor.values(), default=0.0) or 1.0
    keep = [k for k in ranked if mor.get(k, 0.0) >= DECIDING * top_m]
    return keep[:n]


#: the published run's summary (``exuloco study uncertainty --out docs/reports/uncertainty``)
PUBLISHED = Path(__file__).resolve().parents[2] / "docs/reports/uncertainty/summary.json"


def published_summary(path: Path | None = None) -> dict | None:
    """The uncertainty study's summary at ``path`` (default: the published one); None where it
    has not been run."""
    import json

    path = PUBLISHED if path is None else Path(path)
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else None


#: the outputs as prose
PROSE = {
    "wet_traction_ratio": "the wet-steady traction ratio",
    "wear_mass_ratio": "the dry-wet-dry wear-mass ratio",
    "peak_wear_index": "the wet-to-dry peak wear index",
    "time_to_20kmh": "the time to 20 km/h",
}


#: the factors as prose where the field's name alone would not say it
FIELD_PROSE = {
    "FOCParameters.rotor_resistance_ratio": "the FOC's rotor-resistance estimate",
    "FOCParameters.magnetizing_inductance_ratio": "the FOC's magnetising-inductance estimate",
    "CreepControllerParameters.crossover_speed": "the controllers' crossover speed",
    "LocomotiveParameters.traction_rod_height": "the traction-link height",
    "MainAlternatorParameters.excitation_time_constant": "the excitation time constant",
    "InductionMotorParameters.rotor_resistance": "the motor's rated slip",
}


def _field(key: str) -> str:
    return FIELD_PROSE.get(key, key.split(".", 1)[1].replace("_", " "))


def verdict(summary: dict, name: str) -> str:
    """One output as a sentence's clause: its value at the defaults, its 5-95 % band and the
    assumptions that decide it, e.g. "dry-wet-dry wear mass ac-bogie/dc-series 0.954 at the
    defaults, 0.77-0.98 over the ranges, decided by traction rod height"."""
    e = summary["outputs"][name]
    what = next(v for k, v in PROSE.items() if name.startswith(k))
    subject = name.split("_")[-1]
    u = e["unit"]
    unit = "" if u == "1" else f" {u}"
    by = deciding(e)
    decided = f", decided by {', '.join(_field(k) for k in by)}" if by else ", flat over the ranges"
    return (
        f"{what} {subject} {_fmt(e['default'], u)}{unit} at the defaults, "
        f"{_fmt(e['p05'], u)}-{_fmt(e['p95'], u)}{unit} over the ranges{decided}"
    )


def _fmt(x: float, unit: str) -> str:
    if not math.isfinite(x):
        return "n/a"
    return f"{x:.3f}" if unit == "1" else f"{x:.2f}" if unit == "N/mm²" else f"{x:.1f}"


def fig_morris(summary: dict, out: Path) -> Path:
    import matplotlib.pyplot as plt

    names = list(summary["outputs"])
    cols = 3
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(13, 3.6 * rows), squeeze=False)
    for ax, name in zip(axes.flat, names):
        m = summary["outputs"][name]["morris"]
        keys = list(m)
        mu = np.array([m[k]["mu_star"] for k in keys])
        sig = np.array([m[k]["sigma"] for k in keys])
        ax.scatter(mu, sig, s=14)
        for i in np.argsort(mu)[::-1][:4]:
            ax.annotate(_short(keys[i]), (mu[i], sig[i]), fontsize=6.5)
        lim = max(mu.max(initial=0), sig.max(initial=0)) * 1.1 or 1.0
        ax.plot([0, lim], [0, lim], "k:", lw=0.7)  # sigma = mu*: strongly non-linear
        ax.set_xlim(0, lim)
        ax.set_ylim(0, lim)
        ax.set_title(f"{name} [{summary['outputs'][name]['unit']}]", fontsize=8)
        ax.set_xlabel("mu*", fontsize=8)
        ax.set_ylabel("sigma", fontsize=8)
    for ax in list(axes.flat)[len(names) :]:
        ax.axis("off")
    fig.tight_layout()
    return save_figure(fig, out / "morris.png")


def fig_sobol(summary: dict, out: Path) -> Path:
    import matplotlib.pyplot as plt

    names = list(summary["outputs"])
    keys = summary["sobol_factors"]
    fig, ax = plt.subplots(figsize=(13, 4.5))
    width = 0.8 / max(len(keys), 1)
    x = np.arange(len(names))
    for j, k in enumerate(keys):
        st = [summary["outputs"][n]["sobol"][k]["ST"] for n in names]
        s1 = [summary["outputs"][n]["sobol"][k]["S1"] for n in names]
        ax.bar(x + j * width, st, width, color=f"C{j}", alpha=0.4)
        ax.bar(x + j * width, s1, width * 0.5, color=f"C{j}", label=_short(k))
    ax.set_xticks(x + 0.4 - width / 2, names, rotation=20, ha="right", fontsize=7)
    ax.set_ylabel("Sobol' index (wide: total ST, narrow: first order S1)")
    ax.axhline(0, color="k", lw=0.5)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, out / "sobol.png")


def figures(summary: dict, out: Path) -> dict:
    """Plot the Morris plane and the Sobol' bars into ``out``; return {name: file name}."""
    return {"morris": fig_morris(summary, out).name, "sobol": fig_sobol(summary, out).name}


# --------------------------------------------------------------------------------------------
# every number and table of the report, as template fields
# --------------------------------------------------------------------------------------------
def _table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _verdicts_table(summary: dict) -> str:
    rows = []
    for name, e in summary["outputs"].items():
        u = e["unit"]
        rows.append(
            (
                f"{name} [{u}]",
                _fmt(e["default"], u),
                _fmt(e["median"], u),
                f"{_fmt(e['p05'], u)} – {_fmt(e['p95'], u)}",
                ", ".join(f"`{_short(k)}`" for k in deciding(e)) or "none: flat",
            )
        )
    return _table(("verdict", "at the defaults", "median", "5-95 % band", "decided by"), rows)


def _sobol_table(summary: dict) -> str:
    keys = summary["sobol_factors"]
    rows = [
        (name, *(f"{e['sobol'][k]['S1']:.2f} / {e['sobol'][k]['ST']:.2f}" for k in keys))
        for name, e in summary["outputs"].items()
    ]
    return _table(("verdict", *(f"`{_short(k)}` S1 / ST" for k in keys)), rows)


def _factors_table(summary: dict) -> str:
    rows = []
    for f in summary["factors"]:
        drives = f["drives"] if isinstance(f["drives"], str) else ", ".join(f["drives"])
        rows.append(
            (
                f"`{f['key']}`",
                f"{f['low']:.4g} – {f['high']:.4g} {f['unit']}",
                f"{f['default']:.4g}",
                drives,
            )
        )
    return _table(("factor", "range", "default", "runs on"), rows)


def numbers(summary: dict) -> dict[str, str]:
    """Every field of the template, formatted: {field name: text} (see the module docstring).

    ``summary`` is the study's summary (``analysis.analyse``, saved as ``summary.json``).
    """
    b = summary["budget"]
    ranges = summary.get("study_ranges")
    failures = summary["failures"]
    return {
        "n_factors": str(len(summary["factors"])),
        "trajectories": str(b["trajectories"]),
        "morris_runs": str(summary["morris_runs"]),
        "sobol_base": str(b["sobol_base"]),
        "sobol_runs": str(summary["sobol_runs"]),
        "n_sobol_factors": str(len(summary["sobol_factors"])),
        "dwd_duration": f"{b['dwd_duration']:g}",
        "wall_time_min": f"{summary.get('wall_time_s', math.nan) / 60:.1f}",
        # a summary of before the guard was raised ran the starts at simulate's 0.5
        "start_creep_guard": f"{summary.get('start_creep_guard', 0.5):g}",
        "quick_note": NOTES["quick"] if b.get("quick") else "",
        "verdicts_table": _verdicts_table(summary),
        "sobol_table": _sobol_table(summary),
        "factors_table": _factors_table(summary),
        "not_sampled_list": "\n".join(
            f"- `{k}`: {v}" for k, v in summary.get("not_sampled", {}).items()
        ),
        "study_ranges_section": (
            NOTES["study_ranges"].format(
                items="\n".join(
                    f"- `{k}` {v['low']:g} – {v['high']:g}: {v['why']}" for k, v in ranges.items()
                )
            )
            if ranges
            else ""
        ),
        "failures_section": (
            NOTES["failures"].format(
                n=len(failures),
                items="\n".join(f"- {x}" for x in failures[:MAX_FAILURES_LISTED]),
            )
            if failures
            else ""
        ),
    }


# --------------------------------------------------------------------------------------------
# the template
# --------------------------------------------------------------------------------------------
def template() -> Template:
    """The report's prose with its fields (``report.md.in`` of the package)."""
    return _template.load("studies.uncertainty")


def fill(fields: dict) -> str:
    """The template with ``fields`` substituted (KeyError when one is missing)."""
    return _template.fill("studies.uncertainty", fields)


def render(summary: dict, out: Path) -> str:
    """Write ``morris.png`` and ``sobol.png`` into ``out`` (created) and return the report's
    Markdown (``uncertainty_report.md``, written beside them by the caller)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figures(summary, out)
    return fill(numbers(summary))
