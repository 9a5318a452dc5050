"""The flat module paths of before the layers still import (``exuloco._moved``): each is the
module of its layer, with a DeprecationWarning naming it, and importing one leaves the public
functions of the same name (``exuloco.scenario``, ``exuloco.sweep``) in place."""

import importlib
import sys
import types

import pytest

import exuloco
from exuloco._moved import MOVED

#: exuloco's flat modules before the layers (git show f916822^:exuloco), but the ones that
#: stayed at the top (_fields, cli, defaults, io) and ``simulation`` (now the package that
#: exports ``simulate``, as the module did)
FLAT = (
    "assumptions cases drive_modes effort_curve gsa load_transfer modal modal_plots model "
    "parameters plausibility plots result_plots results rig run_plots scenario scenario_files "
    "schedules series_table slip_design soak statics sweep traction"
).split()


def test_every_old_flat_module_has_a_new_home():
    assert sorted(MOVED) == sorted(FLAT)


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_path_is_its_new_module_and_warns(old):
    new = importlib.import_module(MOVED[old])
    sys.modules.pop(f"exuloco.{old}", None)
    with pytest.warns(DeprecationWarning, match=f"exuloco.{old} moved to {MOVED[old]}"):
        module = importlib.import_module(f"exuloco.{old}")
    assert module is new
    assert new.__spec__.name == MOVED[old] and new.__name__ == MOVED[old]


def test_the_lines_older_docs_used_still_run():
    for old in ("scenario", "scenario_files", "sweep"):
        sys.modules.pop(f"exuloco.{old}", None)
    with pytest.warns(DeprecationWarning):
        from exuloco.scenario import scenario
        from exuloco.scenario_files import load_scenario, save_scenario
        from exuloco.sweep import sweep
    assert (scenario, load_scenario, save_scenario, sweep) == (
        exuloco.scenario,
        exuloco.load_scenario,
        exuloco.save_scenario,
        exuloco.sweep,
    )
    # the package's public functions are not replaced by the modules of the same old name
    assert isinstance(exuloco.scenario, types.FunctionType)
    assert isinstance(exuloco.sweep, types.FunctionType)
    assert exuloco.scenario("start-dry").name == "start-dry"


def test_an_unknown_name_is_still_an_import_error():
    with pytest.raises(ModuleNotFoundError, match="exuloco.no_such_module"):
        importlib.import_module("exuloco.no_such_module")
