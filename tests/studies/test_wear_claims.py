"""The wear study's published numbers are what the code computes.

- fast: docs/reports/wear/wear_report.md (its Table 4 and the claims that need no time
  series) and the headline numbers of docs/STUDY.md ("What the study finds") against the saved
  summaries of the same runs (docs/reports/wear/summary.json), through the study's own table
  code;
- recomputed (in the default run, about 2 minutes on 2 cores): the 21 runs of 50 s, then the
  study's claim functions (``studies.wear.report``: ``claims``, ``discussion``, ``_table4``)
  must print exactly the report's text, and the headline numbers must follow from them, so a
  change that moves the published numbers fails CI.
"""

import json
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from contact.wear import N_PER_MM2
from exuloco.defaults import DEFAULT_STEP
from studies.wear import DEFAULT_VARIANTS, analysis, report
from studies.wear.report import claims, discussion

ROOT = Path(__file__).resolve().parents[2]
REPORT = (ROOT / "docs/reports/wear/wear_report.md").read_text(encoding="utf-8")
SUMMARY = json.loads((ROOT / "docs/reports/wear/summary.json").read_text(encoding="utf-8"))
#: the headline numbers' page (docs/STUDY.md, "What the study finds"), one space between words
HEADLINE = " ".join((ROOT / "docs/STUDY.md").read_text(encoding="utf-8").split())
DRY_WET, WET_DRY = "dry-wet-polach", "dry-wet-dry-polach"


def section(title: str, level: str = "##") -> str:
    start = REPORT.index(f"\n{level} {title}\n") + len(title) + len(level) + 3
    end = REPORT.find(f"\n{level} ", start)
    return REPORT[start:] if end < 0 else REPORT[start:end]


def table_rows(text: str) -> list[list[str]]:
    """The body rows of the first Markdown table in ``text``, as lists of cells."""
    lines = [line for line in text.splitlines() if line.startswith("|")]
    return [[c.strip() for c in line.strip().strip("|").split(" | ")] for line in lines[2:]]


def report_claims() -> dict:
    return {row[0]: (row[1], row[2]) for row in table_rows(section("The paper's claims, checked"))}


def published_table4(name: str) -> str:
    return section(name).split("### Table 4, ours beside the paper's\n\n", 1)[1].split("\n\n", 1)[0]


def headline_number(pattern: str) -> tuple:
    match = re.search(pattern, HEADLINE)
    assert match, f"docs/STUDY.md no longer says: {pattern}"
    return tuple(float(g) for g in match.groups())


# --- from the saved summaries ------------------------------------------------------------------
def stub(summary: dict):
    """A stand-in for a run with the saved phase statistics in SI (what ``_table4`` reads)."""
    stats = {
        name: {
            "wear_index_mean": np.array(ph["wear_index_mean"]) * N_PER_MM2,
            "wear_index_std": np.array(ph["wear_index_std"]) * N_PER_MM2,
            "wear_rate_mean": np.array(ph["wear_rate_g_s_mean"]) / 1e3,
            "creep_mean": np.array(ph["creep_percent_mean"]) / 100,
            "tangential_force_mean": np.array(ph["traction_kN_mean"]) * 1e3,
        }
        for name, ph in summary["phases"].items()
    }
    return SimpleNamespace(phase_statistics=lambda: stats)


def saved(name, variant):
    return SUMMARY[f"{name}-{variant}"]


def wet_traction(variant):  # per axle, kN, wet steady of dry-wet-polach
    return float(np.mean(saved(DRY_WET, variant)["phases"]["wet steady"]["traction_kN_mean"]))


def wear_mass(variant):  # whole locomotive, g, after settling, dry-wet-dry-polach
    return float(np.sum(saved(WET_DRY, variant)["wear_mass_g"]))


def test_report_table4_is_the_saved_runs_statistics():
    for name in ("dry-wet-polach", "dry-wet-dry-polach", "dry-wet-dry"):
        runs = {(name, v): stub(saved(name, v)) for v in DEFAULT_VARIANTS}
        expected = report._table4(runs, name)
        assert published_table4(name) == expected, name


