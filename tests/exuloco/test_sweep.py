"""Sweeps: planning and up-front validation, failures recorded, resume, and a real Dask
cluster on loopback (scheduler + two workers as subprocesses) giving the serial numbers."""

import csv
import json
import os
import pickle
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from exuloco import LocomotiveParameters, sweep
from exuloco.cli import main as cli_main
from exuloco.inputs.scenario import (
    PRESET_LOAD_FORCE,
    FrictionChange,
    Phase,
    Scenario,
    TimeSchedule,
    scenario,
)
from exuloco.sweeps.cases import case_id, cut, plan
from exuloco.sweeps.runner import parse_grid, parse_param

SWEEP = sys.modules["exuloco.sweeps.runner"]  # the module (the package attribute is the function)
DASK = Path(sys.executable).with_name("dask")

#: 1 s simulated: dry, then Polach's wet rail at 0.5 s; with h = 2 ms a case costs ~1 s
BASE = Scenario(
    "short",
    initial_speed=12.5,
    duration=1.0,
    load_force=PRESET_LOAD_FORCE,
    friction=TimeSchedule("dry", (FrictionChange(0.5, "polach-wet"),)),
    settling_time=0.2,
    phases=(Phase("dry", 0.2, 0.5), Phase("wet", 0.5, 1.0)),
)
#: the rod at the bogie's mass centre and the request shared equally: axle 1 creeps past 2 % in
#: the wet, so the threshold acts (with the default's low traction link and the allocation by
#: axle load every axle runs at 1.2-1.3 % there)
SLIPPING = "gt46ace-high-rod"
FAST = {"step": 2e-3, "weight_transfer": False}
GRID = {"creep_threshold": [0.02, 0.04], "speed_kmh": [45, 60]}
#: max_creep below the dry micro-slip (~0.5 %): the run stops as diverged at once
FAILING = {"max_creep": 1e-3}


def numbers(table):
    """The table without the wall-time columns (which differ from run to run)."""
    return [{k: v for k, v in row.items() if "wall_time" not in k} for row in table.rows]


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    return sweep(
        BASE,
        GRID,
        client="serial",
        out=tmp_path_factory.mktemp("serial"),
        progress=False,
        options=FAST,
        params=SLIPPING,
    )


# --- planning ----------------------------------------------------------------------------
def test_grid_crossing_count_and_stable_ids():
    grid = {"creep_threshold": [0.02, 0.04, 0.06], "speed_kmh": [30, 60]}
    cases = plan(BASE, grid, drive=["dc", "ac"])
    assert len(cases) == 3 * 2 * 2
    assert len({c.case_id for c in cases}) == 12
    assert {(c.overrides["creep_threshold"], c.overrides["speed_kmh"], c.drive) for c in cases} == {
        (a, b, d) for a in grid["creep_threshold"] for b in (30, 60) for d in ("dc", "ac")
    }
    case = next(
        c
        for c in cases
        if c.overrides == {"creep_threshold": 0.06, "speed_kmh": 60} and c.drive == "ac"
    )
    assert case.params.creep_threshold == 0.06
    assert case.scenario.initial_speed == pytest.approx(60 / 3.6)
    # the id depends on the overrides and the drive only, not on the key order
    assert case.case_id == case_id({"speed_kmh": 60, "creep_threshold": 0.06}, "ac")
    # a worker gets plain data only: JSON round-trips it unchanged, and it rebuilds the case
    spec = case.spec()
    assert json.loads(json.dumps(spec)) == spec and pickle.loads(pickle.dumps(spec)) == spec
    assert Scenario.from_dict(spec["scenario"]) == case.scenario
    assert LocomotiveParameters(**spec["params"]) == case.params
    # explicit list; a case's own drive is not crossed with the drive list
    listed = plan(BASE, [{"notch": 6}, {"notch": 7, "drive": "ac"}], drive=["dc", "ac"])
    assert [(c.overrides.get("notch"), c.drive) for c in listed] == [
        (6, "dc"),
        (6, "ac"),
        (7, "ac"),
    ]


