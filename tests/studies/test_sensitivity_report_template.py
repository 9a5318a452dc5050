"""The sensitivity report's structure: its prose is a template whose fields are all computed
(studies/sensitivity/report.md.in, filled by studies.sensitivity.report), and the published
sweep renders the published report. What every study package shares (the template ships, the
analysis never imports the report nor matplotlib, the package's names, no issue named) is in
test_report_packages.py."""

import dataclasses
import re
from pathlib import Path

import pytest
from template_checks import assert_fill_checks

from studies.sensitivity import analysis, report

ROOT = Path(__file__).resolve().parents[2]
PUBLISHED = ROOT / "docs/reports/sensitivity"
#: what the published folder keeps only in its report's text: the cases run and read back,
#: the sweep's wall time and the load average at its start
RUN = re.compile(
    r"Run: (\d+) cases simulated now, (\d+) read back from a previous run, \d+ failed; "
    r"(\d+) s wall for the sweep \(\d+ s of case time summed over the workers; load average "
    r"([\d.]+) at the start"
)


def _published() -> str:
    return (PUBLISHED / "sensitivity_report.md").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def stored():
    """:func:`report.numbers`'s arguments from the published folder: its sweep read as stored
    (``sweep/``, committed) and the run's facts from its report's text."""
    ran, reused, wall, load = RUN.search(_published()).groups()
    table = analysis.stored_table(PUBLISHED / "sweep")
    return {
        "table": dataclasses.replace(table, ran=int(ran), reused=int(reused)),
        "wall": float(wall),
        "load": float(load),
    }


@pytest.fixture(scope="module")
def computed(stored):
    fields = report.numbers(**stored)
    return fields, report.fill(fields)


# ---- (a) the template's fields and the computed ones are the same set ----------------------
def test_the_fields_fill_the_template(computed):
    fields, _ = computed
    assert_fill_checks(report, fields, "values_table")


# ---- (b) the numbers are the sweep's ---------------------------------------------------------
def test_rendered_numbers_come_from_the_sweep(stored, computed):
    fields, text = computed
    table = stored["table"]
    assert fields["n_cases"] == f"{len(table.cases)}" == "18"
    # one cell of the values table from the stored case's own summary
    case = next(
        c
        for c in table.cases
        if (c.drive, c.overrides) == ("dc", {"creep_threshold": 0.04, "speed_kmh": 40})
    )
    summary = table.outcomes[case.case_id]["summary"]
    wear = sum(summary["wear_mass_g"])
    traction = sum(summary["phases"][analysis.WET_PHASE]["traction_kN_mean"])
    row = next(line for line in text.splitlines() if line.startswith("| 40 | 4 |"))
    assert row.startswith(f"| 40 | 4 | {wear:.3f} | ")
    assert f" | {traction:.1f} | " in row
    case_time = sum(o["wall_time_s"] for o in table.outcomes.values())
    assert f"({case_time:.0f} s of case time summed" in text
    # a changed field changes the text there, and only there
    assert report.fill({**fields, "wall": "<W>"}).count("<W>") == 1


def test_conditional_sections_follow_the_sweep(stored):
    fields = report.numbers(**stored)
    assert fields["scenario_paragraph"].startswith("**Shortened scenario.**")
    assert fields["failed_section"] == ""
    base = analysis.base_scenario(5.0)
    own = report.numbers(**stored, base=base)
    assert own["scenario_paragraph"].startswith("**Scenario.** `dry-wet-polach`, 5 s")
    # a failed case: listed in its own section, its cells NaN
    table = stored["table"]
    case = table.cases[0]
    outcomes = dict(table.outcomes)
    outcomes[case.case_id] = {"status": "failed", "error": "ValueError: x", "wall_time_s": 1.0}
    failed = report.numbers(**{**stored, "table": dataclasses.replace(table, outcomes=outcomes)})
    assert failed["failed"] == "1"
    assert failed["failed_section"].startswith("\n\n## Failed cases\n\n- `")
    assert failed["failed_section"].endswith(": ValueError: x")


# ---- (c) the published sweep renders the published report ----------------------------------
def test_the_published_sweep_renders_the_published_report(computed):
    """docs/reports/sensitivity/sweep/ (committed) gives the report's Markdown byte for byte."""
    _, text = computed
    assert text == _published()
