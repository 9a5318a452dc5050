"""The sensitivity study's report: heat maps and lines of the wear mass and the traction over
the creep threshold and the speed, their trends, the values table, the remarks the numbers
call for, and the limits (:mod:`studies.sensitivity`).

Template format
---------------
The prose is ``report.md.in`` beside this module (installed as package data, loaded with
``importlib.resources``), in Python's :class:`string.Template` syntax: ``$name`` or ``${name}``
is a field (use the braces when a letter, digit or ``_`` follows), ``$$`` is a literal ``$``.

* The template holds all fixed prose.
* :func:`numbers` computes every field from the sweep's table (``analysis.run_sweep``'s, or
  ``analysis.stored_table``'s from a stored ``sweep/``), the grid, the base scenario and the
  run's wall time and load: each number formatted, each table and list rendered, and each
  sentence or section that depends on them already chosen (``scenario_paragraph``, the
  trends, ``observations``, ``failed_section``; their fixed wordings in :data:`NOTES` here).
* :func:`fill` substitutes them with ``Template.substitute`` (a field the dict lacks is a
  ``KeyError``); ``tests/studies/test_sensitivity_report_template.py`` also checks that no
  computed field is left unused.

:func:`render` is ``figures`` -> ``numbers`` -> ``fill``.
"""

from __future__ import annotations

import math
from pathlib import Path
from string import Template

import matplotlib.pyplot as plt
import numpy as np

from exuloco.defaults import DEFAULT_STEP
from exuloco.plotting.figures import save_figure
from studies import _template
from studies.sensitivity.analysis import (
    BASE,
    DRIVES,
    DURATION,
    GRID,
    SPEEDS_KMH,
    THRESHOLDS,
    WET_PHASE,
    base_scenario,
    metrics,
    peak_creep,
)

#: the template's file name inside the package ``studies.sensitivity``
TEMPLATE = _template.TEMPLATE

COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")

LABELS = {
    "wear_mass_g": "wear mass, 6 axles [g]",
    "traction_kN": f"mean traction, {WET_PHASE} [kN]",
    "creep_threshold": "creep threshold [%]",
    "speed_kmh": "speed [km/h]",
}

#: the sentences and sections chosen by the numbers (fields of :func:`numbers`)
NOTES = {
    "traction_label": "mean traction, {phase} [kN]",
    "scenario_preset": (
        "**Shortened scenario.** The base is `{base}` (dry rail, Polach's wet set from 10 s, "
        "50 s long) cut to {duration:g} s so that the grid runs in minutes on 2 cores: "
        "the phases are {phases}; the preset's 'wet steady' window (30-50 s) is not "
        "reached."
    ),
    "scenario_own": "**Scenario.** `{name}`, {duration:g} s, phases {phases}.",
    "phase": "{name} {t_start:g}-{t_end:g} s",
    "trend": "- {drive}, {name}, threshold {low:g} % -> {high:g} %: {parts}.",
    "trend_part": "{change:+.1f} % at {value:g} {unit}",
    "trend_ratio": "- AC against DC: {low:+.2f} % to {high:+.2f} % over the grid.",
    "idle": (
        "- {drive}: at {speeds} km/h the creep stays below the smallest threshold "
        "({threshold:g} %) even with the largest one, so the threshold does not act there."
    ),
    "spread": (
        "- AC and DC differ by at most {spread:.2f} % in wear mass and traction here. Both run "
        "the same envelope, ramp and creep controller; a likely reason is that the averaged "
        "drive models follow the torque command fast compared with the creep transient, so "
        "the wheels see nearly the same torque. The paper's AC/DC differences are not "
        "reproduced by this grid."
    ),
    "spread_idle": (
        "- AC and DC differ by at most {spread:.2f} % in wear mass and traction here: no axle "
        "reaches even the smallest threshold anywhere on the grid, so no creep controller acts "
        "and both drives deliver the envelope's request. A difference needs an axle at the "
        "threshold, which on this locomotive depends on how far the traction unloads the "
        "leading axles: the assumed traction-rod height (`traction_rod_height`, {rod} m, "
        "plausible {rod_low}-{rod_high} m: docs/ASSUMPTIONS.md); the `gt46ace-high-rod` set, "
        "the rod at the bogie frame's mass centre ({high_rod} m, above that range), holds "
        "them at the threshold on Polach's wet rail. The paper's AC/DC differences are not "
        "reproduced by this grid."
    ),
    "failed_section": "\n\n## Failed cases\n\n{cases}",
    "failed_case": "- `{case_id}` {drive} {overrides}: {error}",
}

