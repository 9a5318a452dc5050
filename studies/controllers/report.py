"""The controller-design report: its figures, the numbers it shows, and its text from a template
(:mod:`studies.controllers`).

Template format
---------------
The prose is ``report.md.in`` beside this module (installed as package data, loaded with
``importlib.resources``), in Python's :class:`string.Template` syntax: ``$name`` or ``${name}``
is a field (use the braces when a letter, digit or ``_`` follows), ``$$`` is a literal ``$``.

* The template holds all fixed prose.
* :func:`numbers` computes every field from the study's results (``analysis.run_study``'s),
  the quick flag and the wall time: each number formatted (units at the edge only: km/h, kN,
  kN m, %, Hz, dB), each table's rows and each list rendered, and each sentence or block that
  depends on them already chosen (the quick-mode notes, the per-circuit sections of 3b, the
  series circuit's instability, the lists of points; their fixed wordings in :data:`NOTES`
  here, the tables' row labels beside their tables).
* :func:`fill` substitutes them with ``Template.substitute`` (a field the dict lacks is a
  ``KeyError``); ``tests/studies/test_controllers_report_template.py`` also checks that no
  computed field is left unused.

:func:`render` is ``figures`` -> ``numbers`` -> ``fill``.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from string import Template

import numpy as np

from drives import ACDrive
from exuloco import LocomotiveParameters
from exuloco.simulation.rig import LEADING_AXLE_LOAD_TRANSFER, leading_axle_load_transfer
from exuloco.simulation.slip_design import worst_stable_margin
from studies import _ac_drive_checks as checks
from studies import _template
from studies.controllers.analysis import (
    AC_INVERTER_DELAY,
    COUPLED_DRIVE,
    COUPLED_SCENARIO,
    CREEP_SAMPLE_PERIOD,
    DC_CONVERTER_DELAY,
    DESIGNED_GAINS,
    DRIVES,
    GAIN_SETS,
    KMH_PER_MS,
    MACRO_SLIP_MARGIN,
    SETTLE,
    SPEED,
    dominant_mode,
    leading_axle_load,
    study_point,
)
from studies.controllers.plots import HZ, _hz, figure_files, figures

#: the template's file name inside the package ``studies.controllers``
TEMPLATE = _template.TEMPLATE

#: the sentences, phrases and blocks chosen by the numbers (parts of :func:`numbers`'s fields)
NOTES = {
    "quick": " (**quick mode: shortened runs, the circuits at their design point only**)",
    "circuits_quick": " (**quick mode: the design point's speed and condition only**)",
    "coupled_quick": " (**quick mode: short runs**)",
    # a circuit's section of 3b; ``series_note`` is "" or "\n" + NOTES["series_unstable"]
    "circuit_section": (
        "### {drive}\n"
        "\n"
        "* Designed: kp = {kp}, ki = {ki} /s, crossover {crossover} rad/s ({crossover_hz} Hz) "
        "with {phase_margin} deg at the design point (as analysed sampled: {sampled_margin} "
        "deg at {sampled_crossover} rad/s). Why this crossover: {why}.\n"
        "* Worst phase margin on the rising side and at the peak over the range: designed "
        "{worst_designed}; paper {worst_paper}.\n"
        "* Falling side (past the peak) not stabilised by the linear loop: designed "
        "{falling_designed}; paper {falling_paper}.{series_note}\n"
        "\n"
        "| condition | speed [km/h] | side | creep [%] | phase margin [deg] | gain margin [dB] "
        "| delay margin [s] | crossover [rad/s] | closed loop stable | dominant mode, designed "
        "| dominant mode, paper |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
        "{rows}\n"
        "\n"
        "![{drive} creep-loop Bode](creep_loop_bode_{drive}.png)"
    ),
    "series_unstable": (
        "* **The paper's gains on the series circuit are unstable at the wear study's wet "
        "point** (Polach wet, 45 km/h, leading axle held at 4 %): a pole pair at {growth} +- "
        "{imag}j /s, {frequency} Hz, through the excitation's 0.3 s lag: the hunting the "
        "coupled run shows (section 3c: {hunting} Hz there, {free} Hz with the restore-rate "
        "limit lifted)."
    ),
    #: a circuit's reason for its crossover where the report words it otherwise than
    #: ``DESIGNED_GAINS[drive].why`` (the same reason, said by what the value is)
    "circuit_summary": "{drive} {designed} (paper: {paper})",
    "worst": "{margin} deg ({condition}, {speed} km/h, {side})",
    "worst_unstable": "unstable at {bad} of {points} points",
    "worst_wrapped": (
        ", besides {n} stable point(s) with a wrapped margin (as low as {lowest} deg reported)"
    ),
    "point_mode": "{condition} {speed} km/h {side} ({mode})",
    "misleading_point": "{drive} {gain_set}: {condition} {speed} km/h {side} ({margin} deg)",
    "wrapped_point": "{drive} {gain_set}: {condition} {speed} km/h {side}",
    "phase_crossover": "{drive} {hz} Hz",
    "mode_oscillating": "{frequency} Hz, zeta {damping}",
    "mode_real": "real{grows}, tau {time_constant} s",
    "mode_grows": ", grows",
    "none": "none",
    "no_point": "no point here",
    "none_here": "none here",
    "no_equilibrium": " (no equilibrium)",
    "settle_never": "never (ripple wider than the band)",
    "recovery_not_within": "> {run_after} (not within the run)",
    "steady_above": "above 4 % (held by the controller)",
    "trip": "{what}: {detail}",
    "old_flux_law": "{low} / {high} %",
    "detuning_point": "{torque} kN m, {speed} km/h",
    "detuning_extreme": (
        "At {point}, an estimate {low} / {high} % off the machine's Rr moves the torque by "
        "{torque_low} / {torque_high} % (q = {q})."
    ),
    "detuning_extreme_point": "{torque} kN m and {speed} km/h",
    "held": "{circuit}: {conditions}",
    #: the axles (1-based) the coupled comparison may find controlled
    "axle_names": {1: ", the front bogie's leading axle", 4: ", the rear bogie's leading axle"},
}

#: the coupled comparison's rows (section 3c): (case, what is measured, its key in
#: ``analysis.measure``'s dict, the linear mode's value of it (:data:`PREDICTED`)); "{final}":
#: the designed run's final creep [%]
COUPLED_ROWS = (
    ("paper", "hunting frequency [Hz]", "frequency", "frequency"),
    ("paper, restore unlimited", "hunting frequency [Hz]", "frequency", "frequency"),
    ("designed", "decay time [s] of the creep to {final} %", "decay_time", "time_constant"),
    ("detuned", "ringing frequency [Hz]", "frequency", "frequency"),
    ("detuned", "ringing decay rate sigma [1/s]", "sigma", "sigma"),
)
#: a linear mode's prediction of a measured quantity: frequency [Hz], decay time [s], sigma [1/s]
PREDICTED = {
    "frequency": lambda mode: mode.frequency,
    "time_constant": lambda mode: mode.time_constant,
    "sigma": lambda mode: mode.pole.real,
}

#: the rig table's row labels (section 4), in :func:`_rig_rows`'s order
RIG_ROWS = (
    "axle load [kN]",
    "creep before the change [%]",
    "creep peak, wet [%]",
    "time of the wet-phase creep peak after the change [s]",
    "time above 4 % (includes the hold at 4.00x %) [s]",
    "time in macro-slip [s]",
    "creep at the end of the wet phase [%]",
    "axle torque before the change [kN m]",
    "axle torque, end of wet phase [kN m]",
    "R x 2 Polach(Q, that creep) [kN m]",
    "R x adhesion peak [kN m]",
    "traction restored after wet -> dry [s]",
    "max creep from 0.5 s after wet -> dry [%]",
    "axle torque / request at the end",
    "wall time of the run [s] (depends on the machine load)",
)


# --- figures ---------------------------------------------------------------------------------
def _db(gain: float) -> str:
    if gain == math.inf:
        return "inf"
    if gain <= 0:
        return "none"
    return f"{20 * math.log10(gain):.1f}"


def _mode(m) -> str:
    """A dominant mode as text: damped frequency [Hz] and damping ratio, or a real pole's
    time constant [s]."""
    if abs(m.pole.imag) > 1e-6:
        return NOTES["mode_oscillating"].format(
            frequency=f"{m.frequency:.2f}", damping=f"{m.damping:.2f}"
        )
    return NOTES["mode_real"].format(
        grows=NOTES["mode_grows"] if m.pole.real > 0 else "",
        time_constant=f"{m.time_constant:.3g}",
    )


def _pair(a: str, b: str) -> str:
    return f"{a} / {b}"


def _dm(seconds: float) -> str:
    return "inf" if not math.isfinite(seconds) else f"{seconds:.3g}"


def _rad(w: float) -> str:
    return "-" if not math.isfinite(w) else f"{w:.3g}"


def _yes(flag: bool) -> str:
    return "yes" if flag else "NO"


def _kmh(speed: float) -> str:
    return f"{speed * KMH_PER_MS:.0f}"


def _unstable_points(rows, modes, side=None) -> list[str]:
    """'condition speed km/h side (mode)' of the rows whose closed loop is unstable."""
    return [
        NOTES["point_mode"].format(
            condition=r.condition, speed=_kmh(r.speed), side=r.side, mode=_mode(m)
        )
        for r, m in zip(rows, modes)
        if not r.stable and (side is None or r.side == side)
    ]


def _wrapped(row) -> bool:
    """A stable loop whose smallest reported phase margin is below -90 deg: a crossover where
    the loop's phase leads, its margin wrapped into (-180, 180] deg (reading notes, 3b)."""
    return row.stable and row.phase_margin < -90.0


