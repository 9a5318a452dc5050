"""The controller-design report's structure: its prose is a template whose fields are all
computed (studies/controllers/report.md.in, filled by studies.controllers.report), the quick
report names no issue, and the published report's numbers are the code's where they are cheap
to recompute. What every study package shares (the template ships, the analysis never imports
the report, the old name, no issue in the template, its wordings or the published report) is
in test_report_packages.py.

The study stores no results beside its report, so the fields come from one quick run
(``write_report(quick=True)``, about 20 s, the figures included); the fields that do not depend
on the quick flag (the current loops, the rig's creep loops, the circuits at their design point,
the linear predictions, the drives' and the locomotive's constants, the torque cuts and the AC
drive's delay loops) must equal the published report's.
"""

import re
from pathlib import Path

import pytest
from template_checks import assert_fill_checks, template_parts

import studies.controllers as controllers
from drives.slip_gains import DESIGNED_GAINS
from studies.controllers import analysis, report

ROOT = Path(__file__).resolve().parents[2]
PUBLISHED = ROOT / "docs/reports/controllers/controller_report.md"

#: the fields computed by code that the quick flag does not reach: the published (full) report
#: and a quick run give them alike
QUICK_INDEPENDENT = (
    # the current loops, the converter delays, the drives' constants
    "dc_bandwidth",
    "ac_bandwidth",
    "dc_delay_phase_margin",
    "dc_delay_gain_margin",
    "ac_delay_phase_margin",
    "ac_delay_gain_margin",
    "current_loop_rows",
    "dc_lag",
    "ac_lag",
    "ac_over_dc",
    "dc_delay",
    "ac_delay",
    "rotor_time_constant",
    "flux_bandwidth",
    "current_limit",
    "trip_current",
    "top_speed",
    # the torque cuts
    "cut_motor_speed",
    "cut_torque",
    "cut_torque_after",
    "cut_rows",
    "settle_ratio",
    "switching_ripple",
    # the rig, its locomotive and its creep loops
    "leading_load",
    "load_transfer",
    "locomotive",
    "default_rod_height",
    "default_load_transfer",
    "rig_mass",
    "rig_resistance",
    "rig_spin_inertia",
    "macro_slip_margin",
    "stable_gain_margin",
    "stable_phase_margin",
    "creep_rows",
    "steep_bandwidth",
    "hold_crossover_hz",
    "hold_crossover",
    "dc_over_hold",
    "ac_over_hold",
    "loop_gain",
    "pi_rows",
    # the AC drive's delay loops; the circuits' stiffness; the wet sets
    "delay",
    "undelayed_overshoot",
    "modulus_optimum",
    "delay_rows",
    "delay_step_overshoot",
    "stiffness_torque",
    "stiffness_force",
    "n_series",
    "n_stiff_bus",
    "n_induction",
    "induction_slip",
    "stiffness_rows",
    "stiffness_held",
    "wet_rows",
    "wet_peak_creep",
    "wet_peak_over_request",
    "wet_steady_creep",
    "wet_leading_steady",
    "polach_static_steady",
    "wet_static_exceed",
    "polach_static_exceed",
    "request_ratio",
    "polach_peak",
    "polach_peak_creep",
    # the circuits at their design point and the linear predictions of the coupled runs
    "circuit_load_transfer",
    "phase_crossovers",
    "dc_paper_crossover",
    "dc_designed_crossover",
    "pi_form_rows",
    "form_gap",
    "sample_period",
    "paper_growth",
    "paper_linear",
    "paper_transfer",
    "paper_transfer_growth",
    "series_zero",
    "designed_fixed",
    "designed_transfer",
    "summary_hunting_linear",
    "summary_decay_fixed",
    "summary_decay_transfer",
    "design_margin_transfer",
    "design_margin_fixed",
    "dc_gain_fixed",
    "dc_gain_transfer",
    "load_pattern",
    "coupled_drive",
    "coupled_scenario",
    "coupled_wet",
    "settle",
    "figure_list",
)


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """One quick report, written by ``write_report``, with the results it was rendered from:
    (folder, Markdown, results, fields)."""
    out = tmp_path_factory.mktemp("controllers")
    kept = {}
    run_study = controllers.run_study

    def keep(quick=False, params=None):
        kept["results"] = run_study(quick, params)
        return kept["results"]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(controllers, "run_study", keep)
        path = controllers.write_report(out, quick=True)
    text = path.read_text(encoding="utf-8")
    elapsed = float(re.search(r"in (\d+) s \(\*\*quick mode", text).group(1))
    return out, text, kept["results"], report.numbers(kept["results"], elapsed)


def read_fields(text: str, quick: bool = False) -> dict[str, str]:
    """The fields of a rendered report, read back through the template's prose (None if the
    text is not the template's). Two fields stand side by side in the template (a list and
    its quick note, an axle and its name): the quick notes are read as what ``quick`` makes
    them, the axle as digits."""
    notes = {
        "quick_note": report.NOTES["quick"],
        "circuits_quick_note": report.NOTES["circuits_quick"],
        "coupled_quick_note": report.NOTES["coupled_quick"],
    }
    given = {k: (v if quick else "") for k, v in notes.items()}
    pattern, names = "", []
    for literal, name in template_parts(report.template().template):
        pattern += re.escape(literal)
        if name in given:
            pattern += re.escape(given[name])
        elif name:
            field = r"\d+" if name == "controlled_axle" else ".*?"
            pattern += f"(?P<{name}>{field})" if name not in names else f"(?P={name})"
            names.append(name)
    match = re.fullmatch(pattern, text, flags=re.DOTALL)
    return None if match is None else {**match.groupdict(), **given}


