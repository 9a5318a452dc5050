"""The wear study's report: the runs, the paper's claims checked, Table 4 beside the paper's
with the figures of each scenario, the AC-against-DC verdict and the discussion
(:mod:`studies.wear`).

Template format
---------------
The prose is ``report.md.in`` beside this module (installed as package data, loaded with
``importlib.resources``), in Python's :class:`string.Template` syntax: ``$name`` or ``${name}``
is a field (use the braces when a letter, digit or ``_`` follows), ``$$`` is a literal ``$``.

* The template holds all fixed prose.
* :func:`numbers` computes every field from the runs ({(scenario, variant): Results}, saved
  under ``runs/``), the scenarios, the step, the wall time and the locomotive: each number
  formatted, each table rendered (``runs_table``, the claims', Table 4, the verdict's), and
  each sentence or section that depends on them already chosen (``reused``,
  ``claims_section``, ``scenario_sections``, ``discussion``; their fixed wordings in
  :data:`NOTES` here, the claims' in :func:`claims`, whose sentences follow the numbers).
* :func:`fill` substitutes them with ``Template.substitute`` (a field the dict lacks is a
  ``KeyError``); ``tests/studies/test_wear_report_template.py`` also checks that no computed
  field is left unused.

:func:`render` is ``figures`` -> ``numbers`` -> ``fill``. The figures' names follow from the
scenarios (:func:`figure_files`), so a stored folder's runs (``analysis.stored_runs``) render
the report without drawing.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from importlib.resources import files
from pathlib import Path
from string import Template

import numpy as np

from contact.wear import N_PER_MM2
from exuloco.defaults import DEFAULT_STEP
from exuloco.inputs.parameters import parameter_set
from exuloco.inputs.scenario import PRESET_LOAD_FORCE
from exuloco.plotting.results import (
    plot_axles,
    plot_creep_trajectory,
    plot_phase_bars,
    plot_spectrum,
    plot_speed,
)
from exuloco.simulation.results import Results
from studies import _template
from studies.wear.analysis import (
    DRIVES,
    HIGH_ROD,
    PAPER_BOGIE_PITCH_HZ,
    PAPER_TABLE4,
    PAPER_WET_DRY_PEAK,
    SCENARIOS,
    VARIANTS,
    bogie_pitch_frequencies,
    dominant_frequency,
    settling_time,
)

#: the template's file name inside the package ``studies.wear``
TEMPLATE = _template.TEMPLATE

#: the default locomotive's set name: its report has the discussion, another's points to it
DEFAULT_LOCOMOTIVE = "gt46ace"

#: the sentences and sections chosen by the numbers (fields of :func:`numbers`)
NOTES = {
    "reused": (
        "; {reused} of {n} runs were reused from an earlier call, so this excludes their simulation"
    ),
    "claims_section": (
        "## The paper's claims, checked\n\nFrom `{dry_wet}` and `{wet_dry}`.\n\n{table}\n\n"
    ),
    "claim_row": "| {claim} | {ours} | {agree} |",
    "agree": "yes",
    "disagree": "**no**",
    "scenario_section": (
        "## {name}\n\n### Table 4, ours beside the paper's\n\n{table4}\n\n### Figures\n\n"
        "{figures}\n"
    ),
    "figure": "![{stem}]({path})\n",
    "run_row": (
        "| {scenario} | {variant} | {simulated:.0f} | {wall:.1f} | {ratio:.3f} | {speed_kmh:.2f} |"
    ),
    "discussion_other_locomotive": (
        "The discussion of the default locomotive's report "
        "(docs/reports/wear/wear_report.md) explains the wet sets, the traction link and "
        "the controllers; on `{locomotive}` the verdict above is the comparison, with its "
        "own ratings, motors (derived from them, `drives.ratings`) and geometry. The "
        "`-HIGH-ROD` rows raise its traction rod to its bogie frame's mass centre "
        "({rod:.3f} m)."
    ),
    "uncertainty_not_run": (
        "The uncertainty study has not been run (`exuloco study uncertainty --out "
        "docs/reports/uncertainty`)."
    ),
    "uncertainty_quick": " (its quick budget: a smoke test)",
    "uncertainty": (
        "Over the plausible ranges of the {n_factors} assumed parameters "
        "the headline runs read (docs/reports/uncertainty/{quick}; the study's own runs: "
        "dry-wet-dry cut at 22 s, the dry start): {verdicts}."
    ),
}
#: the default locomotive's discussion, its numbers from this study's runs ("-" where a run
#: is missing): ``discussion.md.in`` of the package (a ``string.Template``), :func:`discussion`
DISCUSSION = "discussion.md.in"

#: the tables' header rows
RUNS_HEADER = (
    "| scenario | drive | simulated [s] | solver wall [s] | wall / simulated | "
    "final speed [km/h] |\n|---|---|---|---|---|---|"
)
CLAIMS_HEADER = "| claim | ours | agree? |\n|---|---|---|"
TABLE4_HEADER = (
    "| phase | drive | wear index, axle mean [N/mm²] | worst axle | paper | "
    "wear rate per contact, axle mean [g/s] | paper | creep axle mean [%] | "
    "traction axle mean [kN] |\n|---|---|---|---|---|---|---|---|---|"
)
VERDICT_HEADER = (
    "| pair | compares | wet-steady traction, AC / DC | wear mass, AC / DC | an axle "
    "at the threshold (AC; DC) |\n|---|---|---|---|---|"
)


# ---------------------------------------------------------------------------------------------
# the paper's claims, computed
# ---------------------------------------------------------------------------------------------
def claims(runs: dict, wet_dry: str, dry_wet: str) -> list[dict]:
    """Each paper claim with our numbers and a verdict (True = we agree)."""
    out = []
    dc, ac = runs[(dry_wet, "dc")], runs[(dry_wet, "ac")]
    stats = {d: runs[(dry_wet, d)].phase_statistics() for d in DRIVES}
    traction = {d: stats[d]["wet steady"]["tangential_force_mean"].mean() / 1e3 for d in DRIVES}
    ratio = traction["ac"] / traction["dc"]
    out.append(
        {
            "claim": "AC gives 10-20 % more traction than DC (wet steady)",
            "ours": f"wet steady traction per axle: DC {traction['dc']:.1f} kN, AC "
            f"{traction['ac']:.1f} kN (AC/DC = {ratio:.3f}); paper DC 48.5, AC 57.4",
            "agree": bool(1.1 <= ratio <= 1.2),
        }
    )
    wet = lambda v: (
        runs[(dry_wet, v)].phase_statistics()["wet steady"]["tangential_force_mean"].mean() / 1e3
    )
    pairs = []  # (claim, AC label, AC kN, DC label, DC kN), in the report's order
    if (dry_wet, "dc-series") in runs:
        t_series = wet("dc-series")
        pairs.append(
            (
                "DC as six series motors on one main alternator (dc-series)",
                "AC",
                traction["ac"],
                "DC series",
                t_series,
            )
        )
        if (dry_wet, "ac-bogie") in runs:
            pairs.append(
                (
                    "as locomotives are built: an inverter per bogie (ac-bogie) against "
                    "series motors on one alternator (dc-series)",
                    "AC per bogie",
                    wet("ac-bogie"),
                    "DC series",
                    t_series,
                )
            )
    if (dry_wet, "dc-common") in runs:
        pairs.append(
            (
                "DC with one main generator (common slip control)",
                "AC",
                traction["ac"],
                "DC common",
                wet("dc-common"),
            )
        )
    for claim, ac_label, t_ac, dc_label, t_dc in pairs:
        first, second = (
            ((ac_label, t_ac), (dc_label, t_dc))
            if ac_label != "AC"
            else ((dc_label, t_dc), (ac_label, t_ac))
        )
        out.append(
            {
                "claim": f"AC gives 10-20 % more traction than DC, {claim}",
                "ours": f"wet steady traction per axle: {first[0]} {first[1]:.1f} kN, "
                f"{second[0]} {second[1]:.1f} kN (AC/DC = {t_ac / t_dc:.3f})",
                "agree": bool(1.1 <= t_ac / t_dc <= 1.2),
            }
        )
    for d in DRIVES:
        r = runs[(wet_dry, d)]
        index = r["wear_index"].mean(axis=1) / N_PER_MM2  # axle mean, per contact
        mean = {
            w: float(index[r.window(*w)].mean()) for w in ((5.0, 10.0), (10.0, 18.0), (20.0, 28.0))
        }
        dry, on_wet, on_dry = mean[(5.0, 10.0)], mean[(10.0, 18.0)], mean[(20.0, 28.0)]
        out.append(
            {
                "claim": f"dry to wet is the most damaging transient, about 5x steady dry "
                f"({d.upper()})",
                "ours": f"mean wear index (axle mean): dry steady {dry:.2f}, dry to wet "
                f"10-18 s {on_wet:.2f}, wet to dry 20-28 s {on_dry:.2f} N/mm²; "
                f"dry to wet / dry steady = {on_wet / dry:.1f}",
                "agree": bool(on_wet > on_dry and on_wet > 2 * dry),
            }
        )
    for d in DRIVES:
        r = runs[(wet_dry, d)]
        peak = r["wear_index"][r.window(20.0, 25.0)].max() / N_PER_MM2
        dry = r["wear_index"][r.window(5.0, 10.0)].mean(axis=0).max() / N_PER_MM2
        out.append(
            {
                "claim": f"wet to dry gives a wear-index peak ({d.upper()})",
                "ours": f"max wear index 20-25 s {peak:.2f} N/mm² against dry steady "
                f"{dry:.2f} N/mm² (worst axle); paper peak {PAPER_WET_DRY_PEAK[d]}",
                "agree": bool(peak > 1.5 * dry),
            }
        )
    settle = {d: settling_time(runs[(dry_wet, d)], 10.0, 50.0) for d in DRIVES}
    out.append(
        {
            "claim": "AC takes longer to settle after dry to wet (paper: DC ~10 s, AC ~30 s)",
            "ours": f"total traction within 2 % of its final value after DC {settle['dc']:.1f} s,"
            f" AC {settle['ac']:.1f} s",
            "agree": bool(settle["ac"] > 1.2 * settle["dc"] + 0.5),
        }
    )
    mass = {d: runs[(wet_dry, d)].wear_mass().sum() * 1e3 for d in DRIVES}
    out.append(
        {
            "claim": "AC wears about 60 % more rail overall than DC (paper's conclusion)",
            "ours": f"wear mass after settling, whole locomotive, {wet_dry}: DC "
            f"{mass['dc']:.1f} g, AC {mass['ac']:.1f} g (AC/DC = "
            f"{mass['ac'] / mass['dc']:.3f})",
            "agree": bool(mass["ac"] > 1.3 * mass["dc"]),
        }
    )
    if (wet_dry, "dc-series") in runs:
        m_series = runs[(wet_dry, "dc-series")].wear_mass().sum() * 1e3
        out.append(
            {
                "claim": "AC wears about 60 % more rail overall than DC, DC as series "
                "motors on one alternator (dc-series)",
                "ours": f"wear mass after settling, {wet_dry}: DC series {m_series:.1f} g, "
                f"AC {mass['ac']:.1f} g (AC/DC = {mass['ac'] / m_series:.3f})",
                "agree": bool(mass["ac"] > 1.3 * m_series),
            }
        )
        settle_series = settling_time(runs[(dry_wet, "dc-series")], 10.0, 50.0)
        out.append(
            {
                "claim": "AC takes longer to settle after dry to wet than DC, DC as series "
                "motors (dc-series)",
                "ours": f"total traction within 2 % of its final value after DC series "
                f"{settle_series:.1f} s, AC {settle['ac']:.1f} s",
                "agree": bool(settle["ac"] > 1.2 * settle_series + 0.5),
            }
        )
    if (wet_dry, "dc-series") in runs and (wet_dry, "ac-bogie") in runs:
        m_bogie = runs[(wet_dry, "ac-bogie")].wear_mass().sum() * 1e3
        out.append(
            {
                "claim": "AC wears about 60 % more rail overall than DC, as locomotives are "
                "built (ac-bogie against dc-series)",
                "ours": f"wear mass after settling, {wet_dry}: AC per bogie {m_bogie:.1f} g, "
                f"DC series {m_series:.1f} g (AC/DC = {m_bogie / m_series:.3f})",
                "agree": bool(m_bogie > 1.3 * m_series),
            }
        )
    if (wet_dry, "dc-common") in runs:
        m_common = runs[(wet_dry, "dc-common")].wear_mass().sum() * 1e3
        out.append(
            {
                "claim": "AC wears about 60 % more rail overall than DC with one main "
                "generator (common slip control)",
                "ours": f"wear mass after settling, {wet_dry}: DC common {m_common:.1f} g, "
                f"AC {mass['ac']:.1f} g (AC/DC = {mass['ac'] / m_common:.3f})",
                "agree": bool(mass["ac"] > 1.3 * m_common),
            }
        )
    f_ac = dominant_frequency(ac, (10.0, 18.0))
    f_dc = dominant_frequency(dc, (10.0, 18.0))
    pitch = bogie_pitch_frequencies(ac.params)
    pitch_text = ", ".join(f"{k} {v:.2f} Hz" for k, v in pitch.items())
    near = any(abs(f_ac - v) < 0.15 * v for v in pitch.values())
    out.append(
        {
            "claim": "AC traction oscillates at about 3.55 Hz, the bogie pitch mode",
            "ours": f"dominant traction frequency axle 1, 10-18 s: AC {f_ac:.2f} Hz, DC "
            f"{f_dc:.2f} Hz; model bogie pitch modes: {pitch_text}",
            "agree": bool(near),
        }
    )
    return out


# ---------------------------------------------------------------------------------------------
# the tables
# ---------------------------------------------------------------------------------------------
def _table4(runs: dict, name: str) -> str:
    """Table 4 of scenario ``name``: per variant and phase our wear index, wear rate, creep and
    traction beside the paper's."""
    lines = [TABLE4_HEADER]
    for d in [v for v in VARIANTS if (name, v) in runs]:
        st = runs[(name, d)].phase_statistics()
        for ph, row in st.items():
            idx = row["wear_index_mean"] / N_PER_MM2
            std = row["wear_index_std"] / N_PER_MM2
            worst = int(np.argmax(idx))
            rate = row["wear_rate_mean"] * 1e3 / 2
            paper = PAPER_TABLE4.get(VARIANTS[d][0].split("-")[0], {}).get(ph)
            p_idx = f"{paper[0][0]} ± {paper[0][1]}" if paper else "–"
            p_rate = f"{paper[1][0]} ± {paper[1][1]}" if paper else "–"
            lines.append(
                f"| {ph} | {d.upper()} | {idx.mean():.2f} ± {std.mean():.2f} | "
                f"{idx[worst]:.2f} ± {std[worst]:.2f} (axle {worst + 1}) | {p_idx} | "
                f"{rate.mean():.3f} | {p_rate} | {row['creep_mean'].mean() * 100:.2f} | "
                f"{row['tangential_force_mean'].mean() / 1e3:.1f} |"
            )
    return "\n".join(lines)