#: the values table's columns ("{y}", "{x}": the grid's labels)
TABLE_HEADER = (
    "| {y} | {x} | wear DC [g] | wear AC [g] | AC/DC | "
    "traction DC [kN] | traction AC [kN] | creep DC [%] | creep AC [%] |\n"
    "|---|---|---|---|---|---|---|---|---|"
)


def _ticks(name: str, values) -> list[str]:
    return [f"{v * 100:g}" if name == "creep_threshold" else f"{v:g}" for v in values]


def labels_for(phase: str) -> dict:
    """The axes' and tables' labels, the traction's naming its ``phase``."""
    return dict(LABELS, traction_kN=NOTES["traction_label"].format(phase=phase))


# --------------------------------------------------------------------------------------------
# the figures
# --------------------------------------------------------------------------------------------
def plot_heatmaps(
    data: dict, quantity: str, x: str, y: str, xs, ys, path: Path, labels: dict = LABELS
) -> Path:
    """One heat map per drive of ``quantity`` over x (columns) and y (rows), one colour scale."""
    drives = list(data)
    values = np.array([data[d][quantity] for d in drives])
    finite = values[np.isfinite(values)]
    vmin, vmax = (finite.min(), finite.max()) if finite.size else (0.0, 1.0)
    fig, axes = plt.subplots(1, len(drives), figsize=(4.2 * len(drives) + 1.2, 3.8), squeeze=False)
    for ax, drive in zip(axes[0], drives):
        grid = data[drive][quantity]
        image = ax.imshow(grid, origin="lower", cmap="viridis", vmin=vmin, vmax=vmax, aspect="auto")
        for i in range(len(ys)):
            for j in range(len(xs)):
                text = "failed" if not math.isfinite(grid[i, j]) else f"{grid[i, j]:.3g}"
                ax.text(
                    j,
                    i,
                    text,
                    ha="center",
                    va="center",
                    fontsize=8,
                    color="white"
                    if not math.isfinite(grid[i, j]) or grid[i, j] < (vmin + vmax) / 2
                    else "black",
                )
        ax.set_xticks(range(len(xs)), _ticks(x, xs))
        ax.set_yticks(range(len(ys)), _ticks(y, ys))
        ax.set_xlabel(labels.get(x, x))
        ax.set_ylabel(labels.get(y, y))
        ax.set_title(drive.upper())
    fig.colorbar(image, ax=list(axes[0]), label=labels[quantity])
    return save_figure(fig, path)


def plot_lines(
    data: dict, quantity: str, x: str, y: str, xs, ys, path: Path, labels: dict = LABELS
) -> Path:
    """``quantity`` over x, one colour per y value (AC wide and faded, DC dashed on top, so
    coinciding lines stay visible), and beside it AC against DC in percent."""
    fig, (ax, rel) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [3, 2]})
    scale = 100 if x == "creep_threshold" else 1
    unit = labels.get(y, y).split("[")[-1].rstrip("]") if "[" in labels.get(y, y) else ""
    for i, yv in enumerate(ys):
        colour = COLOURS[i % len(COLOURS)]
        for drive, style in (
            ("ac", dict(ls="-", lw=4, alpha=0.45, marker="o", ms=8)),
            ("dc", dict(ls="--", lw=1.5, marker="s", ms=4)),
        ):
            if drive in data:
                ax.plot(
                    np.array(xs) * scale,
                    data[drive][quantity][i],
                    color=colour,
                    label=f"{drive.upper()}, {yv:g} {unit}",
                    **style,
                )
        if "ac" in data and "dc" in data:
            ratio = (data["ac"][quantity][i] / data["dc"][quantity][i] - 1) * 100
            rel.plot(np.array(xs) * scale, ratio, marker="o", color=colour, label=f"{yv:g} {unit}")
    ax.set_xlabel(labels.get(x, x))
    ax.set_ylabel(labels[quantity])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    rel.axhline(0, color="0.5", lw=0.8)
    rel.set_xlabel(labels.get(x, x))
    rel.set_ylabel("AC against DC [%]")
    rel.set_title("(AC / DC - 1)", fontsize=9)
    rel.grid(alpha=0.3)
    if rel.lines[1:]:
        rel.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)


def _grid(thresholds, speeds_kmh) -> tuple[list, list]:
    return [float(v) for v in thresholds], list(speeds_kmh)