def _worst(rows) -> str:
    """The worst rising-side/peak phase margin [deg] and where (``worst_stable_margin``), or
    the unstable count; wrapped margins are counted apart."""
    stable_side = [r for r in rows if r.side != "falling"]
    bad = [r for r in stable_side if not r.stable]
    if bad:
        assert worst_stable_margin(rows) == -math.inf
        return NOTES["worst_unstable"].format(bad=len(bad), points=len(stable_side))
    wrapped = [r for r in stable_side if _wrapped(r)]
    plain = [r for r in stable_side if not _wrapped(r)]
    if not wrapped:
        assert worst_stable_margin(rows) == min(r.phase_margin for r in plain)
    worst = min(plain, key=lambda r: r.phase_margin)
    text = NOTES["worst"].format(
        margin=f"{worst.phase_margin:.1f}",
        condition=worst.condition,
        speed=_kmh(worst.speed),
        side=worst.side,
    )
    if wrapped:
        text += NOTES["worst_wrapped"].format(
            n=len(wrapped), lowest=f"{min(r.phase_margin for r in wrapped):.0f}"
        )
    return text


def _none(items: list[str], empty: str = "none") -> str:
    return "; ".join(items) if items else NOTES[empty]


def _pct(a: float, b: float) -> str:
    return f"{100 * (a / b - 1):+.1f} %"


