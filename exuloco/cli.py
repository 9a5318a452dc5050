"""Command line: the one place where km/h, kN and % cross into the SI core."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from drives.adhesion_control import CONTROLLERS
from drives.circuits import CIRCUITS
from exuloco.defaults import DEFAULT_STEP
from exuloco.io import check_writable


def _contact_curves(args) -> int:
    from contact import CONDITIONS
    from exuloco.inputs.parameters import parameter_set
    from exuloco.plotting.adhesion import plot_adhesion_curves, plot_peak_adhesion

    params = parameter_set(args.params)
    names = args.conditions or list(CONDITIONS)
    written = [plot_adhesion_curves(name, params, args.out) for name in names]
    written.append(plot_peak_adhesion(names, params, args.out))
    for path in written:
        print(path)
    return 0


class ProgressBar:
    """A one-line progress bar on stderr: simulated time against the duration."""

    def __init__(self, label: str, width: int = 30, stream=None):
        self.label, self.width = label, width
        self.stream = stream if stream is not None else sys.stderr

    def __call__(self, t: float, duration: float) -> None:
        done = min(max(t / duration, 0.0), 1.0)
        bar = "#" * int(done * self.width)
        self.stream.write(f"\r{self.label} [{bar:<{self.width}}] {t:5.1f}/{duration:g} s")
        if done >= 1.0:
            self.stream.write("\n")
        self.stream.flush()


def _key_values(items, option: str) -> dict:
    """{key: float} from KEY=VALUE strings (a number, or a name for text options)."""
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"{option} {item!r}: give KEY=VALUE")
        try:
            out[key.strip()] = float(value)
        except ValueError:
            out[key.strip()] = value.strip()
    return out


def _simulate(args) -> int:
    if args.out is not None:
        check_writable(args.out)

    from exuloco.inputs.scenario_files import scenario_or_file
    from exuloco.simulation.run import simulate
    from exuloco.sweeps.cases import cut

    chosen = scenario_or_file(args.scenario)
    if args.duration is not None:  # a shorter look: later changes and phases dropped
        if not 0 < args.duration <= chosen.duration:
            raise ValueError(
                f"--duration = {args.duration} s is outside the allowed range "
                f"(0, {chosen.duration:g}] s of scenario {args.scenario!r}"
            )
        chosen = cut(chosen, args.duration, min(chosen.settling_time, 0.5 * args.duration))
    progress = None if args.quiet else ProgressBar(f"{args.scenario} {args.drive.upper()}")
    result = simulate(
        chosen,
        drive=args.drive,
        params=args.params,
        fidelity=args.fidelity,
        step=args.step_ms / 1e3,
        output_step=args.output_step,
        progress=progress,
        slip_control=args.slip_control,
        controller=args.controller,
        controller_params=_key_values(args.controller_param, "--controller-param"),
        drive_params=_key_values(args.drive_param, "--drive-param"),
    )
    summary = result.summary()
    if args.out is not None:
        result.save(args.out, format=args.format)
    if args.json:
        args.json_result = summary  # printed by main, with the run's warnings
        return 0
    print(
        f"{summary['drive'].upper()} on {summary['scenario']} ({summary['fidelity']}), "
        f"locomotive {summary['locomotive']} ({summary['locomotive_sha256']}): "
        f"{summary['simulated_time_s']:.4g} s simulated in {summary['wall_time_s']:.2f} s "
        f"(wall/simulated {summary['real_time_factor']:.3f}); final speed "
        f"{summary['final_speed_kmh']:.2f} km/h"
    )
    print(
        f"{'phase':>14s} {'axle':>4s} {'creep %':>8s} {'traction kN':>11s} "
        f"{'wear index N/mm2':>16s} {'wear g/s':>9s}"
    )
    for name, row in summary["phases"].items():
        for axle in range(6):
            print(
                f"{name:>14s} {axle + 1:>4d} {row['creep_percent_mean'][axle]:8.3f} "
                f"{row['traction_kN_mean'][axle]:11.2f} {row['wear_index_mean'][axle]:16.3f} "
                f"{row['wear_rate_g_s_mean'][axle]:9.3f}"
            )
    for key, label in (("wear_mass_g", "paper k0 law"), ("wear_mass_t_gamma_g", "T-gamma")):
        if key in summary:
            print(
                f"wear mass per axle [g], {label}: " + ", ".join(f"{m:.4g}" for m in summary[key])
            )
    if args.out is not None:
        print(f"written: {args.out}")
    return 0


def _params(args) -> int:
    from exuloco.inputs.parameters import PARAMETER_SETS, parameter_set

    if args.curve is not None:
        from exuloco.plotting.effort_curve import effort_curve, table_text, write_curve

        p = parameter_set(args.curve)
        print(
            f"tractive effort of {p.name!r} [kN] (envelope per notch, continuous rating, "
            "adhesion limits):"
        )
        print(table_text(effort_curve(p)))
        if args.out is not None:
            for path in write_curve(p, args.out):
                print(f"written: {path}")
        return 0
    if args.show is None:
        print("parameter sets: " + ", ".join(PARAMETER_SETS) + " (or a locomotive .toml file)")
        return 0
    p = parameter_set(args.show)
    print(
        f"parameter set {p.name!r} (origin: given = set or file, derived = from its rule, "
        "assumed = no public value)"
    )
    print(f"{'field':>28s} {'value':>14s} {'unit':>10s} {'origin':>8s}  source")
    for row in p.describe():
        if row["name"] == "name":
            continue
        origin = row["origin"]
        source = (
            row["source"] if not origin.startswith("derived") else origin.removeprefix("derived: ")
        )
        print(
            f"{row['name']:>28s} {row['value']:>14.6g} {row['unit']:>10s} "
            f"{origin.split(':')[0]:>8s}  {source}"
        )
    return 0


#: the entry-point group through which the CLI finds the studies (pyproject.toml): each entry
#: is a ``write_report(out, ...)`` returning the report's path; the CLI never imports studies
STUDY_GROUP = "exuloco.studies"
#: the ``study`` options, by the keyword of ``write_report`` they set
STUDY_OPTIONS = {"params": "--params", "reuse": "--reuse", "with_map": "--map", "quick": "--quick"}


def studies() -> dict:
    """{name: entry point} of the installed studies (the group ``STUDY_GROUP``)."""
    from importlib.metadata import entry_points

    return {e.name: e for e in entry_points(group=STUDY_GROUP)}


def _study(args) -> int:
    import inspect

    found = studies()
    if args.study not in found:
        raise ValueError(
            f"study {args.study!r} is not installed; installed: " + ", ".join(sorted(found))
        )
    given = {
        "params": args.params,
        "reuse": args.reuse or None,
        "with_map": args.map or None,
        "quick": args.quick or None,
    }
    given = {k: v for k, v in given.items() if v is not None}
    write_report = found[args.study].load()
    accepted = inspect.signature(write_report).parameters
    for keyword in given:
        if keyword not in accepted:
            takers = sorted(
                name
                for name, entry in found.items()
                if keyword in inspect.signature(entry.load()).parameters
            )
            raise ValueError(
                f"{STUDY_OPTIONS[keyword]} does not apply to the {args.study!r} "
                f"study; it applies to: {', '.join(takers)}"
            )
    if "params" in given:
        from exuloco.inputs.parameters import parameter_set

        parameter_set(args.params)  # an unknown set or a bad file is refused before any run
    print(write_report(args.out, **given))
    return 0


def _sweep(args) -> int:
    check_writable(args.out)
    from exuloco.sweeps.runner import SERIAL, parse_grid, sweep

    grid = parse_grid(args.param or [])
    if args.duration is not None:
        grid["duration"] = [args.duration]
    if not grid:
        raise ValueError("give at least one --param NAME=VALUES (or --duration S)")
    drives = [d.strip() for d in args.drive.split(",") if d.strip()]
    client = SERIAL if args.serial else args.scheduler
    options = {"step": args.step_ms / 1e3}
    if args.output_step is not None:
        options["output_step"] = args.output_step
    table = sweep(
        args.scenario,
        grid,
        drive=drives,
        params=args.params,
        client=client,
        out=args.out,
        progress=not args.quiet,
        options=options,
        workers=args.workers,
    )
    print(
        f"{len(table.cases)} cases: {table.ran} run, {table.reused} read back, "
        f"{len(table.failed)} failed"
    )
    names = table.columns[1 : table.columns.index("drive")]  # the override columns
    for case in table.cases:
        outcome = table.outcomes[case.case_id]
        values = " ".join(f"{n}={case.overrides.get(n)}" for n in names)
        if outcome["status"] == "ok":
            mass = sum(outcome["summary"]["wear_mass_g"])
            detail = f"wear {mass:.3f} g (6 axles), {outcome['wall_time_s']:.1f} s"
        else:
            detail = f"FAILED: {outcome['error']}"
        print(f"  {case.case_id} {case.drive.upper()} {values}: {detail}")
    for path in table.files:
        print(f"written: {path}")
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (exit 2): the usage is one ``--help`` away."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


#: the power circuits, as --help tells them
DRIVE_HELP = {
    "dc": "the paper's drive: a DC motor per axle on its own chopper (fixed field)",
    "ac": "an induction motor per axle on its own inverter (field-oriented control)",
    "dc-series": "six series-wound DC motors in parallel on one main alternator "
    "(the GT46C family's circuit)",
    "ac-bogie": "one inverter per bogie feeding its three induction motors",
}
#: the studies, as --help tells them
STUDY_HELP = {
    "wear": "the dry-wet-dry wear study: every circuit on the paper's scenarios, the AC-"
    "against-DC verdict, figures and a Markdown report (about 3 minutes)",
    "start": "a 4,500 t start from standstill to 20 km/h on dry, wet and leaf-covered rail: "
    "time, effort, wear per circuit (about 1.5 minutes; --map adds the speed map)",
    "controllers": "the current loops, the creep loop on the single-wheelset rig and on "
    "every circuit with its designed and the paper's gains (python-control)",
    "control": "traction against wear: every adhesion controller on every circuit on "
    "dry-wet-dry (Polach's wet set), and the wear-aware front",
    "dc-circuit": "the DC power circuit's assumed parameters one at a time: how the result moves",
    "sensitivity": "wear and traction over a creep-threshold x speed grid, AC against DC "
    "(a Dask sweep, heat maps)",
    "uncertainty": "Morris screening and Sobol' indices of the verdicts over the assumption "
    "register (SALib on Dask; --quick for the smoke-test budget)",
}


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Help with the defaults that are values shown, and the epilogs' line breaks kept."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (
            action.default not in (None, False, argparse.SUPPRESS)
            and "%(default)" not in text
            and action.option_strings
        ):
            text += " (default: %(default)s)"
        return text


def _choices_text(table: dict) -> str:
    import textwrap

    return "\n".join(
        textwrap.fill(text, 88, initial_indent=f"  {name:<12s} ", subsequent_indent=" " * 15)
        for name, text in table.items()
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="exuloco",
        description=__doc__,
        formatter_class=_Formatter,
        epilog="each command has its own --help. Exit codes: 0 done, 2 refused "
        "input (one line, nothing written), 3 a simulation failed, 130 "
        "interrupted.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def command(name, help, epilog=None):
        return sub.add_parser(
            name, help=help, description=help, epilog=epilog, formatter_class=_Formatter
        )

    curves = command(
        "contact-curves",
        "plot Polach adhesion curves (PNG), one per condition and the peak adhesion of all",
    )
    curves.add_argument("--out", type=Path, required=True, help="output folder")
    curves.add_argument(
        "--params", default="gt46ace", help="parameter set name or a locomotive .toml file"
    )
    curves.add_argument("--conditions", nargs="*", help="friction conditions (default: all)")
    curves.set_defaults(func=_contact_curves)

    sim = command(
        "simulate",
        "run one scenario with one drive; print the phase statistics "
        "(or one JSON object) and save the series",
        epilog="drives:\n" + _choices_text(DRIVE_HELP) + "\n\nseries and their "
        "units: docs/SERIES.md; scenario files: docs/SCENARIOS.md",
    )
    sim.add_argument(
        "--drive", choices=tuple(CIRCUITS), default="dc", help="power circuit (see below)"
    )
    sim.add_argument(
        "--scenario",
        default="dry-wet-dry",
        help="preset name (dry-wet, dry-wet-dry, ...-polach, ...-track, start-dry, "
        "start-wet, start-leaves, ...) or a scenario file FILE.toml",
    )
    sim.add_argument(
        "--fidelity",
        choices=("averaged", "switching"),
        default="averaged",
        help="the converters as averaged models, or with their PWM switching "
        "(slower, with the ripple)",
    )
    sim.add_argument(
        "--params",
        default="gt46ace",
        help="parameter set name (gt46ace, ac4400cw, ...) or a locomotive .toml file",
    )
    sim.add_argument(
        "--step-ms", type=float, default=DEFAULT_STEP * 1e3, help="mechanical step [ms], 0.1-5"
    )
    sim.add_argument(
        "--output-step",
        type=float,
        metavar="S",
        default=None,
        help="spacing of the stored series [s], a multiple of the step, up to 1 s "
        "(default: the step); a long run needs a coarser one (2 ms stores about "
        "7 kB a row: 12.6 GB an hour)",
    )
    sim.add_argument(
        "--slip-control",
        choices=("axle", "common"),
        default=None,
        help="creep cut per axle, or the worst axle's cut for all (default: the "
        "circuit's own actuators)",
    )
    sim.add_argument(
        "--controller",
        choices=tuple(CONTROLLERS),
        default="threshold",
        help="adhesion controller (threshold: the paper's law)",
    )
    sim.add_argument(
        "--controller-param",
        action="append",
        metavar="KEY=VALUE",
        help="a controller parameter, e.g. set_point=0.03, or gains=paper for the "
        "paper's fixed PI gains instead of the circuit's designed ones "
        "(repeatable)",
    )
    sim.add_argument(
        "--drive-param",
        action="append",
        metavar="KEY=VALUE",
        help="a drive parameter, e.g. excitation_time_constant=0.1 (repeatable)",
    )
    sim.add_argument(
        "--duration",
        type=float,
        metavar="S",
        help="simulate only the first S seconds (default: the scenario's)",
    )
    sim.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="write series.npz (or .mat), summary.json, phases.csv here",
    )
    sim.add_argument(
        "--format",
        choices=("npz", "mat"),
        default="npz",
        help="series file: series.npz (numpy) or series.mat (MATLAB, scipy.io)",
    )
    sim.add_argument(
        "--json",
        action="store_true",
        help="print exactly one JSON object (the summary, or the error) with the run's warnings",
    )
    sim.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bar and no warnings on stderr (errors only)",
    )
    sim.set_defaults(func=_simulate)

    par = command(
        "params",
        "list the parameter sets, show one with units, origins and "
        "sources, or draw its tractive-effort curve",
    )
    par.add_argument("--show", metavar="NAME|FILE", help="a set name or a locomotive .toml file")
    par.add_argument(
        "--curve",
        metavar="NAME|FILE",
        help="print the tractive-effort curve of a "
        "set or file (with --out DIR: a CSV table and a PNG)",
    )
    par.add_argument("--out", metavar="DIR", help="folder for --curve's table and plot")
    par.set_defaults(func=_params)

    study = command(
        "study",
        "run a study and write its Markdown report with figures",
        epilog="studies:\n" + _choices_text(STUDY_HELP),
    )
    study.add_argument(
        "study",
        choices=tuple(STUDY_HELP),
        help="the study (see below; each is an entry point of the group exuloco.studies)",
    )
    study.add_argument("--out", type=Path, required=True, help="output folder")
    study.add_argument(
        "--map",
        action="store_true",
        help="start: also compute the speed-range map (about 7 minutes)",
    )
    study.add_argument(
        "--params",
        metavar="NAME|FILE",
        default=None,
        help="wear, start, sensitivity: a parameter set or a locomotive .toml file "
        "(default: gt46ace; e.g. ac4400cw, gt46ace-high-rod)",
    )
    study.add_argument(
        "--quick",
        action="store_true",
        help="uncertainty: the smoke-test budget (two factors, about 3 minutes)",
    )
    study.add_argument(
        "--reuse",
        action="store_true",
        help="wear: load runs already saved in OUT/runs instead of re-running",
    )
    study.set_defaults(func=_study)

    sw = command(
        "sweep",
        "run a parameter grid on Dask; write sweep.csv, sweep.parquet and "
        "one folder per case (finished cases are reused)",
        epilog="drives:\n" + _choices_text(DRIVE_HELP),
    )
    sw.add_argument(
        "--scenario", default="dry-wet-polach", help="base preset name or scenario file FILE.toml"
    )
    sw.add_argument(
        "--drive", default="dc", help="drives, comma separated, of: " + ", ".join(CIRCUITS)
    )
    sw.add_argument(
        "--param",
        action="append",
        metavar="NAME=VALUES",
        help="a grid axis: NAME=a:b:n (linspace) or NAME=v1,v2,...; repeat to "
        "cross (names: any LocomotiveParameters or Scenario field, speed_kmh, "
        "wet_condition, wet_patch_length_m, fidelity, step, max_creep, ...)",
    )
    sw.add_argument(
        "--params", default="gt46ace", help="base parameter set name or a locomotive .toml file"
    )
    sw.add_argument(
        "--duration",
        type=float,
        metavar="S",
        help="cut the scenario at S seconds (phases clipped, later ones dropped)",
    )
    sw.add_argument(
        "--step-ms", type=float, default=DEFAULT_STEP * 1e3, help="mechanical step [ms], 0.1-5"
    )
    sw.add_argument(
        "--output-step",
        type=float,
        metavar="S",
        default=None,
        help="spacing of each case's stored series [s] (default: the step)",
    )
    sw.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        help="sweep.csv, sweep.parquet, cases/<id>/ (finished cases are reused)",
    )
    sw.add_argument(
        "--scheduler",
        metavar="ADDR",
        help="Dask scheduler tcp://HOST:PORT (default: a local cluster)",
    )
    sw.add_argument(
        "--workers", type=int, help="local cluster worker processes (default: one per core)"
    )
    sw.add_argument(
        "--serial",
        action="store_true",
        help="no Dask: run the cases one after another in this process",
    )
    sw.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bar and no warnings on stderr (errors only)",
    )
    sw.set_defaults(func=_sweep)

    # modes: modal analysis (exuloco.locomotive.modal) and the Table 2 report (studies/modal)
    def _modes(args) -> int:
        from exuloco.locomotive.modal import format_summary, modes_summary

        if args.report is not None:  # the modal validation report: a study, found by name
            write_report = studies()["modal"].load()
            path = write_report(args.report, args.params, args.speed_kmh)
            print(path, file=sys.stderr if args.json else sys.stdout)
        summary = modes_summary(args.params, args.speed_kmh)
        if args.json:
            args.json_result = summary
        elif args.report is None:
            print(format_summary(summary))
        return 0

    modes = command(
        "modes",
        "modes at a running point (damped, with creep) beside the paper's Table 2; Markdown report",
    )
    modes.add_argument(
        "--params", default="gt46ace", help="parameter set name (gt46ace, gt46ace-table2)"
    )
    modes.add_argument(
        "--speed-kmh",
        type=float,
        default=45.0,
        help="running speed [km/h] "
        "with the notch-8 torque; 0 = at rest, undamped (not with --report)",
    )
    modes.add_argument(
        "--report",
        type=Path,
        metavar="DIR",
        help="write DIR/modal_report.md and its PNGs; print its path (to stderr with --json)",
    )
    modes.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object: modes, paper_table2, operating_point",
    )
    modes.set_defaults(func=_modes)
    from exuloco.plotting.runs import add_parser as add_plot_parser

    add_plot_parser(sub)
    return parser


#: exit code of a command stopped by SIGINT (Ctrl-C): 128 + 2, as shells report it
INTERRUPTED = 130


def _one_line(err) -> str:
    """An error's message on one line: its first line, and the cause where that line only
    introduces it (Exudyn's "Error in Python USER FUNCTION ...:" then "ZeroDivisionError: ...")."""
    lines = [line.strip() for line in str(err).splitlines() if line.strip()] or [repr(err)]
    return f"{lines[0]} {lines[1]}" if len(lines) > 1 and lines[0].endswith(":") else lines[0]


def _interrupted(args) -> int:
    if not getattr(args, "quiet", True):
        sys.stderr.write("\n")  # end a progress bar's line
    kept = {
        "simulate": "; no partial file was written",
        "sweep": "; finished cases are kept: rerun the same command to resume",
    }
    print(f"exuloco {args.command}: interrupted{kept.get(args.command, '')}", file=sys.stderr)
    return INTERRUPTED


def _warning_line(caught) -> str:
    """A caught warning on one line, its category first."""
    return f"{caught.category.__name__}: {_one_line(caught.message)}"


def _finish(args, code: int, error: dict | None, caught: list) -> int:
    """Report the run: with ``--json`` exactly one JSON object on stdout (the result, or the
    error), with the warnings in it; else each warning one line on stderr unless ``--quiet``."""
    import json

    lines = [_warning_line(w) for w in caught]
    if getattr(args, "json", False):
        if code == INTERRUPTED:
            error = {"error": "interrupted", "kind": "interrupted", "exit_code": INTERRUPTED}
        out = dict(error) if error is not None else dict(getattr(args, "json_result", {}))
        out["warnings"] = lines
        print(json.dumps(out))
    elif not getattr(args, "quiet", False):
        for line in lines:
            print(f"exuloco {args.command}: warning: {line}", file=sys.stderr)
    if error is not None and code != INTERRUPTED and not getattr(args, "json", False):
        print(f"exuloco {args.command}: {error['kind']}: {error['error']}", file=sys.stderr)
    return code


def main(argv=None) -> int:
    import os
    import warnings

    os.environ.setdefault("MPLBACKEND", "Agg")  # files only: no window, whatever the desktop
    args = build_parser().parse_args(argv)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        warnings.filterwarnings("ignore", category=DeprecationWarning)
        with _stdout_to_stderr(getattr(args, "json", False)):
            code, error = _run(args)
    return _finish(args, code, error, caught)


@contextlib.contextmanager
def _stdout_to_stderr(active: bool):
    """With ``--json``, everything printed while the command runs goes to stderr, Exudyn's C++
    core included (its solver prints on file descriptor 1): stdout then holds the one JSON
    object only."""
    if not active:
        yield
        return
    import os

    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # pragma: no cover - no descriptor 1 (an embedded interpreter)
        with contextlib.redirect_stdout(sys.stderr):
            yield
        return
    os.dup2(2, 1)
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _run(args) -> tuple[int, dict | None]:
    """(exit code, error object or None) of the parsed command."""
    import signal
    import threading

    # Ctrl-C raises KeyboardInterrupt; raised in a user function inside Exudyn's solver it
    # comes back as a RuntimeError, so the interrupt is noted here and reported as itself
    interrupts: list = []

    def on_sigint(signum, frame):
        interrupts.append(signum)
        signal.default_int_handler(signum, frame)

    own = (
        threading.current_thread() is threading.main_thread()
        and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    )
    if own:
        signal.signal(signal.SIGINT, on_sigint)
    try:
        # every subcommand that writes: its output path checked before any work
        for option in ("out", "report"):
            if getattr(args, option, None) is not None:
                check_writable(Path(getattr(args, option)), f"--{option}")
        code = args.func(args)
    except KeyboardInterrupt:
        return _interrupted(args), None
    except (ValueError, KeyError, TypeError) as err:
        if interrupts:
            return _interrupted(args), None
        return 2, {"error": _one_line(err), "kind": "error", "exit_code": 2}
    except RuntimeError as err:  # SimulationDiverged, ModelDivergence: nothing was written
        if interrupts:
            return _interrupted(args), None
        return 3, {"error": _one_line(err), "kind": "simulation failed", "exit_code": 3}
    except Exception:
        if interrupts:
            return _interrupted(args), None
        raise
    finally:
        if own:
            signal.signal(signal.SIGINT, signal.default_int_handler)
    return (_interrupted(args), None) if interrupts else (code, None)


if __name__ == "__main__":
    sys.exit(main())
