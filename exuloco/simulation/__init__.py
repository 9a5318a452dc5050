"""One coupled run: the traction chain (``traction``: envelope, creep controller, power
circuit, joined from ``TractionParts``), the model's per-step hook (``recorder``),
``simulate`` (``run``), the run's ``Results``, the plausibility checks, the single-wheelset
rig and the creep-loop design on it (``rig``, ``slip_design``).
"""

from exuloco.simulation.config import TractionConfig
from exuloco.simulation.recorder import Recorder
from exuloco.simulation.results import Results
from exuloco.simulation.run import SimulationDiverged, simulate
from exuloco.simulation.traction import TractionChain, TractionParts, build_parts

__all__ = [
    "Recorder",
    "Results",
    "SimulationDiverged",
    "TractionChain",
    "TractionConfig",
    "TractionParts",
    "build_parts",
    "simulate",
]