def _pct_of(measured: float, predicted: float) -> str:
    return f"{100 * (predicted / measured - 1):+.0f} %"


def _recovery(m: dict) -> str:
    """The wet -> dry recovery time [s] as text; "> T (not within the run)" if the cut had not
    gone back to zero when the run ended T s after the change."""
    if math.isfinite(m["recovery"]):
        return f"{m['recovery']:.2f}"
    return NOTES["recovery_not_within"].format(run_after=f"{m['run_after']:.1f}")


def _table_rows(rows) -> str:
    return "\n".join("| " + " | ".join(str(c) for c in row) + " |" for row in rows)


def _kmh_of_motor(motor_speed: float) -> float:
    """The train speed [km/h] of a motor speed [rad/s] on the study's 1.016 m wheels, gear
    90/17."""
    return motor_speed * 0.508 / (90 / 17) * KMH_PER_MS


def _current_loop_rows(loops) -> str:
    return _table_rows(
        (
            loop.name,
            _db(loop.gain_margin),
            _hz(loop.phase_crossover),
            f"{loop.phase_margin:.1f}",
            _hz(loop.gain_crossover),
            _hz(loop.bandwidth),
        )
        for loop in loops
    )


def _cut_rows(cut: dict) -> str:
    return _table_rows(
        (
            label,
            NOTES["settle_never"] if math.isnan(c["settle"]) else f"{c['settle'] * 1e3:.1f}",
            f"{c['mean']:.0f}",
            f"{c['ripple']:.0f}",
            f"{c['mean_ripple']:.0f}",
        )
        for label, c in cut.items()
    )


def _old_flux_law(o) -> str:
    """The first design's flux law on a ramp: its trip, or its torque error [%]."""
    if isinstance(o, str):
        return NOTES["trip"].format(
            what=o.split(":")[0], detail=o.split(":")[1].split("(")[0].strip()
        )
    s = checks.ramp_summary(o)
    return NOTES["old_flux_law"].format(
        low=f"{100 * s['error_min']:+.1f}", high=f"{100 * s['error_max']:+.1f}"
    )


def _ramp_rows(robust: dict, summ: dict) -> str:
    rows = []
    for a in robust["accels"]:
        sa = summ[a]
        sw = checks.ramp_summary(robust["switching"][a]) if a in robust["switching"] else None
        sw_text = (
            (
                f"{100 * sw['error_min']:+.2f} / {100 * sw['error_max']:+.2f} | "
                f"{sw['current_max']:.0f}"
            )
            if sw
            else "- | -"
        )
        rows.append(
            (
                f"{a:.0f} ({a * 17 / 90:.1f})",
                f"{100 * sa['error_min']:+.2f} / {100 * sa['error_max']:+.2f}",
                f"{sa['current_max']:.0f}",
                sw_text,
                _old_flux_law(robust["old_runs"][a]),
            )
        )
    return _table_rows(rows)


def _detune_rows(detune: list) -> str:
    return _table_rows(
        (
            NOTES["detuning_point"].format(
                torque=f"{r['torque_reference'] / 1e3:.2f}",
                speed=f"{_kmh_of_motor(r['speed']):.0f}",
            ),
            f"{r['ratio']:.2f}",
            f"{r['q']:.3f}",
            f"{r['torque_ratio']:.4f}",
            f"{r['textbook_torque_ratio']:.4f}",
            f"{r['flux_ratio']:.4f}",
            f"{r['textbook_flux_ratio']:.4f}",
            f"{r['voltage_fraction']:.3f}",
            f"{r['flux_correction']:+.3f}",
        )
        for r in detune
    )


def _detuning_extremes(rows: list) -> str:
    """Per operating point: the lowest and highest estimate error [%], the torque error at
    each [%] and q of the exact controller, as sentences."""
    out = []
    for point in sorted({(r["torque_reference"], r["speed"]) for r in rows}):
        sel = sorted(
            (r for r in rows if (r["torque_reference"], r["speed"]) == point),
            key=lambda r: r["ratio"],
        )
        lo, hi = sel[0], sel[-1]
        exact = min(sel, key=lambda r: abs(r["ratio"] - 1))
        out.append(
            NOTES["detuning_extreme"].format(
                point=NOTES["detuning_extreme_point"].format(
                    torque=f"{point[0] / 1e3:.2f}", speed=f"{_kmh_of_motor(point[1]):.0f}"
                ),
                low=f"{100 * (lo['ratio'] - 1):+.0f}",
                high=f"{100 * (hi['ratio'] - 1):+.0f}",
                torque_low=f"{100 * (lo['torque_ratio'] - 1):+.0f}",
                torque_high=f"{100 * (hi['torque_ratio'] - 1):+.0f}",
                q=f"{exact['q']:.2f}",
            )
        )
    return " ".join(out)