#: the verdict's pairs: (AC variant, DC variant, what the pair compares)
VERDICT_PAIRS = (
    ("ac", "dc", "per-axle inverters against per-axle DC drives"),
    ("ac-bogie", "dc-series", "per-bogie inverters against series motors on one alternator"),
    (
        "ac-bogie-high-rod",
        "dc-series-high-rod",
        "the same, the traction rod raised to the bogie frame's mass centre",
    ),
)


def verdict(runs: dict, wet: str = "dry-wet-polach", wet_dry: str = "dry-wet-dry-polach") -> list:
    """The AC-against-DC verdict of this study's runs as Markdown lines: per pair, the wet-steady
    traction ratio (``wet``), the wear-mass ratio over the dry-wet-dry run (``wet_dry``) and
    whether any axle reached the creep threshold (so whether a creep loop acted)."""
    rows = VERDICT_HEADER.split("\n")
    for ac, dc, what in VERDICT_PAIRS:
        have = [(n, v) in runs for n in (wet, wet_dry) for v in (ac, dc)]
        if not all(have):
            continue
        force = {
            v: runs[(wet, v)].phase_statistics()["wet steady"]["tangential_force_mean"].sum()
            for v in (ac, dc)
        }
        mass = {v: runs[(wet_dry, v)].wear_mass().sum() for v in (ac, dc)}

        def reached(v):
            r = runs[(wet, v)]
            return (
                "yes"
                if float(np.abs(r["creep"][r.window(10.0, 50.0)]).max())
                >= 0.99 * r.params.creep_threshold
                else "no"
            )

        rows.append(
            f"| {ac.upper()} / {dc.upper()} | {what} | {force[ac] / force[dc]:.3f} "
            f"({force[ac] / 1e3:.1f} / {force[dc] / 1e3:.1f} kN) | "
            f"{mass[ac] / mass[dc]:.2f} ({mass[ac] * 1e3:.2f} / {mass[dc] * 1e3:.2f} g) | "
            f"{reached(ac)}; {reached(dc)} |"
        )
    return rows


