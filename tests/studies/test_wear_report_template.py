"""The wear report's structure: its prose is a template whose fields are all computed
(studies/wear/report.md.in, filled by studies.wear.report; its discussion by
discussion.md.in), and the published runs render the published report. What every study
package shares (the templates ship, the analysis never imports the report nor matplotlib, the
old name, no issue named) is in test_report_packages.py."""

import json
import re
from importlib.resources import files
from pathlib import Path
from string import Template

import numpy as np
import pytest
from template_checks import assert_fill_checks

from contact.wear import N_PER_MM2
from studies.wear import analysis, report

ROOT = Path(__file__).resolve().parents[2]
PUBLISHED = ROOT / "docs/reports/wear"


def _published() -> str:
    return (PUBLISHED / "wear_report.md").read_text(encoding="utf-8")


def _wall_and_cores(text: str) -> tuple[float, int]:
    """The runs' wall time and cores, which a folder keeps only in its report's text."""
    found = re.search(r"Runs and report: (\d+) s wall on (\d+) cores", text)
    return float(found.group(1)), int(found.group(2))


@pytest.fixture(scope="module")
def fields():
    """The fields of a study without runs (every section empty, the discussion's numbers "-"):
    the same names as with runs."""
    return report.numbers({}, wall=1.0, cores=2)


# ---- (a) the template's fields and the computed ones are the same set ----------------------
def test_the_discussion_template_names_its_numbers():
    """The discussion's template (shipped and a valid template: test_report_packages.py) has
    the fields the discussion fills."""
    text = Template((files("studies.wear") / report.DISCUSSION).read_text(encoding="utf-8"))
    assert text.is_valid() and {"lead_loss", "uncertainty", "step_ms"} <= set(
        text.get_identifiers()
    )


def test_the_fields_fill_the_template(fields):
    assert_fill_checks(report, fields, "verdict_table")


# ---- (b) the numbers are the runs' -----------------------------------------------------------
class _Saved:
    """A stand-in for a run from its saved summary (summary.json): what the runs table and
    Table 4 read, in SI."""

    def __init__(self, summary: dict):
        self._stats = {
            name: {
                "wear_index_mean": np.array(ph["wear_index_mean"]) * N_PER_MM2,
                "wear_index_std": np.array(ph["wear_index_std"]) * N_PER_MM2,
                "wear_rate_mean": np.array(ph["wear_rate_g_s_mean"]) / 1e3,
                "creep_mean": np.array(ph["creep_percent_mean"]) / 100,
                "tangential_force_mean": np.array(ph["traction_kN_mean"]) * 1e3,
            }
            for name, ph in summary["phases"].items()
        }
        self.simulated_time = summary["simulated_time_s"]
        self.wall_time = summary["wall_time_s"]
        self._speed = np.array([summary["final_speed_kmh"] / 3.6])

    def phase_statistics(self):
        return self._stats

    def __getitem__(self, name):
        assert name == "vehicle_speed", name
        return self._speed


def test_the_published_tables_are_the_saved_summaries():
    """The runs table and each scenario's Table 4 of docs/reports/wear/wear_report.md from
    summary.json (saved beside it, committed), through the report's own table code."""
    summary = json.loads((PUBLISHED / "summary.json").read_text(encoding="utf-8"))
    runs = {
        (name, variant): _Saved(summary[f"{name}-{variant}"])
        for name in analysis.SCENARIOS
        for variant in analysis.DEFAULT_VARIANTS
    }
    text = _published()
    assert report._runs_table(runs) in text
    for name in analysis.SCENARIOS:
        section = (
            f"## {name}\n\n### Table 4, ours beside the paper's\n\n{report._table4(runs, name)}\n\n"
        )
        assert section in text, name
    wall, cores = _wall_and_cores(text)
    assert f"Runs and report: {wall:.0f} s wall on {cores} cores" in text


def test_conditional_sections_follow_the_runs(fields):
    assert fields["claims_section"] == "" and fields["scenario_sections"] == ""
    assert fields["reused"] == ""
    assert fields["verdict_table"] == report.VERDICT_HEADER
    assert fields["discussion"].startswith("- **Wet sets and the axle loads.**")
    assert "(`AC-PAPER`: - kN" in fields["discussion"]  # no run: "-"
    other = report.numbers({}, params="ac4400cw")
    assert other["locomotive"] == "ac4400cw"
    assert other["discussion"].startswith("The discussion of the default locomotive's report")
    # a changed field changes the text there, and only there
    assert report.fill({**fields, "wall": "<W>"}).count("<W>") == 1


def test_the_figure_names_are_the_drawn_ones():
    """The report links :func:`report.figure_files` when it renders without drawing; the
    drawing plans the same files in the same order."""
    for name in analysis.SCENARIOS:
        names = report.figure_files(name)
        assert names == [str(Path("figures") / f) for f, _ in report._figure_plan(name)]
        assert len(names) == (13 if "dry-wet-dry" in name else 10)
    published = re.findall(r"^!\[[^]]+\]\((figures/[^)]+)\)$", _published(), re.M)
    assert published == [f for name in analysis.SCENARIOS for f in report.figure_files(name)]


# ---- (c) the published runs render the published report ------------------------------------
@pytest.mark.skipif(
    not (PUBLISHED / "runs").is_dir(),
    reason="docs/reports/wear/runs/ is not committed (hundreds of MB): `exuloco study wear "
    "--out docs/reports/wear` writes it",
)
def test_the_published_runs_render_the_published_report():
    """The runs saved beside the report (docs/reports/wear/runs/, kept out of git) give its
    Markdown byte for byte (about 7 s: loading 30 runs and the claims' measures)."""
    text = _published()
    wall, cores = _wall_and_cores(text)
    runs = analysis.stored_runs(PUBLISHED)
    assert report.fill(report.numbers(runs, wall=wall, cores=cores)) == text