def _delay_rows(robust: dict) -> str:
    return _table_rows(
        (
            f"{label} ({item['bandwidth'] * HZ:.0f} Hz design)",
            _hz(robust["delay_margins"][label]["gain_crossover"]),
            f"{robust['delay_margins'][label]['phase_margin']:.1f}",
            f"{robust['overshoot'][label]:.1f}",
        )
        for label, item in robust["loops"].items()
    )


def _stiffness_rows(st: dict) -> str:
    return _table_rows(
        (
            r["circuit"],
            f"{r['n']:.2f}",
            f"{r['k_m'] / 1e3:.1f}",
            r["condition"],
            f"{100 * r['creep']:.2f}",
            f"{r['slope'] / 1e3:.2f}",
            f"{r['pole']:+.2f}",
            "stable" if r["pole"] < 0 else "unstable",
        )
        for r in st["rows"]
    )


def _stiffness_held(st: dict) -> str:
    held = {}
    for r in st["rows"]:
        held.setdefault(r["circuit"], []).append(r["condition"] if r["pole"] < 0 else None)
    return "; ".join(
        NOTES["held"].format(
            circuit=c, conditions=", ".join(x for x in conds if x) or NOTES["none"]
        )
        for c, conds in held.items()
    )


def _creep_rows(creep: dict) -> str:
    return _table_rows(
        (
            drive.upper(),
            name,
            side + ("" if pt.equilibrium else NOTES["no_equilibrium"]),
            f"{pt.creep * 100:.2f}",
            f"{pt.force / 1e3:.1f}",
            f"{pt.slope / 1e5:.2f}",
            loop.plant_rhp_poles,
            f"{_db(loop.gain_margin)} ({_hz(loop.phase_crossover)})",
            f"{_db(loop.lower_gain_margin)} ({_hz(loop.lower_phase_crossover)})",
            f"{loop.phase_margin:.1f} ({_hz(loop.gain_crossover)})",
            _hz(loop.bandwidth),
            _yes(loop.closed_loop_stable),
        )
        for (drive, name, side), (pt, loop) in creep.items()
    )


def _pi_rows(pi_loops: dict) -> str:
    return _table_rows(
        (
            drive.upper(),
            name,
            f"{pt.creep * 100:.2f}",
            f"{_db(loop.gain_margin)} ({_hz(loop.phase_crossover)})",
            f"{loop.phase_margin:.1f} ({_hz(loop.gain_crossover)})",
            _yes(loop.closed_loop_stable),
        )
        for (drive, name), (pt, loop) in pi_loops.items()
    )


def _circuit_rows(rows: dict, modes: dict) -> str:
    out = []
    for rd, rp, md, mp in zip(rows["designed"], rows["paper"], modes["designed"], modes["paper"]):
        # check() skips the points a circuit cannot reach alike for both sets
        assert (rd.condition, rd.speed, rd.side) == (rp.condition, rp.speed, rp.side)
        out.append(
            (
                rd.condition,
                _kmh(rd.speed),
                rd.side,
                f"{rd.creep * 100:.2f}",
                _pair(f"{rd.phase_margin:.1f}", f"{rp.phase_margin:.1f}"),
                _pair(_db(rd.gain_margin), _db(rp.gain_margin)),
                _pair(_dm(rd.delay_margin), _dm(rp.delay_margin)),
                _pair(_rad(rd.crossover), _rad(rp.crossover)),
                _pair(_yes(rd.stable), _yes(rp.stable)),
                _mode(md),
                _mode(mp),
            )
        )
    return _table_rows(out)


def _circuit_sections(circuits: dict, coupled: dict) -> str:
    """Section 3b's block per circuit (:data:`NOTES` ``circuit_section``)."""
    blocks = []
    for drive, item in circuits.items():
        g = DESIGNED_GAINS[drive]
        rows, modes, design = item["rows"], item["modes"], item["design"]
        dd = design["designed"]
        series_note = ""
        if drive == COUPLED_DRIVE:
            paper_wet = coupled["linear"]["paper"]["fixed loads"]
            series_note = "\n" + NOTES["series_unstable"].format(
                growth=f"{paper_wet.pole.real:+.2f}",
                imag=f"{abs(paper_wet.pole.imag):.2f}",
                frequency=f"{paper_wet.frequency:.2f}",
                hunting=f"{coupled['measured']['paper']['frequency']:.2f}",
                free=f"{coupled['measured']['paper, restore unlimited']['frequency']:.2f}",
            )
        blocks.append(
            NOTES["circuit_section"].format(
                drive=drive,
                kp=f"{g.kp:g}",
                ki=f"{g.ki:g}",
                crossover=f"{g.crossover:g}",
                crossover_hz=f"{g.crossover * HZ:.2f}",
                phase_margin=f"{g.phase_margin:g}",
                sampled_margin=f"{dd.phase_margin:.1f}",
                sampled_crossover=_rad(dd.gain_crossover),
                why=g.why,
                worst_designed=_worst(rows["designed"]),
                worst_paper=_worst(rows["paper"]),
                falling_designed=_none(
                    _unstable_points(rows["designed"], modes["designed"], "falling")
                ),
                falling_paper=_none(_unstable_points(rows["paper"], modes["paper"], "falling")),
                series_note=series_note,
                rows=_circuit_rows(rows, modes),
            )
        )
    return "\n\n".join(blocks)


