"""Property-based tests of the error contract on random input (issue 13): every random
scenario, parameter set, scenario file or command line is either accepted and runs, or
refused with a ValueError naming the field (a one-line message and exit 2 on the CLI);
never an unnamed exception or a traceback.

Default run: a bounded number of examples; ``-m slow`` runs the deeper variant."""

import dataclasses
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exuloco import LocomotiveParameters, SimulationDiverged, simulate
from exuloco.cli import main as cli_main
from exuloco.inputs.scenario import Scenario, scenario
from exuloco.inputs.scenario_files import scenario_from_toml

FAST = settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
DEEP = settings(
    max_examples=300,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.integers(-(10**6), 10**6),
    st.sampled_from([0, -1, 1e-9, 1e9]),
    st.booleans(),
    st.text(max_size=3),
    st.none(),
)
#: a field and its label as an error must name it
SCENARIO_FIELDS = (
    "initial_speed",
    "duration",
    "notch",
    "load_force",
    "load_mass",
    "settling_time",
    "train_length",
    "stop_speed",
)


def _names_the_field(err: Exception, *names: str) -> bool:
    text = str(err)
    return any(re.search(rf"\b{re.escape(n)}\b", text) for n in names)


def _short_run(sc: Scenario, **kw):
    """0.2 s of ``sc`` (phases and later events dropped)."""
    from exuloco.sweeps.cases import cut

    try:
        sc = cut(sc, 0.2, 0.0).replace(stop_speed=None)
    except ValueError:
        return  # a stop speed or event the cut cannot keep: the scenario itself was accepted
    try:
        simulate(sc, drive="dc", **kw)
    except (ValueError, SimulationDiverged) as err:  # named refusals and named divergences
        assert str(err), "an error without a message"


def _scenario_property(field, value):
    try:
        sc = Scenario("random", **{field: value})
    except ValueError as err:
        assert _names_the_field(err, f"Scenario.{field}", field), str(err)
        return
    _short_run(sc)


@FAST
@given(field=st.sampled_from(SCENARIO_FIELDS), value=numbers)
def test_a_random_scenario_field_is_accepted_and_runs_or_refused_naming_it(field, value):
    _scenario_property(field, value)


@pytest.mark.slow
@DEEP
@given(field=st.sampled_from(SCENARIO_FIELDS), value=numbers)
def test_a_random_scenario_field_deep(field, value):
    _scenario_property(field, value)


PARAM_FIELDS = tuple(f.name for f in dataclasses.fields(LocomotiveParameters) if f.name != "name")


def _parameter_property(field, value, run):
    try:
        p = LocomotiveParameters().replace(**{field: value})
    except (ValueError, TypeError) as err:
        assert isinstance(err, ValueError), f"{type(err).__name__}: {err}"
        assert _names_the_field(err, field), str(err)
        return
    if run:
        _short_run(scenario("dry-wet-polach"), params=p)


@FAST
@given(field=st.sampled_from(PARAM_FIELDS), value=numbers)
def test_a_random_parameter_is_accepted_or_refused_naming_it(field, value):
    _parameter_property(field, value, run=False)


@FAST
@given(field=st.sampled_from(PARAM_FIELDS), scale=st.floats(0.5, 2.0))
def test_a_scaled_parameter_set_runs_or_is_refused_naming_the_field(field, scale):
    value = getattr(LocomotiveParameters(), field)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        _parameter_property(field, value * scale, run=True)


@pytest.mark.slow
@DEEP
@given(field=st.sampled_from(PARAM_FIELDS), value=numbers)
def test_a_random_parameter_deep(field, value):
    _parameter_property(field, value, run=False)


toml_values = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.integers(-100, 100),
    st.text(max_size=8),
    st.booleans(),
)
tables = st.fixed_dictionaries(
    {},
    optional={
        "scenario": st.dictionaries(
            st.sampled_from(list(SCENARIO_FIELDS) + ["name", "speed", "stop_speed_kmh"]),
            toml_values,
            max_size=4,
        ),
        "resistance": st.dictionaries(
            st.sampled_from(["a", "b", "c", "x", "source"]), toml_values, max_size=3
        ),
        "grade": st.lists(
            st.dictionaries(
                st.sampled_from(["position", "gradient", "slope"]), toml_values, max_size=2
            ),
            max_size=2,
        ),
        "friction": st.dictionaries(
            st.sampled_from(["kind", "initial", "patches"]),
            st.one_of(st.sampled_from(["time", "track", "dry", "leaves", "mud"]), toml_values),
            max_size=2,
        ),
        "notch_changes": st.lists(
            st.dictionaries(st.sampled_from(["time", "notch"]), toml_values, max_size=2), max_size=2
        ),
        "weather": st.just({"rain": True}),
    },
)


@FAST
@given(data=tables)
def test_a_random_scenario_file_is_accepted_or_refused_naming_the_file(data):
    try:
        scenario_from_toml(data, "random.toml")
    except ValueError as err:
        assert str(err).startswith("scenario file random.toml: "), str(err)