def _runs_table(runs: dict) -> str:
    rows = [
        NOTES["run_row"].format(
            scenario=name,
            variant=d.upper(),
            simulated=r.simulated_time,
            wall=r.wall_time,
            ratio=r.wall_time / r.simulated_time,
            speed_kmh=r["vehicle_speed"][-1] * 3.6,
        )
        for (name, d), r in runs.items()
    ]
    return "\n".join([RUNS_HEADER, *rows])


def main_scenarios(scenarios) -> tuple[str | None, str | None]:
    """The (dry-wet, dry-wet-dry) pair the claims are checked on: the first scenario of each
    kind in ``scenarios`` (None where there is none)."""
    main_wd = next((s for s in scenarios if s.startswith("dry-wet-dry")), None)
    main_dw = next(
        (s for s in scenarios if s.startswith("dry-wet") and "dry-wet-dry" not in s), None
    )
    return main_dw, main_wd


def _claims_section(runs: dict, scenarios) -> str:
    main_dw, main_wd = main_scenarios(scenarios)
    if not (
        main_wd and main_dw and all((s, d) in runs for s in (main_wd, main_dw) for d in DRIVES)
    ):
        return ""
    rows = [
        NOTES["claim_row"].format(
            claim=c["claim"],
            ours=c["ours"],
            agree=NOTES["agree"] if c["agree"] else NOTES["disagree"],
        )
        for c in claims(runs, main_wd, main_dw)
    ]
    return NOTES["claims_section"].format(
        dry_wet=main_dw, wet_dry=main_wd, table="\n".join([CLAIMS_HEADER, *rows])
    )