def _pi_form_rows(circuits: dict) -> str:
    return _table_rows(
        (
            drive,
            f"{DESIGNED_GAINS[drive].kp:g}",
            f"{DESIGNED_GAINS[drive].ki:g}",
            f"{item['pi'].phase_margin:.1f} ({item['design']['designed'].phase_margin:.1f})",
            _db(item["pi"].gain_margin),
            _dm(item["pi"].delay_margin),
            _rad(item["pi"].gain_crossover),
            _yes(item["pi"].closed_loop_stable),
            _mode(dominant_mode(item["pi"].closed_loop)),
        )
        for drive, item in circuits.items()
    )


def _coupled_rows(m: dict, lin: dict) -> str:
    rows = []
    for case, what, measured, predicted in COUPLED_ROWS:
        value, of = m[case][measured], PREDICTED[predicted]
        fixed, lt = lin[case]["fixed loads"], lin[case]["load transfer"]
        rows.append(
            (
                case,
                what.format(final=f"{100 * m['designed']['final_creep']:.3f}"),
                f"{value:.3f}",
                f"{of(fixed):.3f} ({_pct_of(value, of(fixed))})",
                f"{of(lt):.3f} ({_pct_of(value, of(lt))})",
            )
        )
    return _table_rows(rows)


def _rig_rows(metrics: dict, p: LocomotiveParameters) -> str:
    keys = [("polach-wet", d) for d in DRIVES] + [("wet", d) for d in DRIVES]
    cells = (
        lambda k, m: (
            f"{(leading_axle_load(p) if k[0] == 'polach-wet' else p.static_axle_load) / 1e3:.0f}"
        ),
        lambda k, m: f"{m['creep_dry'] * 100:.3f}",
        lambda k, m: f"{m['creep_peak'] * 100:.3f}",
        lambda k, m: f"{m['t_peak']:.2f}",
        lambda k, m: f"{m['time_above']:.2f}",
        lambda k, m: f"{m['time_macro']:.3f}",
        lambda k, m: f"{m['creep_wet'] * 100:.3f}",
        lambda k, m: f"{m['torque_dry'] / 1e3:.2f}",
        lambda k, m: f"{m['torque_wet'] / 1e3:.2f}",
        lambda k, m: f"{m['torque_carried'] / 1e3:.2f}",
        lambda k, m: f"{m['torque_peak'] / 1e3:.2f}",
        lambda k, m: _recovery(m),
        lambda k, m: f"{m['creep_after'] * 100:.3f}",
        lambda k, m: f"{m['torque_end'] / m['request_end']:.4f}",
        lambda k, m: f"{m['wall_time']:.1f}",
    )
    assert len(cells) == len(RIG_ROWS)
    return _table_rows(
        (label, *(fmt(k, metrics[k]) for k in keys)) for label, fmt in zip(RIG_ROWS, cells)
    )


def _wet_rows(wet_rows: list) -> str:
    return _table_rows(
        (
            row["condition"],
            row["load_label"],
            f"{row['axle_load'] / 1e3:.0f}",
            f"{row['request'] / 1e3:.1f}",
            f"{row['force_at_threshold'] / 1e3:.1f}",
            f"{row['peak_creep'] * 100:.2f}, {row['peak_force'] / 1e3:.1f}",
            (
                NOTES["steady_above"]
                if math.isnan(row["steady_creep"])
                else f"{row['steady_creep'] * 100:.2f}"
            ),
            (
                "-"
                if math.isnan(row["exceed_below_speed"])
                else f"{row['exceed_below_speed'] * KMH_PER_MS:.1f}"
            ),
        )
        for row in wet_rows
    )