def test_report_claims_follow_from_the_saved_runs():
    published = report_claims()
    t = {v: wet_traction(v) for v in DEFAULT_VARIANTS}
    ours = published["AC gives 10-20 % more traction than DC (wet steady)"][0]
    assert ours.startswith(
        f"wet steady traction per axle: DC {t['dc']:.1f} kN, AC "
        f"{t['ac']:.1f} kN (AC/DC = {t['ac'] / t['dc']:.3f})"
    )
    m = {v: wear_mass(v) for v in DEFAULT_VARIANTS}
    ours = published["AC wears about 60 % more rail overall than DC (paper's conclusion)"][0]
    assert ours == (
        f"wear mass after settling, whole locomotive, {WET_DRY}: DC {m['dc']:.1f} g, "
        f"AC {m['ac']:.1f} g (AC/DC = {m['ac'] / m['dc']:.3f})"
    )
    bogie = (
        "AC wears about 60 % more rail overall than DC, as locomotives are built "
        "(ac-bogie against dc-series)"
    )
    assert published[bogie] == (
        f"wear mass after settling, {WET_DRY}: AC per bogie {m['ac-bogie']:.1f} g, DC series "
        f"{m['dc-series']:.1f} g (AC/DC = {m['ac-bogie'] / m['dc-series']:.3f})",
        "**no**",
    )
    for d in ("dc", "ac"):  # the phase windows are the claim's windows (5-10 s, 10-18 s)
        phases = saved(WET_DRY, d)["phases"]
        dry = np.mean(phases["dry steady"]["wear_index_mean"])
        wet = np.mean(phases["wet transient"]["wear_index_mean"])
        ours = published[
            f"dry to wet is the most damaging transient, about 5x steady dry ({d.upper()})"
        ][0]
        assert f"dry steady {dry:.2f}, dry to wet 10-18 s {wet:.2f}" in ours
        assert ours.endswith(f"dry to wet / dry steady = {wet / dry:.1f}")


def test_headline_numbers_follow_from_the_saved_runs():
    phases = saved(WET_DRY, "dc")["phases"]
    ratio = np.mean(phases["wet transient"]["wear_index_mean"]) / np.mean(
        phases["dry steady"]["wear_index_mean"]
    )
    (times,) = headline_number(r"dry to wet raises the wear index about (\d+)x over steady dry")
    assert times == round(ratio)
    more, less = headline_number(r"AC pulls (\d+) % more in the wet and wears (\d+) % less rail")
    assert more == round(100 * (wet_traction("ac-bogie") / wet_traction("dc-series") - 1))
    assert less == round(100 * (1 - wear_mass("ac-bogie") / wear_mass("dc-series")))
    (creep,) = headline_number(r"holds a bogie's three axles near one creep \(about ([\d.]+) %\)")
    wet = saved(DRY_WET, "ac-bogie")["phases"]["wet steady"]["creep_percent_mean"]
    assert creep == pytest.approx(np.mean(wet), abs=0.05)


# --- recomputed ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("wear")
    quiet = lambda *args: None  # noqa: E731
    found = analysis.run_all(out, DEFAULT_VARIANTS, (DRY_WET, WET_DRY), log=quiet, workers=2)
    found.update(analysis.run_all(out, ("dc",), ("dry-wet-dry",), log=quiet, workers=1))
    return found


def test_recomputed_claims_print_the_report(runs):
    published = report_claims()
    computed = claims(runs, WET_DRY, DRY_WET)
    assert [c["claim"] for c in computed] == list(published)
    for c in computed:
        assert (c["ours"], "yes" if c["agree"] else "**no**") == published[c["claim"]], c["claim"]
    for name in (DRY_WET, WET_DRY):
        assert published_table4(name) == report._table4(runs, name), name
    assert section("Discussion").strip() == discussion(runs, DEFAULT_STEP).strip()


def test_recomputed_runs_give_the_headline_numbers(runs):
    r = runs[(WET_DRY, "dc")]
    peak = r["wear_index"][r.window(20.0, 25.0)].max() / N_PER_MM2
    (published,) = headline_number(
        r"wet to dry gives a short wear-index peak "
        r"\(about ([\d.]+) N/mm²\)"
    )
    assert published == pytest.approx(peak, abs=0.05)
    hz, paper_settle, designed_settle = headline_number(
        r"the paper's gains on the series circuit hunt at ([\d.]+) Hz and settle in ([\d.]+) s "
        r"against ([\d.]+) s with its designed controller"
    )
    # where the loops act: the rod at the bogie frame's mass centre
    paper = runs[(DRY_WET, "dc-series-paper-high-rod")]
    assert hz == pytest.approx(analysis.dominant_frequency(paper, (20.0, 50.0), axle=3), abs=0.05)
    assert paper_settle == pytest.approx(analysis.settling_time(paper, 10.0, 50.0), abs=0.05)
    assert designed_settle == pytest.approx(
        analysis.settling_time(runs[(DRY_WET, "dc-series-high-rod")], 10.0, 50.0), abs=0.05
    )
    more, less = headline_number(
        r"Where the leading axles do reach the threshold \(the rod at the "
        r"bogie frame's mass centre, `gt46ace-high-rod`\), AC per bogie "
        r"pulls (\d+) % more in the wet and wears (\d+) % less"
    )
    t = {
        v: runs[(DRY_WET, v)].phase_statistics()["wet steady"]["tangential_force_mean"].sum()
        for v in ("ac-bogie-high-rod", "dc-series-high-rod")
    }
    m = {
        v: runs[(WET_DRY, v)].wear_mass().sum() for v in ("ac-bogie-high-rod", "dc-series-high-rod")
    }
    assert more == round(100 * (t["ac-bogie-high-rod"] / t["dc-series-high-rod"] - 1))
    assert less == round(100 * (1 - m["ac-bogie-high-rod"] / m["dc-series-high-rod"]))