def shown(runs: dict, scenarios) -> list[str]:
    """The scenarios the report shows a section of: those with both an AC and a DC run (the
    report compares AC with DC)."""
    return [name for name in scenarios if all((name, d) in runs for d in DRIVES)]


# ---------------------------------------------------------------------------------------------
# the discussion
# ---------------------------------------------------------------------------------------------
def uncertainty_text(path: Path | None = None) -> str:
    """The AC-against-DC verdicts of the uncertainty study (``studies.uncertainty``) with their
    5-95 % bands and the assumptions that decide them, from its summary.json (the published
    one by default); a pointer where it has not been run."""
    from studies.uncertainty import published_summary, verdict

    summary = published_summary(path)
    if summary is None:
        return NOTES["uncertainty_not_run"]
    names = (
        "wet_traction_ratio_ac-bogie/dc-series",
        "wear_mass_ratio_ac-bogie/dc-series",
        "wear_mass_ratio_ac/dc-series",
        "time_to_20kmh_dc-series",
        "time_to_20kmh_ac-bogie",
    )
    lines = [verdict(summary, n) for n in names if n in summary["outputs"]]
    quick = NOTES["uncertainty_quick"] if summary["budget"].get("quick") else ""
    return NOTES["uncertainty"].format(
        n_factors=len(summary["factors"]), quick=quick, verdicts="; ".join(lines)
    )


