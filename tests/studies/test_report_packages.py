"""What every study package promises, checked once per package (``PACKAGES``): its templates
ship and are templates, its entry point is its ``write_report``, its analysis never imports a
report (nor matplotlib), its old names are aliases of it and it runs as a module, and no text
of its report names an issue. Each study's own numbers, sections, figures and published report
are tested in its ``test_<name>_report_template.py``."""

import importlib
import re
import subprocess
import sys
import tomllib
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from string import Template

import pytest
from template_checks import assert_template_shipped, imports

ROOT = Path(__file__).resolve().parents[2]
REPORTS = ROOT / "docs/reports"

#: a study's report module, under its package or by an old flat name
#: (``studies.start.report``, ``studies._uncertainty_report``)
REPORT_MODULE = re.compile(r"studies\.(\w+\.report|_\w*report)(\.|$)")
#: the word, as a word, in any case ("issue", "issues")
ISSUE = re.compile(r"\bissues?\b", re.IGNORECASE)


@dataclass(frozen=True)
class Package:
    #: the import name (``studies.<folder>``)
    module: str
    #: the analysis module's name inside the package
    analysis: str
    #: its name in pyproject.toml's ``[project.entry-points."exuloco.studies"]``
    entry_point: str
    #: old module name -> the module it is (the package, or its report)
    aliases: dict[str, str] = field(default_factory=dict)
    #: the published reports, under docs/reports/
    published: tuple[str, ...] = ()
    #: the third-party module the analysis imports that imports matplotlib itself (None: the
    #: analysis leaves matplotlib unimported)
    matplotlib_by: str | None = None

    @property
    def folder(self) -> str:
        return self.module.split(".", 1)[1]

    @property
    def package_aliases(self) -> list[str]:
        """The old names of the package itself (each runs as a module too)."""
        return [old for old, new in self.aliases.items() if new == self.module]


PACKAGES = (
    Package(
        "studies.modal",
        "identification",
        "modal",
        {"studies.modal_validation": "studies.modal"},
        ("modal/modal_report.md",),
        matplotlib_by="exudyn",  # with EXUDYN_SUPPRESS_UI_WINDOW_OPEN set (tests/conftest.py)
    ),
    Package(
        "studies.uncertainty",
        "analysis",
        "uncertainty",
        {"studies._uncertainty_report": "studies.uncertainty.report"},
        ("uncertainty/uncertainty_report.md",),
    ),
    Package(
        "studies.start",
        "analysis",
        "start",
        {"studies.start_study": "studies.start"},
        ("start/start_report.md", "start-ac4400cw/start_report.md"),
    ),
    Package(
        "studies.dc_circuit", "analysis", "dc-circuit", {}, ("dc_circuit/dc_circuit_report.md",)
    ),
    Package(
        "studies.controllers",
        "analysis",
        "controllers",
        {"studies.controller_design": "studies.controllers"},
        ("controllers/controller_report.md",),
        matplotlib_by="control",  # python-control imports matplotlib.pyplot
    ),
    Package(
        "studies.wear",
        "analysis",
        "wear",
        {"studies.wear_study": "studies.wear"},
        ("wear/wear_report.md", "wear-ac4400cw/wear_report.md"),
    ),
    Package(
        "studies.control",
        "analysis",
        "control",
        {"studies.control_study": "studies.control"},
        ("control/control_report.md",),
    ),
    Package(
        "studies.sensitivity", "analysis", "sensitivity", {}, ("sensitivity/sensitivity_report.md",)
    ),
)

each_package = pytest.mark.parametrize("pkg", PACKAGES, ids=lambda p: p.folder)
ALIASES = [(old, new) for p in PACKAGES for old, new in p.aliases.items()]
MODULES = [m for p in PACKAGES for m in (p.module, *p.package_aliases)]


def _report(pkg: Package):
    return importlib.import_module(f"{pkg.module}.report")