VOCAB = [
    "--drive",
    "dc",
    "ac",
    "dc-series",
    "ac-bogie",
    "maglev",
    "--scenario",
    "dry-wet",
    "start-dry",
    "nope",
    "x.toml",
    "--fidelity",
    "switching",
    "--step-ms",
    "2",
    "-1",
    "abc",
    "--controller",
    "pi",
    "fuzzy",
    "--controller-param",
    "set_point=0.03",
    "gain=x",
    "--drive-param",
    "bogus=1",
    "--params",
    "gt46ace",
    "ac4400cw",
    "heavy.toml",
    "--json",
    "--format",
    "mat",
    "csv",
    "--slip-control",
    "common",
    "axle",
    "--duration",
    "0",
    "1e9",
    "--show",
    "--curve",
    "--param",
    "notch=1,2",
    "creep_threshold=a:b",
    "--output-step",
    "0.004",
    "0.003",
    "--out",
    "--report",
    "GOOD_DIR",
    "BAD_DIR",
    "--series",
    "creep",
    "crep",
    "RUN_DIR",
    "wear",
    "start",
    "uncertainty",
    "--quick",
    "--reuse",
    "--map",
    "--speed-kmh",
    "45",
    "--conditions",
    "dry",
    "leafs",
]
#: every subcommand, and one that does not exist
COMMANDS = ["simulate", "params", "sweep", "study", "modes", "contact-curves", "plot", "bogus"]


@pytest.fixture
def quick_commands(monkeypatch):
    """The studies' and the figures' work replaced by a stand-in that only answers: the
    property is about the command line, and each of these runs for minutes or seconds (their
    own tests run them)."""
    import importlib

    for module in (
        "studies.wear",
        "studies.start_study",
        "studies.uncertainty",
        "studies.control",
        "studies.controllers",
        "studies.dc_circuit",
        "studies.sensitivity",
        "studies.modal_validation",
    ):
        monkeypatch.setattr(
            importlib.import_module(module), "write_report", lambda out, *a, **k: str(out)
        )
    import exuloco.plotting.adhesion

    monkeypatch.setattr(exuloco.plotting.adhesion, "plot_adhesion_curves", lambda name, p, out: out)
    monkeypatch.setattr(exuloco.plotting.adhesion, "plot_peak_adhesion", lambda names, p, out: out)


def _paths(extra, tmp_path):
    """The vocabulary's placeholders as real paths: a folder one can write, one under a file
    (never creatable), a saved run."""
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    names = {
        "GOOD_DIR": str(tmp_path / "good"),
        "BAD_DIR": str(blocker / "out"),
        "RUN_DIR": str(_saved_run(tmp_path)),
    }
    return [names.get(word, word) for word in extra]


def _saved_run(tmp_path):
    import numpy as np

    from exuloco.simulation.results import Results

    folder = tmp_path / "run"
    if not (folder / "summary.json").exists():
        t = np.linspace(0.0, 1.0, 11)
        series = {
            "vehicle_speed": np.full(11, 12.5),
            "creep": np.full((11, 6), 0.01),
            "tangential_force": np.full((11, 6), 30e3),
            "wear_index": np.full((11, 6), 1e6),
            "wear_rate": np.zeros((11, 6)),
            "normal_force": np.full((11, 6), 2.2e5),
        }
        Results(t, series, Scenario("p", duration=1.0, settling_time=0.0), drive="dc").save(folder)
    return folder


def _cli_property(command, extra, tmp_path, capsys):
    extra = _paths(extra, tmp_path)
    if command == "simulate":
        argv = ["simulate", "--quiet"] + extra + ["--duration", "0.1"]
    elif command == "sweep":
        argv = [
            "sweep",
            "--serial",
            "--quiet",
            "--out",
            str(tmp_path / "sw"),
            "--duration",
            "0.1",
        ] + extra
    else:
        argv = [command] + extra
    try:
        code = cli_main(argv)
    except SystemExit as stop:  # argparse: usage errors exit 2, --help 0
        code = stop.code
    captured = capsys.readouterr()
    assert code in (0, 2, 3), (argv, code, captured.err)
    if code != 0 and "--json" not in argv:
        lines = [
            line
            for line in captured.err.splitlines()
            if line.strip() and not line.startswith("NOTE") and ": warning: " not in line
        ]
        assert len(lines) == 1 and "Traceback" not in captured.err, (argv, captured.err)
    if "--json" in argv and command in ("simulate", "modes") and code in (0, 2, 3):
        import json

        if captured.out.strip():  # argparse's own usage errors print no JSON
            json.loads(captured.out)  # exactly one object, the error's included
    if "BAD_DIR" in extra or str(tmp_path / "a-file" / "out") in extra:
        assert not (tmp_path / "a-file" / "out").exists()


@FAST
@given(command=st.sampled_from(COMMANDS), extra=st.lists(st.sampled_from(VOCAB), max_size=5))
def test_random_command_lines_exit_0_2_or_3_with_one_line(
    command, extra, tmp_path, capsys, quick_commands
):
    _cli_property(command, extra, tmp_path, capsys)


@pytest.mark.slow
@DEEP
@given(command=st.sampled_from(COMMANDS), extra=st.lists(st.sampled_from(VOCAB), max_size=8))
def test_random_command_lines_deep(command, extra, tmp_path, capsys, quick_commands):
    _cli_property(command, extra, tmp_path, capsys)
