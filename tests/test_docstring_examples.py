"""Every module's docstring examples run (they are documentation that cannot drift)."""
import doctest
import importlib
import pkgutil

import pytest

PACKAGES = ["contact", "drives", "exuloco"]


def _modules():
    for package in PACKAGES:
        try:
            pkg = importlib.import_module(package)
        except ImportError:
            continue
        yield package
        for info in pkgutil.iter_modules(pkg.__path__, prefix=package + "."):
            yield info.name


@pytest.mark.parametrize("name", list(_modules()))
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS)
    assert result.failed == 0
