"""The uncertainty report's structure: its prose is a template whose fields are all computed
(studies/uncertainty/report.md.in, filled by studies.uncertainty.report), and the published
summary renders the published report. What every study package shares (the template ships,
the analysis never imports the report, the old name, no issue named) is in
test_report_packages.py."""

import copy
import json
from pathlib import Path

import pytest
from template_checks import assert_fill_checks

from studies.uncertainty import report

ROOT = Path(__file__).resolve().parents[2]
PUBLISHED = ROOT / "docs/reports/uncertainty"


@pytest.fixture(scope="module")
def summary():
    return json.loads((PUBLISHED / "summary.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def computed(summary):
    fields = report.numbers(summary)
    return fields, report.fill(fields)


# ---- (a) the template's fields and the computed ones are the same set ----------------------
def test_the_fields_fill_the_template(computed):
    fields, _ = computed
    assert_fill_checks(report, fields, "sobol_base")


# ---- (b) the rendered numbers are the summary's --------------------------------------------
def test_rendered_numbers_come_from_the_summary(summary, computed):
    fields, text = computed
    b = summary["budget"]
    assert fields["sobol_base"] == str(b["sobol_base"])
    assert fields["n_factors"] == str(len(summary["factors"]))
    assert f"Morris screening over {len(summary['factors'])} assumed parameters" in text
    assert f"With a base sample of {b['sobol_base']} the indices'" in text
    wear = summary["outputs"]["wear_mass_ratio_ac-bogie/dc-series"]
    assert (
        f"| wear_mass_ratio_ac-bogie/dc-series [1] | {wear['default']:.3f} | "
        f"{wear['median']:.3f} | {wear['p05']:.3f} – {wear['p95']:.3f} |"
    ) in text
    for name in ("verdicts_table", "sobol_table", "factors_table", "not_sampled_list"):
        assert fields[name] in text
    # a changed field changes the text there, and only there: nothing is typed into the prose
    changed = report.fill({**fields, "n_factors": "<N>", "sobol_base": "<B>"})
    assert changed.count("<N>") == 1 and "over <N> assumed parameters" in changed
    assert changed.count("<B>") == 2  # the intro and the confidence sentence


def test_conditional_sections_follow_the_summary(summary):
    fields = report.numbers(summary)
    assert fields["quick_note"] == ""  # the published run is the full budget
    assert fields["failures_section"].startswith(f"\n\n## Failed runs ({len(summary['failures'])})")
    assert fields["failures_section"].count("\n- ") == min(
        len(summary["failures"]), report.MAX_FAILURES_LISTED
    )
    other = copy.deepcopy(summary)
    other["budget"]["quick"] = True
    other["failures"], other["study_ranges"] = [], {}
    f = report.numbers(other)
    assert f["quick_note"] == report.NOTES["quick"]
    assert f["failures_section"] == f["study_ranges_section"] == ""
    assert "## Failed runs" not in report.fill(f)


# ---- (c) the published summary renders the published report -------------------------------
def test_the_published_summary_renders_the_published_report(summary, tmp_path):
    text = report.render(summary, tmp_path)
    assert text == (PUBLISHED / "uncertainty_report.md").read_text(encoding="utf-8")
    assert (tmp_path / "morris.png").is_file() and (tmp_path / "sobol.png").is_file()
