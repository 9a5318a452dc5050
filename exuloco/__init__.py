"""exuloco: heavy-haul locomotive traction, AC/DC drives and rail wear on Exudyn.

Importing this package does not import Exudyn; the model modules do, when used.
"""
from exuloco.parameters import PARAMETER_SETS, LocomotiveParameters, parameter_set

__all__ = ["LocomotiveParameters", "PARAMETER_SETS", "parameter_set"]
__version__ = "0.1.0"