# ---- (a) the template's fields and the computed ones are the same set ----------------------
def test_the_fields_fill_the_template(quick):
    _, _, _, fields = quick
    assert_fill_checks(report, fields, "circuit_sections")


def test_the_report_is_its_fields_filled_into_the_template(quick):
    """``write_report`` wrote ``fill(numbers(results))``; a changed field changes the text
    there, and only there."""
    _, text, _, fields = quick
    assert report.fill(fields) == text
    assert read_fields(text, quick=True) == fields
    changed = report.fill({**fields, "elapsed": "<W>"})
    assert changed.count("<W>") == 1


# ---- (b) the quick report: its figures, sections and notes ----------------------------------
def test_the_quick_report_links_its_figures(quick):
    out, text, _, _ = quick
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    # 10 of the rig and the drives, a Bode plot per circuit, the coupled runs
    assert len(images) == 15
    assert sorted(images) == sorted(report.figure_files())
    assert sorted(p.name for p in out.glob("*.png")) == sorted(images)
    for name in images:
        assert (out / name).stat().st_size > 10_000
    for drive in analysis.CIRCUITS:
        assert f"creep_loop_bode_{drive}.png" in images and f"### {drive}\n" in text
    for heading in (
        "## 2. Current loops",
        "## 2b. The AC drive under field weakening",
        "## 3. Creep loop",
        "Why the AC and DC torque",
        "## 3b. The creep loop of each power circuit",
        "## 3c. The coupled 21-DOF run against the linear loop",
        "**The paper's gains on the series circuit are unstable",
        "**Other controllers with a PI.**",
        "## 5. Does the paper's Table 3 wet set exceed 4 % creep?",
    ):
        assert heading in text
    assert not re.search(r"\bnan\b", text)
    # the quick notes are there, each once
    for note in ("quick", "circuits_quick", "coupled_quick"):
        assert text.count(report.NOTES[note]) == 1
    # the series circuit's instability is said in its own section only
    sections = re.split(r"^### ", text, flags=re.MULTILINE)
    series = next(s for s in sections if s.startswith(analysis.COUPLED_DRIVE + "\n"))
    assert "**The paper's gains on the series circuit are unstable" in series


# ---- (c) no issue named -------------------------------------------------------------------
def test_no_report_text_names_an_issue(quick):
    """The report says what a value is, not which issue or brief asked for it: beyond what
    test_report_packages.py reads (the template, NOTES, the published report), all of
    report.py's text and the rendered quick report."""
    _, text, _, _ = quick
    sources = {
        "report.py": Path(report.__file__).read_text(encoding="utf-8"),
        "quick report": text,
    }
    for name, source in sources.items():
        assert not re.search(r"\bissues?\b", source, flags=re.IGNORECASE), name


# ---- (d) the published report's numbers are the code's where they are cheap -----------------
@pytest.fixture(scope="module")
def published():
    fields = read_fields(PUBLISHED.read_text(encoding="utf-8"))
    assert fields is not None, "the published report's prose is not the template's"
    return fields


def test_the_published_report_is_the_template_filled(published):
    assert report.fill(published) == PUBLISHED.read_text(encoding="utf-8")
    assert published["quick_note"] == ""
    assert published["circuit_speeds"] == ", ".join(
        f"{v * 3.6:.0f}" for v in analysis.CIRCUIT_SPEEDS
    )
    assert published["circuit_conditions"] == ", ".join(analysis.CONDITIONS)


@pytest.mark.parametrize("name", QUICK_INDEPENDENT)
def test_the_published_numbers_are_the_codes(published, quick, name):
    _, _, _, fields = quick
    assert published[name] == fields[name]


def test_the_published_designed_gains_are_drives_slip_gains(published, quick):
    """Each circuit's designed kp, ki, crossover and margin in the published report are
    ``drives.slip_gains.DESIGNED_GAINS``'s, in its section and in the PI-form table, and the
    design point's loop (as analysed sampled) is the quick run's."""
    _, _, _, fields = quick
    designed = re.compile(
        r"^### (?P<drive>\S+)\n\n\* Designed: kp = (?P<kp>[\d.]+), ki = (?P<ki>[\d.]+) /s, "
        r"crossover (?P<crossover>[\d.]+) rad/s \((?P<hz>[\d.]+) Hz\) with (?P<pm>[\d.]+) deg "
        r"at the design point \(as analysed sampled: (?P<sampled>[^)]*)\)",
        flags=re.MULTILINE,
    )
    found = {m["drive"]: m for m in designed.finditer(published["circuit_sections"])}
    quick_found = {m["drive"]: m for m in designed.finditer(fields["circuit_sections"])}
    assert set(found) == set(quick_found) == set(analysis.CIRCUITS)
    for drive, m in found.items():
        g = DESIGNED_GAINS[drive]
        assert (float(m["kp"]), float(m["ki"]), float(m["crossover"])) == (
            g.kp,
            g.ki,
            g.crossover,
        )
        assert float(m["pm"]) == g.phase_margin
        assert m["hz"] == f"{g.crossover / (2 * 3.141592653589793):.2f}"
        assert m["sampled"] == quick_found[drive]["sampled"]
    rows = [line.split(" | ") for line in published["pi_form_rows"].splitlines()]
    assert {r[0].lstrip("| "): (float(r[1]), float(r[2])) for r in rows} == {
        d: (DESIGNED_GAINS[d].kp, DESIGNED_GAINS[d].ki) for d in analysis.CIRCUITS
    }