def _templates(pkg: Package) -> list[Path]:
    """The package's templates: ``report.md.in`` and any other ``*.md.in`` (wear's discussion)."""
    return sorted((ROOT / "studies" / pkg.folder).glob("*.md.in"))


def _entry_points() -> dict[str, str]:
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    return pyproject["project"]["entry-points"]["exuloco.studies"]


# ---- the table is every study package ------------------------------------------------------
def test_the_table_names_every_study_package():
    folders = {p.parent.name for p in (ROOT / "studies").glob("*/report.md.in")}
    assert folders == {p.folder for p in PACKAGES}
    assert set(_entry_points()) == {p.entry_point for p in PACKAGES}
    # the old names: the flat modules that make themselves another module
    shims = {
        f"studies.{f.stem}"
        for f in (ROOT / "studies").glob("*.py")
        if "sys.modules[__name__] = " in f.read_text(encoding="utf-8")
    }
    assert shims == {old for old, _ in ALIASES}
    for pkg in PACKAGES:
        assert (ROOT / "studies" / pkg.folder / f"{pkg.analysis}.py").is_file()
        for name in pkg.published:
            assert (REPORTS / name).is_file(), name


# ---- the templates ship; the entry point is the package's write_report ---------------------
@each_package
def test_the_templates_ship_with_the_package(pkg):
    report = _report(pkg)
    assert report.TEMPLATE == "report.md.in"
    assert (files(pkg.module) / report.TEMPLATE).is_file()
    names = [t.name for t in _templates(pkg)]
    assert report.TEMPLATE in names
    for name in names:
        assert_template_shipped(pkg.folder, name)
        assert (files(pkg.module) / name).is_file()
        assert Template((files(pkg.module) / name).read_text(encoding="utf-8")).is_valid(), name


@each_package
def test_the_entry_point_is_the_packages_write_report(pkg):
    module, name = _entry_points()[pkg.entry_point].split(":")
    # studies.<name>:write_report, or through an old name of the package: the same function
    assert module in (pkg.module, *pkg.package_aliases)
    assert name == "write_report"
    target = getattr(importlib.import_module(module), name)
    assert target is importlib.import_module(pkg.module).write_report
    assert callable(target)


@each_package
def test_the_report_template_is_a_string_template(pkg):
    report = _report(pkg)
    template = report.template()
    assert isinstance(template, Template)
    assert template.is_valid()  # no stray "$" (a literal one is "$$")
    assert template.get_identifiers()
    text = (files(pkg.module) / report.TEMPLATE).read_text(encoding="utf-8")
    assert template.template == text


# ---- the analysis never imports a report ---------------------------------------------------
def _forbidden(pkg: Package, modules: set[str]) -> set[str]:
    """The modules of ``modules`` the analysis of ``pkg`` must not import: any study's report
    (under its package or by an old name), the package itself or an old name of it (both
    bring the report's names), matplotlib."""
    return {
        m
        for m in modules
        if m == pkg.module
        or m in pkg.aliases
        or REPORT_MODULE.match(m)
        or m.split(".")[0] == "matplotlib"
    }


def test_the_import_walker_sees_relative_and_absolute_imports(tmp_path):
    """``imports`` makes relative imports absolute and sees those inside functions; the check
    refuses each way of reaching a report, and allows the analysis' own imports."""
    pkg = next(p for p in PACKAGES if p.folder == "start")
    refused = {
        "from . import report": {"studies.start", "studies.start.report"},
        "from .report import render": {"studies.start.report", "studies.start.report.render"},
        "import studies.start.report": {"studies.start.report"},
        "from studies.wear.report import claims": {
            "studies.wear.report",
            "studies.wear.report.claims",
        },
        "import studies._uncertainty_report": {"studies._uncertainty_report"},
        "from studies.start_study import findings": {
            "studies.start_study",
            "studies.start_study.findings",
        },
        "def f():\n    import matplotlib.pyplot as plt": {"matplotlib.pyplot"},
    }
    allowed = {
        "from .analysis import run_start": {
            "studies.start.analysis",
            "studies.start.analysis.run_start",
        },
        "from .. import _template": {"studies", "studies._template"},
        "from studies.wear.analysis import PAPER_CONTROLLER": {
            "studies.wear.analysis",
            "studies.wear.analysis.PAPER_CONTROLLER",
        },
    }
    f = tmp_path / "x.py"
    for source, expected in {**refused, **allowed}.items():
        f.write_text(source + "\n")
        found = imports(f, pkg.module)
        assert found == expected, source
        assert bool(_forbidden(pkg, found)) == (source in refused), source


