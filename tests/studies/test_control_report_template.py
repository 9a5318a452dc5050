"""The control report's structure: its prose is a template whose fields are all computed
(studies/control/report.md.in, filled by studies.control.report), and the published summary
gives the published tables. What every study package shares (the template ships, the analysis
never imports the report nor matplotlib, the old name, no issue named) is in
test_report_packages.py.

``summary.json`` keeps only part of a run's numbers (``analysis.SUMMARY_KEYS``: not the
recovery, the wet creep or the distance above the equal-request front), so the published
report as a whole renders only from the runs; its two tables render from the summary, with
the recovery read from the published runs table."""

import json
import math
from pathlib import Path

import pytest
from template_checks import assert_fill_checks

from studies.control import analysis, report

ROOT = Path(__file__).resolve().parents[2]
PUBLISHED = ROOT / "docs/reports/control"


def _published() -> str:
    return (PUBLISHED / "control_report.md").read_text(encoding="utf-8")


def _table_after(text: str, header: str) -> list[list[str]]:
    """The body rows of the Markdown table whose header row is ``header``, as cells."""
    block = text.split(header + "\n", 1)[1].split("\n\n", 1)[0]
    return [line.strip("|").strip().split(" | ") for line in block.splitlines()[1:]]


@pytest.fixture(scope="module")
def stored():
    """The runs of docs/reports/control/summary.json with what the summary lacks: the
    recovery from the published runs table, a wet creep below every limit and no equal-request
    front (for the findings' shape only); the weight sweep from the published table."""
    text = _published()
    runs = json.loads((PUBLISHED / "summary.json").read_text(encoding="utf-8"))
    rows = _table_after(text, report.RUNS_HEADER.split("\n")[0])
    assert len(rows) == len(runs)
    for r, cells in zip(runs, rows):
        recovery = cells[-1]
        r["recovery_s"] = math.inf if recovery == report.NOTES["not_recovered"] else float(recovery)
        r.update(wet_max_creep=0.01, above_equal_front_kN=math.nan)
    front = [
        {"weight": float(w), "traction_kN_mean": float(t), "wear_mass_g": float(m)}
        for w, t, m in _table_after(text, report.FRONT_HEADER.split("\n")[0])
    ]
    return runs, front


@pytest.fixture(scope="module")
def computed(stored):
    runs, front = stored
    fields = report.numbers(runs, front, cases_wall=1.0, wall=2.0)
    return fields, report.fill(fields)


# ---- (a) the template's fields and the computed ones are the same set ----------------------
def test_the_fields_fill_the_template(computed):
    fields, _ = computed
    assert_fill_checks(report, fields, "wet_table")


# ---- (b) the published tables are the summary's ---------------------------------------------
def test_the_published_tables_are_the_saved_summary(stored, computed):
    """The runs table and the wet window's table of docs/reports/control/control_report.md
    from summary.json (committed beside it), through the report's own table code."""
    fields, _ = computed
    text = _published()
    assert fields["runs_table"] in text
    assert fields["wet_table"] in text
    assert fields["front_table"] in text
    assert f"the {fields['n_runs']} runs in " in text
    # the reference of the equal-traction search is the summary's
    runs, _ = stored
    ref = analysis.sweep_reference(runs)
    assert (
        f"({analysis.SWEEP_DRIVE} defaults, dry-wet-dry-polach: {ref['traction_kN_mean']:.1f} "
        f"kN, {ref['wear_mass_g']:.1f} g)"
    ) in text


def test_conditional_sentences_follow_the_numbers(stored, computed):
    fields, _ = computed
    assert fields["quick"] == ""
    runs, front = stored
    quick = report.numbers(runs, front, quick=True)
    assert quick["quick"] == report.NOTES["quick"]
    # a sweep that never meets the reference's traction or wear: no weight on its range
    flat = [dict(f, traction_kN_mean=1.0, wear_mass_g=1.0 + i) for i, f in enumerate(front)]
    none = report.numbers(runs, flat)
    assert none["saved"] == none["gained"] == report.NOTES["no_weight"]
    # a changed field changes the text there, and only there
    assert report.fill({**fields, "cases_wall": "<W>"}).count("<W>") == 1
