"""The traction chain joins built parts (``TractionParts``): the parts built from a config and
injected give the same chain; a circuit of one's own runs in it; the run's config travels with
its results and runs it again; the per-step hook (``Recorder``) stops a diverging run naming
the axle and the time."""

import numpy as np
import pytest

from drives import EnvelopeTable
from drives.adhesion_control import PIControllerParameters
from exuloco import LocomotiveParameters, TractionConfig, simulate
from exuloco.inputs.scenario import Scenario
from exuloco.simulation.recorder import Recorder, SimulationDiverged
from exuloco.simulation.results import Results
from exuloco.simulation.traction import TractionChain, TractionParts, build_parts

P = LocomotiveParameters()
SPEED = 12.5  # m/s
OMEGA = np.full(6, SPEED / P.wheel_radius)


def _torques(chain, steps=200, h=2e-3):
    chain.start(SPEED, OMEGA)
    return np.array([chain.advance((k + 1) * h, SPEED, OMEGA) for k in range(steps)])


@pytest.mark.parametrize("drive", ["dc", "dc-series"])
def test_injected_parts_make_the_chain_the_config_makes(drive):
    config = TractionConfig(drive)
    built = TractionChain(config, 6, 8, P)
    injected = TractionChain(config, 6, 8, P, parts=build_parts(config, 6, P))
    np.testing.assert_array_equal(_torques(built), _torques(injected))


class IdealCircuit:
    """A circuit of one's own: the motor torque is the command, at once (no electrical
    dynamics), one actuator per axle."""

    name = "ideal"
    slip_actuator = "axle"

    def __init__(self, axles):
        self.axles = axles
        self.actuator_groups = tuple((a,) for a in range(axles))

    def initial_state(self, commands, motor_speeds):
        return np.array(commands, float)

    def torque(self, x):
        return np.asarray(x, float)

    def step(self, t, x, commands, motor_speeds, dt):
        return np.array(commands, float), np.array(commands, float)

    def protect(self, t, x):
        pass


def test_a_circuit_of_ones_own_delivers_the_envelope_through_the_gear():
    """Without creep control at a fixed speed the wheel torque is gear x the envelope's motor
    torque per axle (the ramp starts at the request), the same on every axle."""
    config = TractionConfig("dc", creep_control=False, weight_transfer=False)
    parts = build_parts(config, 6, P)
    chain = TractionChain(config, 6, 8, P, parts=TractionParts(IdealCircuit(6), parts.controller))
    torque = _torques(chain, steps=50)
    request = EnvelopeTable(8, P.envelope())(SPEED)
    np.testing.assert_allclose(torque, P.gear_ratio * request, rtol=1e-12)


def test_parts_for_another_axle_count_are_refused():
    config = TractionConfig("dc")
    with pytest.raises(ValueError, match="parts.circuit has 6 axles, the chain 2"):
        TractionChain(config, 2, parts=build_parts(config, 6, P))


def test_a_saved_run_carries_its_config_and_runs_again_the_same(tmp_path):
    config = TractionConfig(
        "ac", controller=PIControllerParameters(set_point=0.03), weight_transfer=False
    )
    sc = Scenario("short", duration=0.2, settling_time=0.0)
    r = simulate(sc, config=config)
    assert r.config == config and r.controller == "pi"
    r.save(tmp_path / "run")
    back = Results.load(tmp_path / "run")
    assert back.config == config
    again = simulate(back.scenario, params=back.params, config=back.config)
    np.testing.assert_array_equal(again["creep"], r["creep"])


class _State:
    def __init__(self, creep):
        self.speed, self.angular_speed, self.creep = SPEED, OMEGA, np.asarray(creep, float)


def test_the_hook_stops_a_diverging_run_naming_the_axle_and_the_time():
    chain = TractionChain("dc", 6, 8, P)
    chain.start(SPEED, OMEGA)
    hook = Recorder(chain, max_creep=0.5, every=1)
    hook(2e-3, _State(np.zeros(6)))
    creep = np.zeros(6)
    creep[3] = np.nan  # NaN fails the guard too
    with pytest.raises(SimulationDiverged, match=r"creep on axle 4 = nan .* at t = 0.002 s"):
        hook(4e-3, _State(creep))
    assert isinstance(hook.failure, SimulationDiverged)
    assert [row[0] for row in hook.finish()] == [0.0]


def test_the_hook_records_every_output_step_and_keeps_the_last_row():
    chain = TractionChain("dc", 6, 8, P)
    chain.start(SPEED, OMEGA)
    seen = []
    hook = Recorder(chain, 0.5, every=5, step=2e-3, progress=lambda t, d: seen.append(t))
    for k in range(1, 13):
        hook(k * 2e-3, _State(np.zeros(6)))
    times = [round(row[0], 9) for row in hook.finish()]
    assert times == [0.0, 0.01, 0.02, 0.022]  # every 5th step start, and the last one
    assert seen == [2e-3]  # once per 0.5 s of simulated time
