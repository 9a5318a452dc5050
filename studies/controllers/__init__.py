"""Controller design: the drives' current loops, the creep loop on the single-wheelset rig, and
the creep loop of every power circuit with its designed and the paper's gains.

python-control models:

* **current loops** (the DC and the AC drive): the DC armature-current loop and the AC
  field-oriented d/q current loops, as PI x plant (back-EMF and cross-coupling fed forward),
  once as simulated (no converter delay) and once with the converter's dead time
  (``DC_CONVERTER_DELAY``, ``AC_INVERTER_DELAY``, Pade approximations); their closed loops are
  checked against each drive's own ``linearize``;
* **creep loop on the rig** (``exuloco.simulation.rig.Rig.linearize``: wheel spin + drive, train speed
  held) sampled with a zero-order hold at the creep controller's period, closed by the
  controller's discrete PI ``kp + ki dt z/(z - 1)`` times the torque request (the cut
  multiplies it), at dry and wet operating points on both sides of the adhesion peak
  (``operating_points``), with the paper's gains;
* **creep loop of each power circuit** ("dc", "ac", "dc-series", "ac-bogie"): the
  circuit's own slip plant (``exuloco.simulation.slip_design``: operating points from the locomotive and
  the contact model, the plant from the circuit's right-hand side) closed by the circuit's
  designed gains (``drives.slip_gains.DESIGNED_GAINS``, scheduled with speed and request as the
  traction chain schedules them) and by the paper's fixed (20, 200 /s), at 0-115 km/h, dry and
  wet, on the rising side, at the peak and past it (``circuit_check``); the closed loop's
  dominant mode by its residue (``loop_modes``); and the coupled 21-DOF run of the series
  circuit measured against the linear loop (``coupled_run``, ``oscillation_frequency``,
  ``decay_time``, ``damped_oscillation``; ``load_transfer_plant`` adds the traction's load
  transfer the slip plant holds fixed).

Margins, bandwidths and stability come from ``drives.loop_analysis`` (re-exported here:
``margins``, ``bandwidth``, ``LoopAnalysis``, ``analyse``). The report also runs the rig:
dry -> wet at 10 s and wet -> dry at 20 s, for both drives, on Polach's wet set (on the
most-unloaded axle's load, where notch 8 exceeds wet adhesion) and on the paper's Table 3 wet
set (which never reaches the 4 % threshold).

The package:

* :mod:`studies.controllers.analysis`: the computation (the loops, the operating points, the
  circuits' checks and modes, the coupled runs and their measurements, the rig runs, the AC
  drive's checks; ``run_study`` runs everything the report shows). It never imports the
  report.
* :mod:`studies.controllers.report`: the figures, ``numbers()`` (every number, table and
  chosen sentence the report shows, as template fields) and ``render()``, which fills
  ``report.md.in`` (the prose, a :class:`string.Template`).

``write_report(out_dir)`` writes ``controller_report.md`` with its PNG figures beside it;
``python -m studies.controllers --out DIR`` or ``exuloco study controllers --out DIR`` does the
same (``--quick`` for short runs). ``studies.controller_design`` is the old name of this
package, kept as an alias (``python -m studies.controller_design`` runs it too).

Example
-------
>>> loop = current_loop("dc")
>>> round(loop.phase_margin), round(loop.bandwidth / (2 * 3.14159265), 1)
(90, 20.0)
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from exuloco.io import write_text
from studies import _template
from studies.controllers.analysis import (
    AC_INVERTER_DELAY,
    CIRCUIT_SPEEDS,
    CIRCUITS,
    CONDITIONS,
    COUPLED_CASES,
    COUPLED_CONDITION,
    COUPLED_DRIVE,
    COUPLED_PARAMS,
    COUPLED_SCENARIO,
    CREEP_SAMPLE_PERIOD,
    CROSSOVER_SPEED,
    DC_CONVERTER_DELAY,
    DESIGN_POINT,
    DESIGNED_GAINS,
    DETUNED_GAINS,
    DRIVES,
    GAIN_SETS,
    KMH_PER_MS,
    MACRO_SLIP_MARGIN,
    PADE_ORDER,
    PAPER_GAINS,
    SETTLE,
    SPEED,
    UNSEEN_MODE,
    LoopAnalysis,
    Mode,
    OperatingPoint,
    ac_current_closed_loop,
    ac_robustness,
    acd_overshoot,
    adhesion_peak,
    analyse,
    bandwidth,
    circuit_analysis,
    circuit_check,
    circuit_closed_loop,
    circuit_gains,
    circuit_loop,
    circuit_stiffness,
    controlled_axle,
    coupled_comparison,
    coupled_run,
    creep_controller_tf,
    creep_loop,
    creep_loops,
    creep_plant,
    current_loop,
    current_loops,
    cut_figures,
    damped_oscillation,
    decay_time,
    dominant_mode,
    drive_torque_response,
    law_is_linear,
    leading_axle_load,
    linear_prediction,
    load_transfer_plant,
    loop_modes,
    loop_point,
    make_rig,
    margins,
    measure,
    operating_points,
    oscillation_frequency,
    pi_loops,
    point_gains,
    rig_metrics,
    rig_runs,
    run_study,
    sampled_closed_loop,
    set_point_pi_tf,
    slip_loop,
    slip_plant,
    slowest_mode,
    study_point,
    torque_cut,
    wet_change,
    wet_point,
    wet_set_check,
)

#: the report's names the package re-exports, imported on first use (``__getattr__``): the
#: analysis (and whoever imports only it) leaves the report unimported (matplotlib is imported
#: all the same: python-control imports ``matplotlib.pyplot`` itself)
_FROM_REPORT = ("figures", "figure_files", "numbers", "render", "fill", "template", "NOTES")

__all__ = [
    "write_report",
    "main",
    "AC_INVERTER_DELAY",
    "CIRCUIT_SPEEDS",
    "CIRCUITS",
    "CONDITIONS",
    "COUPLED_CASES",
    "COUPLED_CONDITION",
    "COUPLED_DRIVE",
    "COUPLED_PARAMS",
    "COUPLED_SCENARIO",
    "CREEP_SAMPLE_PERIOD",
    "CROSSOVER_SPEED",
    "DC_CONVERTER_DELAY",
    "DESIGN_POINT",
    "DESIGNED_GAINS",
    "DETUNED_GAINS",
    "DRIVES",
    "GAIN_SETS",
    "KMH_PER_MS",
    "MACRO_SLIP_MARGIN",
    "PADE_ORDER",
    "PAPER_GAINS",
    "SETTLE",
    "SPEED",
    "UNSEEN_MODE",
    "LoopAnalysis",
    "Mode",
    "OperatingPoint",
    "ac_current_closed_loop",
    "ac_robustness",
    "acd_overshoot",
    "adhesion_peak",
    "analyse",
    "bandwidth",
    "circuit_analysis",
    "circuit_check",
    "circuit_closed_loop",
    "circuit_gains",
    "circuit_loop",
    "circuit_stiffness",
    "controlled_axle",
    "coupled_comparison",
    "coupled_run",
    "creep_controller_tf",
    "creep_loop",
    "creep_loops",
    "creep_plant",
    "current_loop",
    "current_loops",
    "cut_figures",
    "damped_oscillation",
    "decay_time",
    "dominant_mode",
    "drive_torque_response",
    "law_is_linear",
    "leading_axle_load",
    "linear_prediction",
    "load_transfer_plant",
    "loop_modes",
    "loop_point",
    "make_rig",
    "margins",
    "measure",
    "operating_points",
    "oscillation_frequency",
    "pi_loops",
    "point_gains",
    "rig_metrics",
    "rig_runs",
    "run_study",
    "sampled_closed_loop",
    "set_point_pi_tf",
    "slip_loop",
    "slip_plant",
    "slowest_mode",
    "study_point",
    "torque_cut",
    "wet_change",
    "wet_point",
    "wet_set_check",
    *_FROM_REPORT,
]


__getattr__ = _template.lazy_report(__name__, _FROM_REPORT)


def write_report(out_dir, quick: bool = False) -> Path:
    """Run the analysis and the rig, write ``controller_report.md`` and figures into ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Directory (created if missing) for the report and its PNG figures.
    quick : bool
        Short rig runs (changes at 1 s and 2 s, 3 s in all) for tests; the full report uses
        10 s and 20 s, 30 s in all.

    Returns
    -------
    Path of the Markdown report.
    """
    from studies.controllers.report import render

    start = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results = run_study(quick)
    return write_text(out / "controller_report.md", render(results, out, start))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m studies.controllers", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--quick", action="store_true", help="short rig runs (for tests)")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    path = write_report(args.out, quick=args.quick)
    print(f"wrote {path} in {time.perf_counter() - start:.1f} s")
    return 0