def _params_of(runs: dict):
    """The locomotive of the study's default rows (the AC run's), or the default set."""
    from exuloco import LocomotiveParameters

    r = runs.get(("dry-wet-polach", "ac"))
    return r.params if r is not None else LocomotiveParameters()


def discussion(runs: dict, step: float) -> str:
    """The discussion with this study's numbers filled in ("-" where a run is missing)."""
    from exuloco.simulation.rig import leading_axle_load_transfer

    def stat(name, variant, phase, key):
        r = runs.get((name, variant))
        return None if r is None else r.phase_statistics()[phase][key]

    paper = stat("dry-wet-dry", "dc", "wet steady", "wear_index_mean")
    paper_text = "-" if paper is None else f"{paper.mean() / N_PER_MM2:.2f}"
    polach = stat("dry-wet-polach", "ac", "wet steady", "wear_index_mean")
    polach_text = "-" if polach is None else f"{polach.mean() / N_PER_MM2:.2f}"
    r = runs.get(("dry-wet-dry-polach", "dc"))
    peak = "-" if r is None else f"{r['wear_index'][r.window(20.0, 25.0)].max() / N_PER_MM2:.2f}"
    wet = lambda v: stat("dry-wet-polach", v, "wet steady", "tangential_force_mean")
    pct = lambda a, b: "-" if a is None or b is None else f"{100 * (a.sum() / b.sum() - 1):+.1f} %"
    masses = {
        v: runs[("dry-wet-dry-polach", v)].wear_mass().sum()
        for v in VARIANTS
        if ("dry-wet-dry-polach", v) in runs
    }
    share = lambda a, b: (
        "-" if a not in masses or b not in masses else f"{100 * masses[a] / masses[b]:.0f} %"
    )
    less = lambda a, b: (
        "-" if a not in masses or b not in masses else f"{100 * (1 - masses[a] / masses[b]):.1f} %"
    )

    def settle(variant):
        r = runs.get(("dry-wet-polach", variant))
        if r is None:
            return "-"
        t = settling_time(r, 10.0, 50.0)
        return "never" if not np.isfinite(t) else f"{t:.1f} s"

    creep = lambda v, a=0: (
        "-"
        if stat("dry-wet-polach", v, "wet steady", "creep_mean") is None
        else f"{100 * stat('dry-wet-polach', v, 'wet steady', 'creep_mean')[a]:.2f}"
    )
    traction = lambda v: "-" if wet(v) is None else f"{wet(v).sum() / 1e3:.1f}"
    rp = runs.get(("dry-wet-polach", "dc-series-paper-high-rod"))
    paper_hz = "-" if rp is None else f"{dominant_frequency(rp, (20.0, 50.0), axle=3):.2f}"
    ra = runs.get(("dry-wet-polach", "dc"))
    ring_hz = "-" if ra is None else f"{dominant_frequency(ra, (10.0, 18.0), axle=0):.2f}"
    rb = runs.get(("dry-wet-polach", "ac-bogie"))
    if rb is not None and "stator_frequency" in rb.series:
        i = rb.window(5.0, 10.0)
        f = float(rb["stator_frequency"][i, 0].mean())
        w = float(rb["angular_speed"][i, 0].mean()) * rb.params.gear_ratio
        bogie_slip = f"{100 * (1 - 2 * w / (2 * np.pi * f)):.2f}"
    else:
        bogie_slip = "-"
    from drives.dc_series import MainAlternatorParameters

    text = Template((files("studies.wear") / DISCUSSION).read_text(encoding="utf-8"))
    return text.substitute(
        lead_loss=f"{leading_axle_load_transfer(_params_of(runs)) / 1e3:.0f}",
        high_loss=f"{leading_axle_load_transfer(HIGH_ROD['params']) / 1e3:.0f}",
        ac_creep=f"{creep('ac', 0)} / {creep('ac', 3)}",
        ac_traction=traction("ac"),
        series_traction=traction("dc-series"),
        bogie_traction=traction("ac-bogie"),
        series_creep=f"{creep('dc-series', 0)} / {creep('dc-series', 3)}",
        series_wear=less("ac", "dc-series"),
        bogie_wear_less=less("ac-bogie", "dc-series"),
        ac_paper_traction=traction("ac-paper"),
        series_paper_traction=traction("dc-series-paper"),
        high_gain=pct(wet("ac-bogie-high-rod"), wet("dc-series-high-rod")).lstrip("+"),
        high_wear=share("ac-bogie-high-rod", "dc-series-high-rod"),
        high_series_settle=settle("dc-series-high-rod"),
        paper_hz=paper_hz,
        paper_settle=settle("dc-series-paper-high-rod"),
        bogie_slip=bogie_slip,
        ring_hz=ring_hz,
        paper_wet_steady=paper_text,
        polach_wet_steady=polach_text,
        peak=peak,
        step_ms=f"{step * 1e3:g}",
        tau_exc=MainAlternatorParameters().excitation_time_constant,
        uncertainty=uncertainty_text(),
    )


