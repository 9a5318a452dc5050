"""``TractionConfig``: how the locomotive is driven, as one frozen, plain object.

The power circuit, its fidelity and overrides, the adhesion controller and its overrides, and
the traction options (creep control, drive sub-step and integrator, slip actuators, weight
transfer, sanding) travel together: ``simulate(..., config=...)`` and ``TractionChain(config,
...)`` take it, ``simulate(scenario, drive="ac", controller="pi", ...)`` is the shorthand that
builds one. The cheap checks run here (names and kinds, with the valid values); the chain
validates the rest (parameter ranges) when it is built, before any run.

Example
-------
>>> from exuloco.simulation.config import TractionConfig
>>> config = TractionConfig("ac", controller="pi", controller_params={"set_point": 0.03})
>>> config.replace(drive="dc").drive, config.to_dict()["controller_params"]
('dc', {'set_point': 0.03})
>>> try:
...     TractionConfig("maglev")
... except ValueError as err:
...     print(err)
TractionConfig.drive = 'maglev'; valid: 'dc', 'ac', 'dc-series', 'ac-bogie'
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from drives.adhesion_control import CONTROLLERS
from drives.circuits import CIRCUITS

FIDELITIES = ("averaged", "switching")
SLIP_CONTROLS = (None, "axle", "common")


class UnknownName(KeyError, ValueError):
    """A name that is not in its registry (a drive, a controller): a KeyError, as a registry
    lookup raises, and a ValueError, the project's bad-input error; its text unquoted."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def _choice(name: str, value, valid) -> None:
    if value not in valid:
        raise UnknownName(
            f"TractionConfig.{name} = {value!r}; valid: " + ", ".join(repr(v) for v in valid)
        )


@dataclass(frozen=True)
class TractionConfig:
    """The traction options of one run.

    Parameters
    ----------
    drive : str
        The power circuit, a name of ``drives.circuits.CIRCUITS``.
    fidelity : str
        "averaged" converters, or "switching" (the AC inverter's PWM).
    controller : str or parameters object, optional
        The adhesion controller by name (``drives.adhesion_control.CONTROLLERS``; default the
        paper's "threshold" law) or its parameter object.
    controller_params : dict
        Overrides {field: value} of the controller's parameters; ``gains="paper"`` selects the
        paper's PI gains instead of the circuit's designed ones.
    drive_params : dict
        Overrides {field: value} of the circuit's motor, converter and controller parameters.
    creep_control : bool
        False: the motors get the envelope request, no creep controller.
    substep : float, optional
        Sub-step of the drives [s] (default per circuit, ``drives.circuits.SUBSTEP_TIME``).
    integrator : str, optional
        "rk4", "exponential" or "euler" (default per circuit).
    slip_control : str, optional
        None (the circuit's own actuators), "axle" or "common" (the worst axle's cut for all).
    weight_transfer : bool, optional
        Each axle's request in proportion to its load (None: wherever the circuit can).
    sanding : bool, dict or ``SandingParameters``, optional
        Automatic sanding on slip (None or False: off).
    """

    drive: str = "dc"
    fidelity: str = "averaged"
    controller: object = None
    controller_params: dict = field(default_factory=dict)
    drive_params: dict = field(default_factory=dict)
    creep_control: bool = True
    substep: float | None = None
    integrator: str | None = None
    slip_control: str | None = None
    weight_transfer: bool | None = None
    sanding: object = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "drive", str(self.drive).lower())
        _choice("drive", self.drive, tuple(CIRCUITS))
        _choice("fidelity", self.fidelity, FIDELITIES)
        _choice("slip_control", self.slip_control, SLIP_CONTROLS)
        if isinstance(self.controller, str):
            _choice("controller", self.controller, tuple(CONTROLLERS))
        for name in ("controller_params", "drive_params"):
            value = getattr(self, name)
            if value is None:
                object.__setattr__(self, name, {})
            elif not isinstance(value, dict):
                raise ValueError(
                    f"TractionConfig.{name} must be a dict {{field: value}}, got {value!r}"
                )
            else:
                object.__setattr__(self, name, dict(value))
        if not isinstance(self.creep_control, bool):
            raise ValueError(
                f"TractionConfig.creep_control must be True or False, got {self.creep_control!r}"
            )

    @classmethod
    def option_names(cls) -> tuple[str, ...]:
        """The fields, as ``simulate`` takes them by keyword."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def replace(self, **changes) -> TractionConfig:
        """A copy with ``changes`` (validated).

        Parameters
        ----------
        **changes
            New values of fields, by name (``drive="ac"``, ``controller="pi"``, ...).
        """
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_dict(cls, data: dict) -> TractionConfig:
        """The config of ``to_dict``'s plain values (a controller's field dict back into its
        law's parameter object, ``data["controller_law"]``; a sanding field dict is taken as
        it is).

        Parameters
        ----------
        data : dict
            ``to_dict()``'s output, with ``"controller_law"`` where the controller was a
            parameter object.

        Examples
        --------
        >>> c = TractionConfig("ac", controller="pi", controller_params={"gains": "paper"})
        >>> TractionConfig.from_dict(c.to_dict()) == c
        True
        """
        values = dict(data)
        law = values.pop("controller_law", None)
        if isinstance(values.get("controller"), dict):
            values["controller"] = CONTROLLERS[law][0](**values["controller"])
        return cls(**values)

    def to_dict(self) -> dict:
        """Plain values (a controller or sanding parameter object as its field dict; a
        controller's law then named in ``"controller_law"``, for ``from_dict``)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if dataclasses.is_dataclass(self.controller):
            # the parameter classes make_controller takes as objects are one law's each
            out["controller_law"] = next(
                law for law, (cls, _) in CONTROLLERS.items() if type(self.controller) is cls
            )
        for name in ("controller", "sanding"):
            if dataclasses.is_dataclass(out[name]):
                out[name] = dataclasses.asdict(out[name])
        return out