@each_package
def test_the_analysis_never_imports_a_report(pkg):
    path = ROOT / "studies" / pkg.folder / f"{pkg.analysis}.py"
    imported = imports(path, pkg.module)
    assert not _forbidden(pkg, imported), sorted(imported)


@each_package
def test_importing_the_analysis_leaves_the_report_unimported(pkg):
    """At run time: the package, its analysis and its old names (what the workers load) leave
    every report unimported, and matplotlib too unless a library the analysis imports loads
    it itself."""
    loaded = ", ".join([pkg.module, f"{pkg.module}.{pkg.analysis}", *pkg.package_aliases])
    code = (
        f"import re, sys, {loaded}\n"
        f"reports = [m for m in sys.modules if re.match({REPORT_MODULE.pattern!r}, m)]\n"
        "assert not reports, f'reports imported: {reports}'\n"
    )
    if pkg.matplotlib_by is None:
        code += "assert 'matplotlib' not in sys.modules, 'matplotlib imported'\n"
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


# ---- the old names are the package; it runs as a module ------------------------------------
@pytest.mark.parametrize(("old", "new"), ALIASES, ids=[old for old, _ in ALIASES])
def test_the_old_name_is_the_same_module(old, new):
    assert importlib.import_module(old) is importlib.import_module(new)
    assert sys.modules[old] is sys.modules[new]


@each_package
def test_the_package_names_its_modules_objects(pkg):
    """Each name the package exports is its analysis' or its report's own object (the report's
    loaded on first use); an unknown name is an AttributeError naming it."""
    package = importlib.import_module(pkg.module)
    analysis = importlib.import_module(f"{pkg.module}.{pkg.analysis}")
    report = _report(pkg)
    lazy = getattr(package, "_FROM_REPORT", ())
    assert set(lazy) <= set(package.__all__)
    for name in package.__all__:
        value = getattr(package, name)
        if name in lazy:
            assert value is getattr(report, name), name
        elif hasattr(analysis, name):
            assert value is getattr(analysis, name), name
    with pytest.raises(AttributeError, match="no_such_name"):
        package.no_such_name  # noqa: B018


@pytest.mark.parametrize("module", MODULES)
def test_it_runs_as_a_module(module):
    done = subprocess.run(
        [sys.executable, "-m", module, "--help"], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage:") and "--out" in done.stdout, done.stdout


# ---- no report text names an issue ---------------------------------------------------------
def _strings(value) -> list[str]:
    """The strings of a NOTES value (a string, or a dict of them, nested)."""
    if isinstance(value, str):
        return [value]
    if isinstance(value, dict):
        value = value.values()
    return [s for v in value for s in _strings(v)]


@each_package
def test_no_report_text_names_an_issue(pkg):
    """A report says what a value is, not which issue or brief asked for it: its templates,
    its wordings (``report.NOTES``) and its published reports."""
    texts = {t.name: t.read_text(encoding="utf-8") for t in _templates(pkg)}
    texts["report.NOTES"] = "\n".join(_strings(_report(pkg).NOTES))
    texts |= {name: (REPORTS / name).read_text(encoding="utf-8") for name in pkg.published}
    assert texts["report.NOTES"]
    for name, text in texts.items():
        assert not ISSUE.search(text), name
