"""Checks shared by the study-report template tests (``test_*_report_template.py``)."""

import ast
import re
from pathlib import Path

import pytest


def imports(path: Path, package: str) -> set[str]:
    """Modules a file imports (``from X import y`` gives X and X.y; relative ones are made
    absolute inside ``package``, e.g. ``"studies.start"``)."""
    parts = package.split(".")
    out = set()
    for node in ast.walk(ast.parse(Path(path).read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                module = ".".join(
                    parts[: len(parts) + 1 - node.level] + ([module] if module else [])
                )
            out.add(module)
            out |= {f"{module}.{a.name}" for a in node.names}
    return out


def template_parts(text: str):
    """(literal text, the field after it or None) pieces of a template's text (to read a
    rendered report's fields back through its prose)."""
    pos = 0
    for m in re.finditer(r"\$\{(\w+)\}|\$(\w+)", text):
        yield text[pos : m.start()], m.group(1) or m.group(2)
        pos = m.end()
    yield text[pos:], None


def assert_fields_match(template, fields: dict) -> None:
    """Every field of ``template`` is computed, every computed field is used, all as text."""
    assert template.is_valid()  # no stray "$" (a literal one is "$$")
    used = set(template.get_identifiers())
    assert used - set(fields) == set(), "template fields numbers() does not compute"
    assert set(fields) - used == set(), "computed fields the template does not use"
    assert all(isinstance(v, str) for v in fields.values())


def assert_fill_checks(report, fields: dict, field: str) -> None:
    """The fields fill ``report``'s template: every template field is computed and every
    computed field is used (:func:`assert_fields_match`), and a missing one (``field``, deleted
    from a copy) fails ``report.fill`` with a KeyError naming it."""
    assert_fields_match(report.template(), fields)
    assert field in fields, field
    partial = dict(fields)
    del partial[field]
    with pytest.raises(KeyError, match=re.escape(field)):
        report.fill(partial)


def assert_template_shipped(folder: str, name: str = "report.md.in") -> None:
    """``studies/<folder>/<name>`` (default the report's template) matches one of
    pyproject.toml's package-data globs for ``studies`` (so a wheel carries it)."""
    import tomllib
    from fnmatch import fnmatch

    root = Path(__file__).resolve().parents[2]
    data = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]
    globs = data["package-data"]["studies"]
    assert (root / "studies" / folder / name).is_file()
    assert any(fnmatch(f"{folder}/{name}", g) for g in globs), globs
