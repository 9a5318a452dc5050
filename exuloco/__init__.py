"""exuloco: heavy-haul locomotive traction, AC/DC drives and rail wear on Exudyn.

Importing this package does not import Exudyn; the model modules do, when used.
"""
from exuloco.parameters import PARAMETER_SETS, LocomotiveParameters, parameter_set

from exuloco.simulation import SimulationDiverged, simulate
from exuloco.sweep import sweep

__all__ = ["LocomotiveParameters", "PARAMETER_SETS", "SimulationDiverged", "parameter_set",
           "simulate", "sweep"]
__version__ = "0.1.0"