def numbers(results: dict, elapsed: float = float("nan")) -> dict[str, str]:
    """Every field of the template, formatted: {field name: text} (see the module docstring).

    Parameters
    ----------
    results : dict
        The study's results (``analysis.run_study``'s; its ``quick`` flag picks the quick-mode
        notes).
    elapsed : float
        The study's wall time [s] (the report's second paragraph).

    Returns
    -------
    dict
        {field: text} for every field of ``report.md.in``.
    """
    p, quick = results["params"], results["quick"]
    t1, t2, end = results["times"]
    dc, dcd, ac, acd = results["loops"]
    creep, cut, metrics = results["creep"], results["cut"], results["metrics"]
    pw = {d: metrics[("polach-wet", d)] for d in DRIVES}
    paper = {d: metrics[("wet", d)] for d in DRIVES}
    rig = results["rig"]
    wet = {(r["condition"], r["load_label"]): r for r in results["wet_rows"]}
    hold = creep[("dc", "polach-wet", "stable")][1]
    steep = creep[("dc", "dry", "stable")][1]
    stable = [loop for (_, _, side), (_, loop) in creep.items() if side == "stable"]
    leading = leading_axle_load(p)
    torque, motor_speed = study_point()
    robust, st = results["robust"], results["stiffness"]
    summ = {a: checks.ramp_summary(r) for a, r in robust["averaged"].items()}
    worst_ramp = max(max(abs(v["error_min"]), abs(v["error_max"])) for v in summ.values())
    drive_ac = ACDrive()
    rotor_time_constant = drive_ac.motor.params.rotor_time_constant
    detune = robust["detune"]
    gap = max(abs(r["torque_ratio"] / r["textbook_torque_ratio"] - 1) for r in detune)
    step = robust["step"][1]
    analysis, circuits = results["circuits"], results["circuits"]["circuits"]
    cmp = results["coupled"]
    m, lin = cmp["measured"], cmp["linear"]
    paper_fixed = lin["paper"]["fixed loads"]
    fixed_d, lt_d = lin["designed"]["fixed loads"], lin["designed"]["load transfer"]
    free = m["paper, restore unlimited"]["frequency"]
    decay = m["designed"]["decay_time"]
    k = m["designed"]["axle"] + 1
    series = DESIGNED_GAINS[COUPLED_DRIVE]
    circuit_rows = [
        (drive, gs, r)
        for drive, item in circuits.items()
        for gs in GAIN_SETS
        for r in item["rows"][gs]
    ]
    wet_static, wet_leading = wet[("wet", "static")], wet[("wet", "leading axle")]
    polach_leading = wet[("polach-wet", "leading axle")]
    # g = R x request / (J v), the creep loop's gain on the rig
    loop_gain = (
        rig.setup.wheel_radius
        * rig.torque_request(SPEED)
        * rig.setup.gear_ratio
        / (rig.setup.spin_inertia * SPEED)
    )
    form_gap = max(
        abs(item["pi"].phase_margin - item["design"]["designed"].phase_margin)
        for item in circuits.values()
    )
    torque_cut = pw["dc"]["torque_dry"] and 100 * (
        1 - pw["dc"]["torque_wet"] / pw["dc"]["torque_dry"]
    )
    return {
        # the heading and the summary
        "elapsed": f"{elapsed:.0f}",
        "quick_note": NOTES["quick"] if quick else "",
        "dc_bandwidth": f"{dc.bandwidth * HZ:.0f}",
        "ac_bandwidth": f"{ac.bandwidth * HZ:.0f}",
        "dc_delay_phase_margin": f"{dcd.phase_margin:.0f}",
        "dc_delay_gain_margin": _db(dcd.gain_margin),
        "ac_delay_phase_margin": f"{acd.phase_margin:.0f}",
        "ac_delay_gain_margin": _db(acd.gain_margin),
        "ramp_accel_low": f"{robust['accels'][0]:.0f}",
        "ramp_accel_high": f"{robust['accels'][-1]:.0f}",
        "ramp_torque_error": f"{100 * worst_ramp:.1f}",
        "ramp_current_max": f"{max(v['current_max'] for v in summ.values()):.0f}",
        "current_limit": f"{drive_ac.controller.params.max_current:.0f}",
        "stable_gain_margin": _db(min(loop.gain_margin for loop in stable)),
        "stable_phase_margin": f"{min(loop.phase_margin for loop in stable):.0f}",
        "circuits_summary": "; ".join(
            NOTES["circuit_summary"].format(
                drive=drive,
                designed=_worst(item["rows"]["designed"]),
                paper=_worst(item["rows"]["paper"]),
            )
            for drive, item in circuits.items()
        ),
        "summary_hunting": f"{m['paper']['frequency']:.2f}",
        "summary_hunting_linear": f"{paper_fixed.frequency:.2f}",
        "summary_hunting_free": f"{free:.2f}",
        "summary_decay": f"{decay:.1f}",
        "summary_decay_fixed": f"{fixed_d.time_constant:.1f}",
        "summary_decay_transfer": f"{lt_d.time_constant:.1f}",
        "leading_load": f"{leading / 1e3:.0f}",
        "t_wet": f"{t1:g}",
        "t_dry": f"{t2:g}",
        "t_end": f"{end:g}",
        "pw_creep_dry": f"{pw['dc']['creep_dry'] * 100:.2f}",
        "pw_dc_creep_peak": f"{pw['dc']['creep_peak'] * 100:.2f}",
        "pw_ac_creep_peak": f"{pw['ac']['creep_peak'] * 100:.2f}",
        "pw_t_peak": f"{pw['dc']['t_peak']:.2f}",
        "pw_creep_wet": f"{pw['dc']['creep_wet'] * 100:.3f}",
        "pw_torque_dry": f"{pw['dc']['torque_dry'] / 1e3:.2f}",
        "pw_torque_wet": f"{pw['dc']['torque_wet'] / 1e3:.2f}",
        "pw_torque_carried": f"{pw['dc']['torque_carried'] / 1e3:.2f}",
        "pw_torque_change": _pct(pw["dc"]["torque_wet"], pw["dc"]["torque_carried"]),
        "pw_recovery": _recovery(pw["dc"]),
        "pw_creep_after": f"{max(x['creep_after'] for x in pw.values()) * 100:.2f}",
        "paper_creep_peak": f"{paper['dc']['creep_peak'] * 100:.2f}",
        "wet_static_exceed": f"{wet_static['exceed_below_speed'] * KMH_PER_MS:.0f}",
        "polach_static_exceed": (
            f"{wet[('polach-wet', 'static')]['exceed_below_speed'] * KMH_PER_MS:.0f}"
        ),
        "settle_ratio": (f"{cut['DC']['settle'] / max(cut['AC averaged']['settle'], 1e-9):.0f}"),
        "hold_crossover_hz": _hz(hold.gain_crossover),
        # 1. the rig and the models
        "rig_mass": f"{rig.setup.mass / 1e3:.1f}",
        "rig_resistance": f"{rig.setup.resistance / 1e3:.0f}",
        "rig_spin_inertia": f"{rig.setup.spin_inertia:.0f}",
        "rig_deceleration": f"{-float(results['runs'][('polach-wet', 'dc')].acceleration[0]):.3f}",
        "load_transfer": f"{leading_axle_load_transfer(p) / 1e3:.0f}",
        "locomotive": p.name,
        "default_rod_height": f"{LocomotiveParameters().traction_rod_height:g}",
        "default_load_transfer": f"{LEADING_AXLE_LOAD_TRANSFER / 1e3:.1f}",
        "dc_delay": f"{DC_CONVERTER_DELAY * 1e3:.2f}",
        "ac_delay": f"{AC_INVERTER_DELAY * 1e3:.2f}",
        # 2. current loops
        "current_loop_rows": _current_loop_rows(results["loops"]),
        "cut_motor_speed": f"{motor_speed:.0f}",
        "cut_torque": f"{torque:.0f}",
        "cut_torque_after": f"{0.6 * torque:.0f}",
        "cut_rows": _cut_rows(cut),
        "dc_lag": f"{1e3 / dc.bandwidth:.1f}",
        "ac_lag": f"{1e3 / ac.bandwidth:.1f}",
        "ac_over_dc": f"{dc.bandwidth and ac.bandwidth / dc.bandwidth:.0f}",
        "rotor_time_constant": f"{rotor_time_constant:.2f}",
        "flux_bandwidth": f"{drive_ac.controller.params.flux_bandwidth:.0f}",
        "switching_ripple": f"{cut['AC switching (1 kHz PWM)']['ripple']:.0f}",
        "hold_crossover": f"{hold.gain_crossover:.0f}",
        "dc_over_hold": f"{dc.bandwidth / hold.gain_crossover:.0f}",
        "ac_over_hold": f"{ac.bandwidth / hold.gain_crossover:.0f}",
        # 2b. the AC drive
        "top_speed": f"{checks.TOP_SPEED:.0f}",
        "ramp_rows": _ramp_rows(robust, summ),
        "trip_current": f"{drive_ac.controller.trip_current:.0f}",
        "detune_seconds": f"{robust['seconds']:.0f}",
        "detune_time_constants": f"{robust['seconds'] / rotor_time_constant:.1f}",
        "detune_rows": _detune_rows(detune),
        "detune_gap": f"{100 * gap:.2f}",
        "detuning_extremes": _detuning_extremes(detune),
        "delay": f"{robust['delay'] * 1e3:.2f}",
        "undelayed_overshoot": f"{robust['overshoot']['designed without the delay']:.0f}",
        "modulus_optimum": f"{1 / (2 * robust['delay']) * HZ:.0f}",
        "delay_rows": _delay_rows(robust),
        "delay_step_overshoot": f"{100 * (np.max(step) - 4000.0) / 2000.0:.1f}",
        # 2c. stiffness
        "stiffness_torque": f"{st['torque']:.0f}",
        "stiffness_force": f"{st['force'] / 1e3:.1f}",
        "n_series": f"{st['n_series']:.2f}",
        "n_stiff_bus": f"{st['n_stiff_bus']:.2f}",
        "n_induction": f"{st['n_im']:.0f}",
        "induction_slip": f"{100 * st['slip']:.3f}",
        "stiffness_rows": _stiffness_rows(st),
        "stiffness_held": _stiffness_held(st),
        # 3. the creep loop on the rig
        "creep_rows": _creep_rows(creep),
        "steep_bandwidth": _hz(steep.bandwidth),
        "loop_gain": f"{loop_gain:.2f}",
        "pi_rows": _pi_rows(results["pi_loops"]),
        # 3b. every power circuit
        "circuit_load_transfer": f"{LEADING_AXLE_LOAD_TRANSFER / 1e3:.0f}",
        "circuit_speeds": ", ".join(_kmh(v) for v in analysis["speeds"]),
        "circuit_conditions": ", ".join(analysis["conditions"]),
        "circuits_quick_note": NOTES["circuits_quick"] if quick else "",
        "circuit_sections": _circuit_sections(circuits, cmp),
        "phase_crossovers": ", ".join(
            NOTES["phase_crossover"].format(
                drive=drive, hz=_hz(item["design"]["designed"].phase_crossover)
            )
            for drive, item in circuits.items()
        ),
        "dc_paper_crossover": f"{circuits['dc']['design']['paper'].gain_crossover:.0f}",
        "dc_designed_crossover": f"{DESIGNED_GAINS['dc'].crossover:g}",
        "misleading_points": _none(
            [
                NOTES["misleading_point"].format(
                    drive=drive,
                    gain_set=gs,
                    condition=r.condition,
                    speed=_kmh(r.speed),
                    side=r.side,
                    margin=f"{r.phase_margin:.0f}",
                )
                for drive, gs, r in circuit_rows
                if not r.stable and r.phase_margin > 0
            ],
            "no_point",
        ),
        "wrapped_points": _none(
            [
                NOTES["wrapped_point"].format(
                    drive=drive,
                    gain_set=gs,
                    condition=r.condition,
                    speed=_kmh(r.speed),
                    side=r.side,
                )
                for drive, gs, r in circuit_rows
                if _wrapped(r)
            ],
            "none_here",
        ),
        "pi_form_rows": _pi_form_rows(circuits),
        "sample_period": f"{CREEP_SAMPLE_PERIOD * 1e3:g}",
        "form_gap": f"{form_gap:.1f}",
        # 3c. the coupled run
        "coupled_drive": COUPLED_DRIVE,
        "coupled_scenario": COUPLED_SCENARIO,
        "coupled_wet": f"{cmp['wet']:g}",
        "coupled_duration": f"{cmp['duration']:g}",
        "coupled_quick_note": NOTES["coupled_quick"] if quick else "",
        "settle": f"{SETTLE:g}",
        "creep_before": f"{100 * cmp['creep_before']:.1f}",
        "creep_peak": f"{100 * cmp['creep_peak']:.1f}",
        "controlled_axle": f"{k}",
        "controlled_axle_name": NOTES["axle_names"].get(k, ""),
        "controlled_load": f"{cmp['loads'][k - 1] / 1e3:.0f}",
        "axle1_load": f"{cmp['loads'][0] / 1e3:.0f}",
        "detuned_linear": _yes(m["detuned"]["linear"]),
        "coupled_rows": _coupled_rows(m, lin),
        "paper_growth": f"{paper_fixed.pole.real:+.2f}",
        "paper_linear": f"{paper_fixed.frequency:.3f}",
        "paper_hunting": f"{m['paper']['frequency']:.3f}",
        "paper_traction": f"{m['paper']['traction_frequency']:.3f}",
        "paper_excess": f"{100 * (paper_fixed.frequency / m['paper']['frequency'] - 1):.0f}",
        "free_hunting": f"{free:.3f}",
        "free_gap": f"{abs(100 * (free / paper_fixed.frequency - 1)):.1f}",
        "paper_transfer": f"{lin['paper']['load transfer'].frequency:.3f}",
        "designed_decay": f"{decay:.2f}",
        "series_zero": f"{series.ki / series.kp:.2f}",
        "designed_fixed": f"{fixed_d.time_constant:.2f}",
        "designed_fixed_change": _pct_of(decay, fixed_d.time_constant),
        "designed_transfer": f"{lt_d.time_constant:.2f}",
        "designed_transfer_change": _pct_of(decay, lt_d.time_constant),
        "load_per_cut": f"{cmp['load_per_cut'] / 1e3:.0f}",
        "force_per_cut": f"{-cmp['force_per_cut'] / 1e3:.0f}",
        "load_per_force": f"{-cmp['load_per_cut'] / cmp['force_per_cut']:.3f}",
        "load_pattern": f"{cmp['pattern']:.3f}",
        "dc_gain_fixed": f"{cmp['dc_gain']['fixed loads']:.3f}",
        "dc_gain_transfer": f"{cmp['dc_gain']['load transfer']:.3f}",
        "detuned_frequency": f"{m['detuned']['frequency']:.3f}",
        "detuned_sigma": f"{m['detuned']['sigma']:+.2f}",
        "design_margin_transfer": f"{cmp['design_pm']['load transfer']:.0f}",
        "design_margin_fixed": f"{cmp['design_pm']['fixed loads']:.0f}",
        "paper_transfer_growth": f"{lin['paper']['load transfer'].pole.real:+.2f}",
        # 4. the rig runs
        "macro_slip_margin": f"{MACRO_SLIP_MARGIN * 100:.2f}",
        "rig_rows": _rig_rows(metrics, p),
        "request_ratio": f"{polach_leading['request'] / leading:.3f}",
        "polach_peak": f"{polach_leading['peak_force'] / leading:.3f}",
        "polach_peak_creep": f"{polach_leading['peak_creep'] * 100:.1f}",
        "torque_cut": f"{torque_cut:.0f}",
        # 5. the paper's wet set
        "wet_peak_creep": f"{wet_static['peak_creep'] * 100:.2f}",
        "wet_peak_over_request": f"{wet_static['peak_force'] / wet_static['request']:.2f}",
        "wet_steady_creep": f"{wet_static['steady_creep'] * 100:.2f}",
        "wet_leading_steady": f"{wet_leading['steady_creep'] * 100:.2f}",
        "polach_static_steady": f"{wet[('polach-wet', 'static')]['steady_creep'] * 100:.2f}",
        "wet_rows": _wet_rows(results["wet_rows"]),
        # 6. limits
        "switching_cost": f"{results['switching_cost']:.0f}",
        "figure_list": ", ".join(f"`{f}`" for f in figure_files()),
    }


# --- the template ----------------------------------------------------------------------------
def template() -> Template:
    """The report's prose with its fields (``report.md.in`` of the package)."""
    return _template.load("studies.controllers")


def fill(fields: dict) -> str:
    """The template with ``fields`` substituted (KeyError when one is missing)."""
    return _template.fill("studies.controllers", fields)


def render(results: dict, out: Path, started: float | None = None) -> str:
    """Draw the figures into ``out`` (created) and return the report's Markdown
    (``controller_report.md``, written beside them by the caller).

    Parameters
    ----------
    results : dict
        The study's results (``analysis.run_study``'s).
    out : Path
        The report's folder.
    started : float, optional
        ``time.perf_counter()`` when the study started: the report gives the wall time up to
        its figures (none given: nan).

    Returns
    -------
    str
        The report's Markdown.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figures(results, out)
    elapsed = float("nan") if started is None else time.perf_counter() - started
    return fill(numbers(results, elapsed))
