"""The sensitivity study on a tiny grid of a short scenario: report, figures, values."""

import re

from exuloco.inputs.scenario import PRESET_LOAD_FORCE, FrictionChange, Phase, Scenario, TimeSchedule
from studies.sensitivity import analysis, base_scenario, write_report
from studies.sensitivity import report as template_report

SHORT = Scenario(
    "short",
    initial_speed=12.5,
    duration=1.0,
    load_force=PRESET_LOAD_FORCE,
    friction=TimeSchedule("dry", (FrictionChange(0.5, "polach-wet"),)),
    settling_time=0.2,
    phases=(Phase("dry", 0.2, 0.5), Phase("wet", 0.5, 1.0)),
)


def test_default_base_is_the_cut_preset():
    base = base_scenario()
    assert base.duration == 20.0 and [c.time for c in base.friction.changes] == [10.0]
    assert [(p.name, p.t_start, p.t_end) for p in base.phases] == [
        ("dry steady", 5.0, 10.0),
        ("wet transient", 10.0, 18.0),
    ]


def test_report_on_a_tiny_grid(tmp_path):
    # the rod at the bogie's mass centre and the request shared equally: the leading axle
    # reaches 2 % in the wet (with the default's low traction link and the allocation by axle
    # load every axle runs at 1.2-1.3 % there and neither threshold acts)
    report = write_report(
        tmp_path,
        thresholds=(0.02, 0.04),
        speeds_kmh=(45,),
        drives=("dc",),
        client="serial",
        step=2e-3,
        progress=False,
        base=SHORT,
        phase="wet",
        params="gt46ace-high-rod",
        options={"weight_transfer": False},
    )
    text = report.read_text()
    for name in (
        "heatmap_wear_mass.png",
        "heatmap_traction.png",
        "lines_wear_mass.png",
        "lines_traction.png",
    ):
        assert (tmp_path / name).stat().st_size > 5000
        assert f"]({name})" in text
    assert (
        "`short`, 1 s, phases dry 0.2-0.5 s, wet 0.5-1 s" in text
        and "2 cases simulated now" in text
    )
    assert (tmp_path / "sweep" / "sweep.csv").exists()
    # the values table: one row per (speed, threshold); the 2 % threshold allows less traction
    rows = re.findall(
        r"^\| 45 \| (\d) \| ([\d.]+) \| nan \| nan \| ([\d.]+) \| nan \| "
        r"([\d.]+) \| nan \|$",
        text,
        re.M,
    )
    assert [r[0] for r in rows] == ["2", "4"]
    assert float(rows[0][2]) < float(rows[1][2])
    # the creep column: the controller holds the leading axle near its threshold
    assert float(rows[0][3]) < float(rows[1][3]) <= 4.5
    # a rerun reads every case back
    again = write_report(
        tmp_path,
        thresholds=(0.02, 0.04),
        speeds_kmh=(45,),
        drives=("dc",),
        client="serial",
        step=2e-3,
        progress=False,
        base=SHORT,
        phase="wet",
        params="gt46ace-high-rod",
        options={"weight_transfer": False},
    )
    assert "0 cases simulated now, 2 read back" in again.read_text()
    # the stored folder read as written (analysis.stored_table, what renders a published
    # report) gives the numbers of the sweep's own table
    grid = dict(thresholds=(0.02, 0.04), speeds_kmh=(45,), drives=("dc",), base=SHORT)
    live = analysis.run_sweep(
        tmp_path,
        SHORT,
        [0.02, 0.04],
        [45],
        drives=("dc",),
        client="serial",
        step=2e-3,
        progress=False,
        params="gt46ace-high-rod",
        options={"weight_transfer": False},
    )
    stored = analysis.stored_table(tmp_path / "sweep")
    assert (stored.ran, stored.reused) == (live.ran, live.reused) == (0, 2)
    kw = dict(grid, phase="wet", step=2e-3, wall=1.0, load=0.5)
    assert template_report.numbers(stored, **kw) == template_report.numbers(live, **kw)
