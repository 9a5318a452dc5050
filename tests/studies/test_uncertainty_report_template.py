"""The uncertainty report's structure: its prose is a template whose fields are all computed
(studies/uncertainty/report.md.in, filled by studies.uncertainty.report), the analysis never
imports the report, and the published summary renders the published report."""

import copy
import json
import subprocess
import sys
import tomllib
from importlib.resources import files
from pathlib import Path

import pytest
from template_checks import assert_fields_match, assert_template_shipped, imports

from studies.uncertainty import analysis, report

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
def test_every_template_field_is_computed_and_every_computed_field_is_used(computed):
    fields, _ = computed
    assert_fields_match(report.template(), fields)


def test_a_missing_field_fails_the_fill(computed):
    fields, _ = computed
    partial = dict(fields)
    del partial["sobol_base"]
    with pytest.raises(KeyError, match="sobol_base"):
        report.fill(partial)


def test_the_template_ships_with_the_package():
    assert (files("studies.uncertainty") / report.TEMPLATE).is_file()
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert_template_shipped("uncertainty")
    studies = pyproject["project"]["entry-points"]["exuloco.studies"]
    assert studies["uncertainty"] == "studies.uncertainty:write_report"


# ---- (b) the analysis does not import the report -------------------------------------------
def _imports(path: Path) -> set[str]:
    return imports(path, "studies.uncertainty")


def test_the_analysis_never_imports_the_report():
    imported = _imports(Path(analysis.__file__))
    assert not {
        m
        for m in imported
        if m == "studies.uncertainty.report"
        or m.startswith("studies.uncertainty.report.")
        or m == "studies.uncertainty"
        or m.startswith("studies._uncertainty_report")
    }, imported
    # and at run time: importing the analysis (and the package, whose report names load on
    # first use) leaves the report unimported
    code = (
        "import sys, studies.uncertainty.analysis; "
        "assert not {'studies.uncertainty.report', 'studies._uncertainty_report'} "
        "& set(sys.modules), 'report imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_the_import_check_sees_relative_and_absolute_imports(tmp_path):
    f = tmp_path / "x.py"
    f.write_text(
        "from . import report\nfrom .report import render\nimport studies.uncertainty.report\n"
    )
    assert {"studies.uncertainty.report", "studies.uncertainty.report.render"} <= _imports(f)


def test_the_old_names_are_the_package():
    import studies._uncertainty_report as old

    assert old is report
    import studies.uncertainty as u

    assert u.published_summary is report.published_summary and u.verdict is report.verdict
    with pytest.raises(AttributeError, match="no_such_name"):
        u.no_such_name  # noqa: B018
    subprocess.run(
        [sys.executable, "-m", "studies.uncertainty", "--help"],
        check=True,
        cwd=ROOT,
        capture_output=True,
    )


# ---- (c) the rendered numbers are the summary's --------------------------------------------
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


# ---- (d) the published summary renders the published report -------------------------------
def test_the_published_summary_renders_the_published_report(summary, tmp_path):
    text = report.render(summary, tmp_path)
    assert text == (PUBLISHED / "uncertainty_report.md").read_text(encoding="utf-8")
    assert (tmp_path / "morris.png").is_file() and (tmp_path / "sobol.png").is_file()
