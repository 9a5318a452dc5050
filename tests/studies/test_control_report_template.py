"""The control report's structure: its prose is a template whose fields are all computed
(studies/control/report.md.in, filled by studies.control.report), the analysis never imports
the report, and the published summary gives the published tables.

``summary.json`` keeps only part of a run's numbers (``analysis.SUMMARY_KEYS``: not the
recovery, the wet creep or the distance above the equal-request front), so the published
report as a whole renders only from the runs; its two tables render from the summary, with
the recovery read from the published runs table."""

import importlib
import json
import math
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from template_checks import assert_fields_match, assert_template_shipped, imports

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
def test_every_template_field_is_computed_and_every_computed_field_is_used(computed):
    fields, _ = computed
    assert_fields_match(report.template(), fields)


def test_a_missing_field_fails_the_fill(computed):
    fields, _ = computed
    partial = dict(fields)
    del partial["wet_table"]
    with pytest.raises(KeyError, match="wet_table"):
        report.fill(partial)


def test_the_template_ships_with_the_package():
    assert_template_shipped("control")
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    target = pyproject["project"]["entry-points"]["exuloco.studies"]["control"]
    module, name = target.split(":")
    # studies.control:write_report, or the old name's shim: the same function
    assert (
        getattr(importlib.import_module(module), name)
        is importlib.import_module("studies.control").write_report
    )


# ---- (b) the analysis does not import the report -------------------------------------------
def test_the_analysis_never_imports_the_report():
    imported = imports(Path(analysis.__file__), "studies.control")
    assert not {
        m
        for m in imported
        if m == "studies.control.report"
        or m.startswith("studies.control.report.")
        or m in ("studies.control", "studies.control_study")
        or m.split(".")[0] == "matplotlib"
    }, imported
    # and at run time: the workers' ``_run`` loads the package and its analysis only
    code = (
        "import sys, studies.control, studies.control.analysis, studies.control_study; "
        "assert 'studies.control.report' not in sys.modules, 'report imported'; "
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_the_old_name_is_the_package():
    import studies.control as control
    import studies.control_study as old

    assert old is control
    assert old.findings is report.findings and old.metrics is analysis.metrics
    with pytest.raises(AttributeError, match="no_such_name"):
        control.no_such_name  # noqa: B018
    for module in ("studies.control", "studies.control_study"):
        subprocess.run(
            [sys.executable, "-m", module, "--help"], check=True, cwd=ROOT, capture_output=True
        )


# ---- (c) no report text names an issue ------------------------------------------------------
def test_no_report_text_names_an_issue():
    texts = {
        "template": report.template().template,
        "notes": "\n".join(report.NOTES.values()),
        "published": _published(),
    }
    for name, text in texts.items():
        assert not re.search(r"\bissues?\b", text, re.IGNORECASE), name


# ---- (d) the published tables are the summary's ---------------------------------------------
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
