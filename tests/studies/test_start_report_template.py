"""The start report's structure: its prose is a template whose fields are all computed
(studies/start/report.md.in, filled by studies.start.report), the analysis never imports the
report, and the published rows render the published reports."""

import json
import re
import subprocess
import sys
import tomllib
from importlib.resources import files
from pathlib import Path

import pytest
from template_checks import assert_fields_match, assert_template_shipped, imports

from studies.start import analysis, report

ROOT = Path(__file__).resolve().parents[2]
PUBLISHED = ROOT / "docs/reports/start"
#: the published folders and the locomotive each ran on
FOLDERS = {"start": "gt46ace", "start-ac4400cw": "ac4400cw"}


def _stored(folder: Path, locomotive: str) -> dict:
    """:func:`report.numbers`'s arguments from a stored folder: ``starts.json``, ``map.json``
    where there is one, the locomotive's rating, and the starts' wall time, which the folder
    keeps only in its report's second paragraph."""
    from exuloco.inputs.parameters import parameter_set

    cells = map_wall = None
    if (folder / "map.json").exists():
        saved = json.loads((folder / "map.json").read_text())
        cells, map_wall = saved["cells"], saved["wall_s"]
    text = (folder / "start_report.md").read_text(encoding="utf-8")
    return {
        "rows": json.loads((folder / "starts.json").read_text()),
        "rating": parameter_set(locomotive).starting_tractive_effort,
        "locomotive": parameter_set(locomotive).name,
        "start_wall": float(re.search(r"the starts in (\d+) s on 2 cores", text).group(1)),
        "cells": cells,
        "map_wall": map_wall,
    }


@pytest.fixture(scope="module")
def stored():
    return _stored(PUBLISHED, "gt46ace")


@pytest.fixture(scope="module")
def computed(stored):
    fields = report.numbers(**stored)
    return fields, report.fill(fields)


# ---- (a) the template's fields and the computed ones are the same set ----------------------
def test_every_template_field_is_computed_and_every_computed_field_is_used(computed):
    fields, _ = computed
    assert_fields_match(report.template(), fields)


def test_a_missing_field_fails_the_fill(computed):
    fields, _ = computed
    partial = dict(fields)
    del partial["start_wall"]
    with pytest.raises(KeyError, match="start_wall"):
        report.fill(partial)


def test_the_template_ships_with_the_package():
    assert (files("studies.start") / report.TEMPLATE).is_file()
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert_template_shipped("start")
    studies = pyproject["project"]["entry-points"]["exuloco.studies"]
    assert studies["start"] == "studies.start:write_report"


# ---- (b) the analysis does not import the report -------------------------------------------
def _imports(path: Path) -> set[str]:
    return imports(path, "studies.start")


def test_the_analysis_never_imports_the_report():
    imported = _imports(Path(analysis.__file__))
    assert not {
        m
        for m in imported
        if m == "studies.start.report"
        or m.startswith("studies.start.report.")
        or m in ("studies.start", "studies.start_study")
    }, imported
    # and at run time: importing the analysis (and the package, whose report names load on
    # first use) leaves the report unimported
    code = (
        "import sys, studies.start, studies.start.analysis; "
        "assert 'studies.start.report' not in sys.modules, 'report imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_the_import_check_sees_relative_and_absolute_imports(tmp_path):
    f = tmp_path / "x.py"
    f.write_text("from . import report\nfrom .report import render\nimport studies.start.report\n")
    assert {"studies.start.report", "studies.start.report.render"} <= _imports(f)


def test_the_old_name_is_the_package():
    import studies.start as start
    import studies.start_study as old

    assert old is start
    assert old.findings is report.findings and old.run_start is analysis.run_start
    with pytest.raises(AttributeError, match="no_such_name"):
        start.no_such_name  # noqa: B018
    for module in ("studies.start", "studies.start_study"):
        subprocess.run(
            [sys.executable, "-m", module, "--help"], check=True, cwd=ROOT, capture_output=True
        )


# ---- (c) the rendered numbers are the rows' -----------------------------------------------
def test_rendered_numbers_come_from_the_rows(stored, computed):
    fields, text = computed
    rows = stored["rows"]
    dry = next(r for r in rows if (r["scenario"], r["drive"]) == ("start-dry", "dc"))
    assert fields["start_wall"] == f"{stored['start_wall']:.0f}"
    assert f"(the starts in {stored['start_wall']:.0f} s on 2 cores)" in text
    assert (
        f"| start-dry | dc | yes | {dry['time']:.1f} | {dry['distance']:.1f} | "
        f"{dry['peak_effort'] / 1e3:.0f} | {dry['mean_effort'] / 1e3:.0f} | "
        f"{dry['mean_effort'] / stored['rating']:.2f} |"
    ) in text
    assert f"of the {stored['rating'] / 1e3:.0f} kN rating" in text
    n = dry["start_normal_force"]
    assert f"by {(sum(n) / 6 - n[0]) / 1e3:.0f} kN at the dry DC start" in text
    assert f"{len(stored['cells'])} runs (every library condition" in text
    for name in ("starts_table", "findings", "wall_times", "speed_map_section"):
        assert fields[name] in text
    # a changed field changes the text there, and only there
    changed = report.fill({**fields, "start_wall": "<W>"})
    assert changed.count("<W>") == 1


def test_conditional_sections_follow_the_rows(stored):
    fields = report.numbers(**stored)
    assert fields["title_locomotive"] == ""
    assert fields["speed_map_section"].startswith("## The speed map")
    rows = [r for r in stored["rows"] if r["drive"] != "ac" + analysis.PAPER]
    other = report.numbers(**{**stored, "rows": rows, "cells": None, "locomotive": "x"})
    assert other["unloading_paragraph"] == ""
    assert other["speed_map_section"] == report.NOTES["no_speed_map"]
    assert other["title_locomotive"] == ": locomotive x"
    assert other["findings"].endswith(report.NOTES["uncertainty_other_locomotive"])


# ---- (d) the published rows render the published reports ----------------------------------
@pytest.mark.parametrize("folder", sorted(FOLDERS))
def test_the_published_rows_render_the_published_report(folder):
    path = ROOT / "docs/reports" / folder
    text = report.fill(report.numbers(**_stored(path, FOLDERS[folder])))
    assert text == (path / "start_report.md").read_text(encoding="utf-8")