def figures(
    table,
    out: Path,
    thresholds=THRESHOLDS,
    speeds_kmh=SPEEDS_KMH,
    drives=DRIVES,
    phase: str = WET_PHASE,
) -> dict:
    """Heat maps and lines of the wear mass and the traction into ``out``; return {name: file
    name}."""
    x, y = GRID
    xs, ys = _grid(thresholds, speeds_kmh)
    data = metrics(table, x, y, xs, ys, drives, phase)
    labels = labels_for(phase)
    made = {}
    for quantity, name in (("wear_mass_g", "wear_mass"), ("traction_kN", "traction")):
        made[f"heatmap_{name}"] = plot_heatmaps(
            data, quantity, x, y, xs, ys, out / f"heatmap_{name}.png", labels
        ).name
        made[f"lines_{name}"] = plot_lines(
            data, quantity, x, y, xs, ys, out / f"lines_{name}.png", labels
        ).name
    return made


# --------------------------------------------------------------------------------------------
# the values, trends and remarks
# --------------------------------------------------------------------------------------------
def _table(data, x, y, xs, ys, creep, labels=LABELS) -> list[str]:
    lines = TABLE_HEADER.format(y=labels[y], x=labels[x]).split("\n")
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            w = {d: data[d]["wear_mass_g"][i, j] for d in data}
            f = {d: data[d]["traction_kN"][i, j] for d in data}
            c = {d: creep.get((d, xv, yv), np.nan) for d in ("dc", "ac")}
            ratio = w["ac"] / w["dc"] if "ac" in w and "dc" in w else np.nan
            lines.append(
                f"| {_ticks(y, [yv])[0]} | {_ticks(x, [xv])[0]} | "
                f"{w.get('dc', np.nan):.3f} | {w.get('ac', np.nan):.3f} | "
                f"{ratio:.4f} | {f.get('dc', np.nan):.1f} | {f.get('ac', np.nan):.1f} | "
                f"{c['dc']:.2f} | {c['ac']:.2f} |"
            )
    return lines


def _trend(data, quantity, xs, ys, y, labels=LABELS) -> list[str]:
    """One line per drive: the change of ``quantity`` from the smallest to the largest x at
    each y (computed from the results, not asserted)."""
    out = []
    name = labels[quantity].split(" [")[0]
    unit = labels.get(y, y).split("[")[-1].rstrip("]")
    for drive, grids in data.items():
        grid = grids[quantity]
        change = (grid[:, -1] - grid[:, 0]) / grid[:, 0] * 100
        parts = [
            NOTES["trend_part"].format(change=c, value=yv, unit=unit) for c, yv in zip(change, ys)
        ]
        out.append(
            NOTES["trend"].format(
                drive=drive.upper(),
                name=name,
                low=xs[0] * 100,
                high=xs[-1] * 100,
                parts=", ".join(parts),
            )
        )
    if "ac" in data and "dc" in data:
        ratio = data["ac"][quantity] / data["dc"][quantity] - 1
        if np.any(np.isfinite(ratio)):
            low, high = (
                float(f"{v * 100:.2f}") + 0.0 for v in (np.nanmin(ratio), np.nanmax(ratio))
            )
            out.append(NOTES["trend_ratio"].format(low=low, high=high))
    return out


def _observations(data, table, xs, ys, phase) -> list[str]:
    """Computed remarks: where the threshold does not act, and how far AC and DC differ."""
    creep = peak_creep(table, phase)
    out = []
    everywhere_idle = True
    for drive in data:
        idle = [yv for yv in ys if creep.get((drive, xs[-1], yv), np.inf) < xs[0] * 100]
        everywhere_idle &= len(idle) == len(ys)
        if idle:
            out.append(
                NOTES["idle"].format(
                    drive=drive.upper(),
                    speeds=", ".join(f"{v:g}" for v in idle),
                    threshold=xs[0] * 100,
                )
            )
    if "ac" in data and "dc" in data:
        spread = max(
            np.nanmax(np.abs(data["ac"][q] / data["dc"][q] - 1))
            for q in ("wear_mass_g", "traction_kN")
        )
        note = NOTES["spread_idle" if everywhere_idle else "spread"]
        out.append(note.format(spread=spread * 100, **_template.rod_heights()))
    return out


def _lines(lines: list[str]) -> str:
    """A list's lines, each ending its line (an empty list leaves its blank line alone)."""
    return "".join(line + "\n" for line in lines)