# ---------------------------------------------------------------------------------------------
# the figures
# ---------------------------------------------------------------------------------------------
def _figure_plan(name: str) -> list[tuple[str, object]]:
    """(file name, plot(pair, path)) of scenario ``name``'s figures, in the report's order."""
    plan = [(f"{name}_speed.png", lambda pair, path: plot_speed(pair, path))]
    for q in ("creep", "traction", "wear_index"):
        plan.append((f"{name}_{q}.png", lambda pair, path, q=q: plot_axles(pair, q, path)))
        plan.append(
            (
                f"{name}_{q}_zoom_dry_wet.png",
                lambda pair, path, q=q: plot_axles(pair, q, path, (8.0, 20.0)),
            )
        )
        if "dry-wet-dry" in name:
            plan.append(
                (
                    f"{name}_{q}_zoom_wet_dry.png",
                    lambda pair, path, q=q: plot_axles(pair, q, path, (18.0, 30.0)),
                )
            )
    plan.append(
        (
            f"{name}_trajectory_axle1.png",
            lambda pair, path: plot_creep_trajectory(pair, path, axle=0),
        )
    )
    plan.append(
        (
            f"{name}_wear_bars.png",
            lambda pair, path: plot_phase_bars(
                {k: v.phase_statistics() for k, v in pair.items()}, path
            ),
        )
    )
    plan.append(
        (
            f"{name}_spectrum_dry_wet.png",
            lambda pair, path: plot_spectrum(
                pair, path, (10.0, 18.0), marks={"paper bogie pitch": PAPER_BOGIE_PITCH_HZ}
            ),
        )
    )
    return plan