def test_a_case_gives_its_traction_options_as_one_config():
    """The case's traction options are the TractionConfig simulate takes; the solver's step
    stays out of it."""
    from exuloco import TractionConfig

    (case,) = plan(
        BASE,
        [{"notch": 6}],
        drive="ac",
        options={"controller": "pi", "weight_transfer": False, "step": 2e-3},
    )
    assert case.config == TractionConfig("ac", controller="pi", weight_transfer=False)


def test_unknown_name_rejected_before_anything_runs(tmp_path, monkeypatch):
    def must_not_run(spec):
        raise AssertionError("a case ran")

    monkeypatch.setattr(SWEEP, "run_case", must_not_run)
    out = tmp_path / "out"
    with pytest.raises(ValueError) as err:
        sweep(BASE, {"creep_treshold": [0.03]}, client="serial", out=out, progress=False)
    message = str(err.value)
    assert "'creep_treshold'" in message and "did you mean creep_threshold" in message
    assert "allowed:" in message and "speed_kmh" in message and "gear_ratio" in message
    # a bad value in the last case is found before the first case runs
    with pytest.raises(ValueError, match="creep_threshold = 2.0"):
        sweep(
            BASE,
            [{"creep_threshold": 0.03}, {"creep_threshold": 2.0}],
            client="serial",
            out=out,
            progress=False,
        )
    with pytest.raises(ValueError, match="drive = 'hydraulic'"):
        sweep(BASE, GRID, drive=["dc", "hydraulic"], client="serial", out=out, progress=False)
    with pytest.raises(ValueError, match="wet_patch_length_m needs a track schedule"):
        sweep(BASE, {"wet_patch_length_m": [50]}, client="serial", out=out, progress=False)
    assert not out.exists()
    assert (
        cli_main(["sweep", "--param", "creep_treshold=0.02:0.06:3", "--out", str(out), "--serial"])
        == 2
    )
    assert not out.exists()


def test_conveniences_build_the_scenario():
    track = scenario("dry-wet-dry-track-polach")
    start = track.friction.patches[0].start
    [case] = plan(track, [{"wet_condition": "wet", "wet_patch_length_m": 40.0, "speed_kmh": 50}])
    patch = case.scenario.friction.patches[0]
    assert (patch.start, patch.end, patch.condition) == (start, start + 40.0, "wet")
    assert case.scenario.initial_speed == pytest.approx(50 / 3.6)
    [timed] = plan(scenario("dry-wet-dry"), [{"wet_condition": "polach-wet"}])
    assert [c.condition for c in timed.scenario.friction.changes] == ["polach-wet", "dry"]
    # duration cuts the preset: phases clipped, later phases and changes dropped
    short = cut(scenario("dry-wet-dry-polach"), 15.0)
    assert [(p.name, p.t_end) for p in short.phases] == [
        ("dry steady", 10.0),
        ("wet transient", 15.0),
    ]
    assert [c.time for c in short.friction.changes] == [10.0]
    [d] = plan("dry-wet-polach", {"duration": [20.0]})
    assert d.scenario.duration == 20.0 and d.scenario.phases[-1].t_end == 18.0
    # shared names go to the Scenario; params.X reaches the parameter set; the train is the
    # scenario's alone
    [shared] = plan(BASE, [{"name": "x", "params.name": "y", "load_force": 4e5}])
    assert (shared.scenario.name, shared.params.name, shared.scenario.load_force) == ("x", "y", 4e5)
    with pytest.raises(ValueError, match="unknown sweep parameter 'params.load_force'"):
        plan(BASE, [{"params.load_force": 3e5}])


def test_cli_values():
    assert parse_param("creep_threshold=0.02:0.06:5") == (
        "creep_threshold",
        [0.02, 0.03, 0.04, 0.05, 0.06],
    )
    assert parse_param("speed_kmh=30,45,60") == ("speed_kmh", [30, 45, 60])
    assert parse_param("wet_condition=wet,polach-wet") == ("wet_condition", ["wet", "polach-wet"])
    assert parse_param("creep_control=true") == ("creep_control", [True])
    for bad in ("speed_kmh", "speed_kmh=1:2", "x=1:2:zero", "x=1:2:0"):
        with pytest.raises(ValueError):
            parse_param(bad)
    with pytest.raises(ValueError, match="twice"):
        parse_grid(["a=1", "a=2"])