# --------------------------------------------------------------------------------------------
# every number and table of the report, as template fields
# --------------------------------------------------------------------------------------------
def numbers(
    table,
    thresholds=THRESHOLDS,
    speeds_kmh=SPEEDS_KMH,
    drives=DRIVES,
    base=None,
    phase: str = WET_PHASE,
    step: float = DEFAULT_STEP,
    wall: float = float("nan"),
    load: float = float("nan"),
    duration: float = DURATION,
) -> dict[str, str]:
    """Every field of the template, formatted: {field name: text} (see the module docstring).

    Parameters
    ----------
    table : SweepTable
        The sweep (``analysis.run_sweep``'s, or ``analysis.stored_table``'s).
    thresholds, speeds_kmh : sequence of float
        The grid: creep thresholds [1] and speeds [km/h], in the sweep's order.
    drives : sequence of str
        The power circuits swept.
    base : Scenario, optional
        The sweep's base scenario (None: the preset cut to ``duration``, ``base_scenario``).
    phase : str
        The phase whose mean traction the report shows.
    step : float
        The mechanical step of the cases [s].
    wall : float
        The sweep's wall time [s].
    load : float
        The machine's load average when the sweep started.
    duration : float
        The preset's cut [s] where ``base`` is None.
    """
    x, y = GRID
    xs, ys = _grid(thresholds, speeds_kmh)
    preset = base is None
    base = base_scenario(duration) if preset else base
    labels = labels_for(phase)
    data = metrics(table, x, y, xs, ys, drives, phase)
    phases = ", ".join(
        NOTES["phase"].format(name=p.name, t_start=p.t_start, t_end=p.t_end) for p in base.phases
    )
    scenario = (
        NOTES["scenario_preset"].format(base=BASE, duration=base.duration, phases=phases)
        if preset
        else NOTES["scenario_own"].format(name=base.name, duration=base.duration, phases=phases)
    )
    failed = [
        NOTES["failed_case"].format(
            case_id=c.case_id,
            drive=c.drive.upper(),
            overrides=c.overrides,
            error=table.outcomes[c.case_id]["error"],
        )
        for c in table.cases
        if table.outcomes[c.case_id]["status"] != "ok"
    ]
    return {
        "n_cases": f"{len(table.cases)}",
        "thresholds": ", ".join(_ticks(x, xs)),
        "speeds": ", ".join(_ticks(y, ys)),
        "drives": ", ".join(d.upper() for d in drives),
        "step_ms": f"{step * 1e3:g}",
        "scenario_paragraph": scenario,
        "settling": f"{base.settling_time:g}",
        "phase": phase,
        "ran": f"{table.ran}",
        "reused": f"{table.reused}",
        "failed": f"{len(table.failed)}",
        "wall": f"{wall:.0f}",
        "case_time": f"{sum(o['wall_time_s'] for o in table.outcomes.values()):.0f}",
        "load": f"{load:.1f}",
        "wear_trend": _lines(_trend(data, "wear_mass_g", xs, ys, y, labels)),
        "traction_trend": _lines(_trend(data, "traction_kN", xs, ys, y, labels)),
        "values_table": "\n".join(_table(data, x, y, xs, ys, peak_creep(table, phase), labels)),
        "observations": _lines(_observations(data, table, xs, ys, phase)),
        "duration": f"{base.duration:g}",
        "failed_section": (
            NOTES["failed_section"].format(cases="\n".join(failed)) if failed else ""
        ),
    }


# --------------------------------------------------------------------------------------------
# the template
# --------------------------------------------------------------------------------------------
def template() -> Template:
    """The report's prose with its fields (``report.md.in`` of the package)."""
    return _template.load("studies.sensitivity")


def fill(fields: dict) -> str:
    """The template with ``fields`` substituted (KeyError when one is missing)."""
    return _template.fill("studies.sensitivity", fields)


def render(
    table,
    out: Path,
    thresholds=THRESHOLDS,
    speeds_kmh=SPEEDS_KMH,
    drives=DRIVES,
    base=None,
    phase: str = WET_PHASE,
    step: float = DEFAULT_STEP,
    wall: float = float("nan"),
    load: float = float("nan"),
    duration: float = DURATION,
) -> str:
    """Draw the heat maps and lines into ``out`` and return the report's Markdown
    (``sensitivity_report.md``, written beside them by the caller); the arguments are
    :func:`numbers`'s."""
    out = Path(out)
    figures(table, out, thresholds, speeds_kmh, drives, phase)
    return fill(
        numbers(table, thresholds, speeds_kmh, drives, base, phase, step, wall, load, duration)
    )