def figure_files(name: str) -> list[str]:
    """The figures of scenario ``name`` as the report links them (relative to its folder)."""
    return [str(Path("figures") / f) for f, _ in _figure_plan(name)]


def _figures(runs: dict, name: str, out: Path) -> list[str]:
    pair = {v.upper(): runs[(name, v)] for v in VARIANTS if (name, v) in runs}
    fig = out / "figures"
    files = [plot(pair, fig / f) for f, plot in _figure_plan(name)]
    return [str(Path(f).relative_to(out)) for f in files]


def _figures_of_saved_runs(name: str, out: str, variants: tuple) -> list[str]:
    """``_figures`` in a worker process, from the runs saved under out/runs (plain paths in,
    plain paths out: nothing large crosses the process boundary)."""
    folder = Path(out)
    runs = {(name, v): Results.load(folder / "runs" / f"{name}-{v}") for v in variants}
    return _figures(runs, name, folder)


def figures(runs: dict, out: Path, scenarios=SCENARIOS, workers: int | None = None) -> dict:
    """Draw each shown scenario's figures into out/figures from the runs saved under
    out/runs (matplotlib: about 0.5 s each, a scenario per process); return {scenario: [file
    names relative to ``out``]}."""
    names = shown(runs, scenarios)
    workers = max(1, min(workers or os.cpu_count() or 1, len(names) or 1))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return dict(
            zip(
                names,
                pool.map(
                    _figures_of_saved_runs,
                    names,
                    [str(out)] * len(names),
                    [tuple(v for v in VARIANTS if (name, v) in runs) for name in names],
                ),
            )
        )


