"""exuloco: heavy-haul locomotive traction, AC/DC drives and rail wear on Exudyn.

The public API, flat: the inputs (``LocomotiveParameters``, ``parameter_set``, ``Scenario``,
``scenario``, ``load_scenario``), one run (``simulate``, ``Results``, ``SimulationDiverged``),
many runs (``sweep``). The sub-packages are the layers (docs/DEVELOP.md): ``inputs`` <
``locomotive`` (the only one that imports Exudyn, when a model is built) < ``simulation`` <
``sweeps``, ``plotting`` < ``cli``. Importing this package does not import Exudyn. The flat
module paths of before the layers (``exuloco.scenario_files``, ...) still import, with a
``DeprecationWarning`` naming the new one (``exuloco._moved``).
"""

from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as _version

from exuloco import _moved
from exuloco.inputs.parameters import PARAMETER_SETS, LocomotiveParameters, parameter_set
from exuloco.inputs.scenario import PRESETS, Scenario, scenario
from exuloco.inputs.scenario_files import load_scenario, save_scenario
from exuloco.simulation.config import TractionConfig
from exuloco.simulation.results import Results
from exuloco.simulation.run import SimulationDiverged, simulate
from exuloco.sweeps.runner import sweep

_moved.install()

__all__ = [
    "LocomotiveParameters",
    "PARAMETER_SETS",
    "PRESETS",
    "Results",
    "Scenario",
    "SimulationDiverged",
    "TractionConfig",
    "load_scenario",
    "parameter_set",
    "save_scenario",
    "scenario",
    "simulate",
    "sweep",
]

try:  # the one version, pyproject.toml's, read from the installed metadata
    __version__ = _version("exuloco")
except PackageNotFoundError:  # pragma: no cover - a source tree that is not installed
    __version__ = "0+unknown"
