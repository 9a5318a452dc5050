"""The per-step hook between the mechanical model and the traction chain, and its record.

The Exudyn locomotive (``exuloco.locomotive.model``) calls its torque hook once per step with the
state at the step start; ``Recorder`` is that hook for ``simulate``. Each call it

1. stops the run when any axle's creep leaves ``max_creep`` (NaN included), raising
   ``SimulationDiverged`` with the time, the axle and the value;
2. records the chain's state (time, circuit state, request, commands, cuts, sanding) once
   per output step, keeping the latest in between for the final row;
3. advances the chain over the step and returns the wheel torques to apply;
4. reports progress every 0.5 s of simulated time.

The solver turns an exception inside the hook into its own error, so the recorder keeps what
went wrong (``failure``, ``interrupted``) for ``simulate`` to raise once the solver returns.

Example
-------
>>> import numpy as np
>>> from exuloco.simulation.traction import TractionChain
>>> chain = TractionChain("dc", axles=2)
>>> _ = chain.start(12.5, np.full(2, 12.5 / 0.508))
>>> hook = Recorder(chain, max_creep=0.5, every=1)
>>> class State:  # what the model passes: the step start's speeds and creeps
...     speed, angular_speed, creep = 12.5, np.full(2, 12.5 / 0.508), np.zeros(2)
>>> torque = hook(0.002, State())
>>> len(hook.rows), hook.rows[0][0], bool(np.all(torque > 0))
(1, 0.0, True)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


class SimulationDiverged(RuntimeError):
    """A run diverged or produced NaN; the message names the time, the axle and the quantity."""


class Recorder:
    """The model's torque hook for one run: creep guard, record, chain step, progress.

    Parameters
    ----------
    chain : TractionChain
        The started chain (``TractionChain.start``) the hook advances.
    max_creep : float
        The divergence guard [1]: a creep beyond it on any axle stops the run.
    every : int
        Record one row per ``every`` mechanical steps (the output step over the step).
    step : float, optional
        The mechanical step [s] (to count the steps from the time); default 2 ms.
    progress : callable, optional
        ``progress(t, duration)``, called every 0.5 s of simulated time.
    duration : float, optional
        The run's duration [s], passed to ``progress``.
    """

    def __init__(
        self,
        chain,
        max_creep: float,
        every: int,
        step: float = 2e-3,
        progress: Callable | None = None,
        duration: float = float("nan"),
    ):
        self.chain = chain
        self.max_creep = max_creep
        self.every = int(every)
        self._inverse_step = 1.0 / step
        self.progress = progress
        self.duration = duration
        #: one row per output step: (t, circuit state, request, commands, cuts, sanded)
        self.rows: list = []
        #: the latest step start's row between output steps (the run's final row)
        self.latest = None
        #: the divergence that stopped the run (raised by ``simulate``), or None
        self.failure: SimulationDiverged | None = None
        #: whether the user interrupted the run (Ctrl-C inside the hook)
        self.interrupted = False
        self._next_report = 0.0

    def __call__(self, t: float, state) -> np.ndarray:
        """The wheel torques [N m] over the step that ends at ``t`` [s], from ``state`` (the
        step start's ``speed``, ``angular_speed`` and ``creep``)."""
        chain = self.chain
        if t <= chain.t + 1e-12:  # the start, or a repeated call within a step
            return chain.torque
        try:
            if not float(np.max(np.abs(state.creep))) <= self.max_creep:  # NaN fails it too
                axle = next(i for i, c in enumerate(state.creep) if not abs(c) <= self.max_creep)
                raise SimulationDiverged(
                    f"creep on axle {axle + 1} = {float(state.creep[axle]):.4g} "
                    f"(limit {self.max_creep}) at t = {chain.t:.6g} s: the run diverged"
                )
            if self.every == 1 or round(chain.t * self._inverse_step) % self.every == 0:
                self.rows.append(
                    (
                        chain.t,
                        chain.x.copy(),
                        chain.request,
                        chain.command.copy(),
                        chain.cut.copy(),
                        chain.sanded.copy(),
                    )
                )
            else:  # the step start's state, kept for the final row (advance replaces them)
                self.latest = (
                    chain.t,
                    chain.x,
                    chain.request,
                    chain.command,
                    chain.cut,
                    chain.sanded,
                )
            torque = chain.advance(t, state.speed, state.angular_speed)
            if self.progress is not None and t >= self._next_report:
                self.progress(t, self.duration)
                self._next_report = t + 0.5
        except (SimulationDiverged, FloatingPointError) as err:
            self.failure = SimulationDiverged(str(err))
            raise self.failure from err
        except KeyboardInterrupt:  # Exudyn turns it into a solver error: kept, re-raised
            self.interrupted = True
            raise
        return torque

    def finish(self) -> list:
        """The rows with the last step start's appended when it is newer than the last row."""
        if self.latest is not None and (not self.rows or self.latest[0] > self.rows[-1][0]):
            self.rows.append(
                tuple(np.copy(x) if isinstance(x, np.ndarray) else x for x in self.latest)
            )
        return self.rows


__all__ = ["Recorder", "SimulationDiverged"]
