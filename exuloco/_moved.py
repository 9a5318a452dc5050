"""The flat module paths of exuloco before its layers, kept importable.

``from exuloco.scenario_files import load_scenario`` (the form older docs and scripts use)
imports the module from its layer, here ``exuloco.inputs.scenario_files``, and warns once with
a ``DeprecationWarning`` naming the new path. A finder on ``sys.meta_path`` does it on demand,
so none of the old names is imported until it is asked for. The names themselves are
importable from ``exuloco`` (``from exuloco import load_scenario``).

Example
-------
>>> import importlib, warnings
>>> with warnings.catch_warnings():
...     warnings.simplefilter("ignore", DeprecationWarning)
...     old = importlib.import_module("exuloco.scenario_files")
>>> old is importlib.import_module("exuloco.inputs.scenario_files")
True
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
import warnings

#: old flat module (``exuloco.<name>``) -> its module now
MOVED = {
    "assumptions": "exuloco.inputs.assumptions",
    "cases": "exuloco.sweeps.cases",
    "drive_modes": "exuloco.simulation.drive_modes",
    "effort_curve": "exuloco.plotting.effort_curve",
    "gsa": "exuloco.sweeps.gsa",
    "load_transfer": "exuloco.inputs.load_transfer",
    "modal": "exuloco.locomotive.modal",
    "modal_plots": "exuloco.plotting.modes",
    "model": "exuloco.locomotive.model",
    "parameters": "exuloco.inputs.parameters",
    "plausibility": "exuloco.simulation.plausibility",
    "plots": "exuloco.plotting.adhesion",
    "result_plots": "exuloco.plotting.results",
    "results": "exuloco.simulation.results",
    "rig": "exuloco.simulation.rig",
    "run_plots": "exuloco.plotting.runs",
    "scenario": "exuloco.inputs.scenario",
    "scenario_files": "exuloco.inputs.scenario_files",
    "schedules": "exuloco.inputs.schedules",
    "series_table": "exuloco.simulation.series_table",
    "slip_design": "exuloco.simulation.slip_design",
    "soak": "exuloco.inputs.soak",
    "statics": "exuloco.locomotive.statics",
    "sweep": "exuloco.sweeps.runner",
    "traction": "exuloco.simulation.traction",
}


class _Alias(importlib.abc.Loader):
    """Loads an old name as the module it moved to (the same object)."""

    def __init__(self, target: str):
        self.target = target

    def create_module(self, spec):
        module = importlib.import_module(self.target)
        self.spec = module.__spec__  # the import machinery sets the alias's spec on it
        return module

    def exec_module(self, module) -> None:
        module.__spec__ = self.spec  # already executed, under its own name: keep that


class MovedModuleFinder(importlib.abc.MetaPathFinder):
    """Finds ``exuloco.<old name>`` of ``MOVED`` and warns that it moved."""

    def find_spec(self, fullname, path=None, target=None):
        package, _, name = fullname.rpartition(".")
        if package != "exuloco" or name not in MOVED:
            return None
        new = MOVED[name]
        warnings.warn(
            f"{fullname} moved to {new} (exuloco's layers, docs/DEVELOP.md); "
            f"import it from there, or its public names from exuloco",
            DeprecationWarning,
            stacklevel=2,
        )
        return importlib.machinery.ModuleSpec(fullname, _Alias(new))


class _Package(types.ModuleType):
    """exuloco's module class: importing an old module path binds the module on the package
    (``exuloco.scenario``), which would hide the public function of the same name
    (``exuloco.scenario``, ``exuloco.sweep``); that one binding is skipped."""

    def __setattr__(self, name, value):
        current = self.__dict__.get(name)
        if (
            name in MOVED
            and isinstance(value, types.ModuleType)
            and current is not None
            and not isinstance(current, types.ModuleType)
        ):
            return
        super().__setattr__(name, value)


def install(package: str = "exuloco") -> None:
    """Put the finder on ``sys.meta_path`` (once) and give ``package`` the module class that
    keeps its public names."""
    if not any(isinstance(f, MovedModuleFinder) for f in sys.meta_path):
        sys.meta_path.append(MovedModuleFinder())
    sys.modules[package].__class__ = _Package