# --- running -----------------------------------------------------------------------------
def test_serial_table(serial):
    """One row per case x phase x axle, the overrides as columns, files written."""
    assert serial.ran == 4 and not serial.failed
    assert len(serial.rows) == 4 * 2 * 6
    out = serial.files[0].parent
    with open(out / "sweep.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 48
    assert list(rows[0])[:3] == ["case_id", "creep_threshold", "speed_kmh"]
    assert {
        "drive",
        "status",
        "error",
        "wall_time_s",
        "wear_mass_g",
        "creep_percent_mean",
        "traction_kN_mean",
        "wear_index_n_per_mm2_mean",
        "wear_rate_g_s_mean",
    } <= set(rows[0])
    for case in serial.cases:
        folder = out / "cases" / case.case_id
        summary = json.loads((folder / "summary.json").read_text())
        inputs = json.loads((folder / "case.json").read_text())
        assert inputs["overrides"] == case.overrides and inputs["drive"] == "dc"
        assert inputs["params"]["creep_threshold"] == case.overrides["creep_threshold"]
        assert summary["final_speed_kmh"] == pytest.approx(case.overrides["speed_kmh"], abs=0.5)
        assert set(summary["phases"]) == {"dry", "wet"}
    # the numbers follow the inputs: the 2 % threshold cuts the wet traction of axle 1 more
    wet = {
        r["creep_threshold"]: r["traction_kN_mean"]
        for r in serial.select(phase="wet", axle=1, speed_kmh=45)
    }
    assert wet[0.02] < wet[0.04]
    if (out / "sweep.parquet").exists():
        import pyarrow.parquet as pq

        assert pq.read_table(out / "sweep.parquet").num_rows == 48


def test_failing_case_recorded_and_rerun_skips_finished(tmp_path, monkeypatch, capsys):
    calls = []
    real = SWEEP.run_case

    def counting(spec):
        calls.append(spec["case_id"])
        return real(spec)

    monkeypatch.setattr(SWEEP, "run_case", counting)
    cases = [{"creep_threshold": 0.03}, FAILING]
    first = sweep(BASE, cases, client="serial", out=tmp_path, progress=True, options=FAST)
    assert len(calls) == 2 and first.ran == 2
    bar = capsys.readouterr().err
    assert "1/2 cases" in bar and bar.rstrip().split("\r")[-1].startswith(
        "sweep [##############################] 2/2 cases (1 failed)"
    )
    [failed] = first.failed
    outcome = first.outcomes[failed]
    assert outcome["status"] == "failed" and "SimulationDiverged" in outcome["error"]
    [row] = first.select(case_id=failed)
    assert row["status"] == "failed" and row["phase"] is None and row["max_creep"] == 1e-3
    assert len(first.select(status="ok")) == 12
    assert (tmp_path / "cases" / failed / "error.json").exists()
    assert not (tmp_path / "cases" / failed / "summary.json").exists()

    # rerun: the finished case is read back, the failed one runs again
    calls.clear()
    again = sweep(BASE, cases, client="serial", out=tmp_path, progress=False, options=FAST)
    assert calls == [failed] and again.ran == 1 and again.reused == 1
    assert numbers(again) == numbers(first)
    # a grown sweep runs only the new case
    calls.clear()
    grown = sweep(
        BASE,
        [{"creep_threshold": 0.03}],
        drive=["dc"],
        client="serial",
        out=tmp_path,
        progress=False,
        options=FAST,
    )
    assert calls == [] and grown.reused == 1
    # changed inputs (here the step) make the stored result stale: it runs again
    sweep(
        BASE,
        [{"creep_threshold": 0.03}],
        client="serial",
        out=tmp_path,
        progress=False,
        options={"step": 1e-3},
    )
    assert len(calls) == 1


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def loopback_cluster(tmp_path):
    """A Dask scheduler and two single-threaded workers on 127.0.0.1, as subprocesses."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, EXUDYN_SUPPRESS_UI_WINDOW_OPEN="1", EXUDYN_NO_USER_SETTINGS="1")
    procs, logs, killed = [], [], []

    def start(*args):
        log = open(tmp_path / f"dask-{len(procs)}.log", "w")
        logs.append(log)
        procs.append(
            subprocess.Popen(
                [str(DASK), *args], env=env, stdout=log, stderr=subprocess.STDOUT, cwd=tmp_path
            )
        )

    try:
        start(
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--no-dashboard",
            "--idle-timeout",
            "600",
        )
        for k in range(2):
            start(
                "worker",
                address,
                "--nthreads",
                "1",
                "--nworkers",
                "1",
                "--no-nanny",
                "--no-dashboard",
                "--host",
                "127.0.0.1",
                "--name",
                f"w{k}",
                "--death-timeout",
                "60",
                "--local-directory",
                str(tmp_path / f"w{k}"),
            )
        yield address, procs
    finally:  # the workers first, one at a time, then the scheduler: no close-race
        for proc in [*procs[1:], *procs[:1]]:
            proc.terminate()
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                killed.append(proc.args[1])
                proc.kill()
                proc.wait(timeout=10)
        for log in logs:
            log.close()
    # a clean teardown: every process stopped on SIGTERM by itself, with exit code 0
    assert not killed, f"had to kill: {killed}"
    assert [p.returncode for p in procs] == [0, 0, 0]


def test_loopback_cluster_matches_serial(serial, loopback_cluster, tmp_path):
    from dask.distributed import Client

    address, procs = loopback_cluster
    client = Client(address, timeout=60)
    try:
        client.wait_for_workers(2, timeout=60)
        table = sweep(
            BASE,
            GRID,
            client=client,
            out=tmp_path / "cluster",
            progress=False,
            options=FAST,
            params=SLIPPING,
        )
        # a second sweep through the same client: a failing case does not stop it
        failing = sweep(
            BASE, [FAILING, {"creep_threshold": 0.05}], client=client, progress=False, options=FAST
        )
    finally:
        client.close()
    assert table.ran == 4 and not table.failed
    assert numbers(table) == numbers(serial)  # the same numbers, to the last digit
    workers = {o["worker"] for o in table.outcomes.values()}
    assert len(workers) == 2 and f"{socket.gethostname()}:{os.getpid()}" not in workers
    assert len(failing.failed) == 1 and len(failing.select(status="ok")) == 12
    assert all(p.poll() is None for p in procs)  # the cluster is still up: torn down after


def test_local_cluster_default_matches_serial(serial, tmp_path):
    """client=None starts a LocalCluster (here of 2 single-threaded processes) and closes it."""
    t0 = time.perf_counter()
    table = sweep(
        BASE, GRID, out=tmp_path, progress=False, options=FAST, workers=2, params=SLIPPING
    )
    assert numbers(table) == numbers(serial)
    assert len({o["worker"] for o in table.outcomes.values()}) == 2
    assert time.perf_counter() - t0 < 120


def test_cli_sweep_serial(tmp_path, capsys):
    code = cli_main(
        [
            "sweep",
            "--scenario",
            "dry-wet-polach",
            "--param",
            "creep_threshold=0.03,0.05",
            "--param",
            "settling_time=0.2",
            "--duration",
            "0.6",
            "--step-ms",
            "2",
            "--serial",
            "--quiet",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "2 cases: 2 run, 0 read back, 0 failed" in text
    with open(tmp_path / "sweep.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    # the cut preset has no phase left (dry steady starts at 5 s): the whole run after its
    # settling time, one row per axle
    assert len(rows) == 2 * 6 and {r["phase"] for r in rows} == {"whole run"}
    assert {(r["t_start_s"], r["t_end_s"]) for r in rows} == {("0.2", "0.6")}
    assert {r["locomotive"] for r in rows} == {"gt46ace"}
    assert all(float(r["wear_mass_t_gamma_g"]) > 0 for r in rows)
    assert {r["duration"] for r in rows} == {"0.6"}
    assert all(float(r["wear_mass_g"]) > 0 for r in rows)
    assert LocomotiveParameters().creep_threshold == 0.04  # nothing global changed