# ---------------------------------------------------------------------------------------------
# every number and table of the report, as template fields
# ---------------------------------------------------------------------------------------------
def numbers(
    runs: dict,
    scenarios=SCENARIOS,
    step: float = DEFAULT_STEP,
    wall: float = float("nan"),
    params: str | None = None,
    figures: dict | None = None,
    cores: int | None = None,
) -> dict[str, str]:
    """Every field of the template, formatted: {field name: text} (see the module docstring).

    Parameters
    ----------
    runs : dict
        {(scenario, variant): Results} (``analysis.run_all``'s, or ``analysis.stored_runs``'),
        each with ``reused`` where it was loaded instead of simulated.
    scenarios : sequence of str
        The study's scenarios, in the report's order.
    step : float
        The mechanical step of the runs [s].
    wall : float
        The wall time of the runs [s].
    params : str, optional
        The parameter set's name or locomotive file of the runs (None: the default set).
    figures : dict, optional
        {scenario: [figure files relative to the report]} as :func:`figures` drew them
        (None: :func:`figure_files`' names).
    cores : int, optional
        The cores the runs shared (None: ``os.cpu_count()``).
    """
    loco = parameter_set(params).name if params is not None else DEFAULT_LOCOMOTIVE
    reused = sum(1 for r in runs.values() if getattr(r, "reused", False))
    names = shown(runs, scenarios)
    if figures is None:
        figures = {name: figure_files(name) for name in names}
    sections = [
        NOTES["scenario_section"].format(
            name=name,
            table4=_table4(runs, name),
            figures="".join(
                NOTES["figure"].format(stem=Path(f).stem, path=f) for f in figures[name]
            ),
        )
        for name in names
    ]
    if loco == DEFAULT_LOCOMOTIVE:
        text = discussion(runs, step)
    else:
        text = NOTES["discussion_other_locomotive"].format(
            locomotive=loco, rod=parameter_set(params).bogie_cg_height
        )
    return {
        "locomotive": loco,
        "train_resistance_kn": f"{PRESET_LOAD_FORCE / 1e3:.1f}",
        "runs_table": _runs_table(runs),
        "wall": f"{wall:.0f}",
        "cores": f"{os.cpu_count() if cores is None else cores}",
        "reused": NOTES["reused"].format(reused=reused, n=len(runs)) if reused else "",
        "claims_section": _claims_section(runs, scenarios),
        "scenario_sections": "".join(sections),
        "verdict_table": "\n".join(verdict(runs)),
        "discussion": text,
    }


# ---------------------------------------------------------------------------------------------
# the template
# ---------------------------------------------------------------------------------------------
def template() -> Template:
    """The report's prose with its fields (``report.md.in`` of the package)."""
    return _template.load("studies.wear")


def fill(fields: dict) -> str:
    """The template with ``fields`` substituted (KeyError when one is missing)."""
    return _template.fill("studies.wear", fields)


def render(
    runs: dict,
    out: Path,
    scenarios=SCENARIOS,
    step: float = DEFAULT_STEP,
    wall: float = float("nan"),
    params: str | None = None,
    workers: int | None = None,
) -> str:
    """Draw the figures into out/figures from the runs saved under out/runs and return the
    report's Markdown (``wear_report.md``, written beside them by the caller); the arguments
    are :func:`numbers`'s, ``workers`` the figures' processes."""
    out = Path(out)
    drawn = figures(runs, out, scenarios, workers)
    return fill(numbers(runs, scenarios, step, wall, params, drawn))
