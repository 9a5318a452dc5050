"""The start report's structure: its prose is a template whose fields are all computed
(studies/start/report.md.in, filled by studies.start.report), and the published rows render
the published reports. What every study package shares (the template ships, the analysis never
imports the report, the old name, no issue named) is in test_report_packages.py."""

import json
import re
from pathlib import Path

import pytest
from template_checks import assert_fill_checks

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
def test_the_fields_fill_the_template(computed):
    fields, _ = computed
    assert_fill_checks(report, fields, "start_wall")


# ---- (b) the rendered numbers are the rows' -----------------------------------------------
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


# ---- (c) the published rows render the published reports ----------------------------------
@pytest.mark.parametrize("folder", sorted(FOLDERS))
def test_the_published_rows_render_the_published_report(folder):
    path = ROOT / "docs/reports" / folder
    text = report.fill(report.numbers(**_stored(path, FOLDERS[folder])))
    assert text == (path / "start_report.md").read_text(encoding="utf-8")
