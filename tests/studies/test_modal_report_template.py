"""The modal report's structure: its prose is a template whose fields are all computed
(studies/modal/report.md.in, filled by studies.modal.report), and the rendered numbers and
sentences are the analysis'. What every study package shares (the template ships, the analysis
never imports the report, the old name, no issue named) is in test_report_packages.py."""

import re

import pytest
from template_checks import assert_fill_checks

from exuloco.inputs.parameters import PARAMETER_SETS, TABLE2_SET
from studies.modal import KMH, identification, report

GT = PARAMETER_SETS["gt46ace"]
STORED = PARAMETER_SETS[TABLE2_SET]
OP = {"speed": 45 * KMH, "notch": 8, "friction": "dry"}


@pytest.fixture(scope="module")
def computed():
    analysis = report.analyse(GT, STORED, STORED, None, OP)
    fields = report.numbers(analysis)
    return analysis, fields, report.fill(fields)


# ---- (a) the template's fields and the computed ones are the same set ----------------------
def test_the_fields_fill_the_template(computed):
    _, fields, _ = computed
    assert_fill_checks(report, fields, "speed_kmh")


# ---- (b) the rendered numbers are the computed ones ----------------------------------------
def test_rendered_numbers_come_from_the_computed_fields(computed):
    analysis, fields, text = computed
    by_run = {r["label"]: r for r in analysis["run"]["rows"]}
    # the fields are the analysis' numbers ...
    assert fields["speed_kmh"] == "45"
    assert fields["run_bogie1_horizontal"] == f"{by_run['bogie 1 horizontal']['model_hz']:.2f}"
    assert fields["n_close_base"] == str(
        sum(abs(r["difference_percent"]) <= 10 for r in by_run.values())
    )
    # ... and the text shows them where the prose says so
    assert f"operating point at {fields['speed_kmh']} km/h, notch 8" in text
    assert (
        f"The bogie horizontal modes: {fields['run_bogie1_horizontal']} / "
        f"{fields['run_bogie2_horizontal']} Hz running"
    ) in text
    assert f"assumptions, {fields['n_close_base']} of the nine entries agree" in text
    assert fields["table2_table"] in text and fields["sensitivity_table"] in text
    # a changed field changes the text there, and only there: nothing is typed into the prose
    changed = report.fill({**fields, "run_bogie1_horizontal": "<H1>", "speed_kmh": "<V>"})
    assert "The bogie horizontal modes: <H1> / " in changed and "at <V> km/h" in changed
    assert changed.count("<H1>") == 1 and changed.count("<V>") == 1


def test_conditional_sentences_follow_the_numbers(computed):
    analysis, fields, text = computed
    # the stored set sits at the lower body-pitch bound and inside the public bogie range
    assert fields["body_bound_note"] == report.NOTES["body_at_bound"]
    assert fields["bogie_range_note"] == report.NOTES["bogie_in_range"]
    assert fields["values_sentence"].startswith("Values: the stored set")
    other = report.numbers(
        {
            **analysis,
            "identified": STORED.replace(body_pitch_inertia=2.0e6, bogie_pitch_inertia=5.0e4),
        }
    )
    assert other["body_bound_note"] == ""
    assert other["bogie_range_note"] == report.NOTES["bogie_out_of_range"]
    fit = {
        "values": {n: getattr(STORED, n) for n in identification.FREE_PARAMETERS},
        "nfev": 7,
        "message": "done",
    }
    refit = report.numbers({**analysis, "fit": fit})
    assert re.fullmatch(
        r"The fit was re-run for this report \(7 evaluations, 'done'\); its "
        r"values differ from the stored set `gt46ace-table2` by at most "
        r"0\.000 %\.",
        refit["values_sentence"],
    )
