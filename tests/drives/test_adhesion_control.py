"""The adhesion-controller family on one wheel against closed forms: set points held on a
rising adhesion curve, the PI loop's poles against python-control, the readhesion law's shape,
and the refusal of unknown names and bad values."""
import math

import control
import numpy as np
import pytest

from contact import hertz_patch, polach_force
from drives.adhesion_control import CONTROLLERS, make_controller, readhesion_law
from exuloco import LocomotiveParameters

P = LocomotiveParameters()
AXLE_LOAD = P.static_axle_load - 68e3        # the unloaded leading axle [N]
PATCH = hertz_patch(AXLE_LOAD / 2, P.wheel_radius, P.rail_crown_radius, P.youngs_modulus,
                    P.poisson_ratio)
R, J, V = P.wheel_radius, 1351.0, 12.5
DT = 1e-3


def axle_force(creep: float, condition: str = "polach-wet") -> float:
    """Tangential force of the axle's two wheels [N] (Polach at the leading-axle load)."""
    return 2 * float(polach_force(AXLE_LOAD / 2, creep, V, condition, PATCH))


def wheel_sample(creep: float, torque: float, condition: str = "polach-wet",
                 substeps: int = 4) -> float:
    """The creep after one controller sample with the wheel torque held (train speed held):
    J d omega/dt = T - R F(s), s = (omega R - V)/V, RK4."""
    h = DT / substeps
    f = lambda s: (torque - R * axle_force(s, condition)) * R / (J * V)
    for _ in range(substeps):
        k1 = f(creep)
        k2 = f(creep + 0.5 * h * k1)
        k3 = f(creep + 0.5 * h * k2)
        k4 = f(creep + h * k3)
        creep += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return creep


def run(law, request: float, seconds: float, creep: float = 0.005) -> tuple:
    law.reset(1)
    for _ in range(int(seconds / DT)):
        law.samples(1, DT, np.array([creep]), request, request, 1e12)
        creep = wheel_sample(creep, request * (1 - law.cut[0]))
    return creep, request * (1 - law.cut[0])


@pytest.mark.parametrize("name, overrides, target", [
    ("pi", {"set_point": 0.03}, 0.03),
    ("threshold", {"threshold": 0.03}, 0.03),
    ("pi", {"set_point": 0.05}, 0.05),
])
def test_a_demand_above_the_curve_settles_at_the_set_point_with_its_force(name, overrides,
                                                                          target):
    """On Polach's wet curve (rising to its peak near 9 %) a request above R F(s_set) is held
    at s_set, and the wheel torque is R F(s_set) (Polach's closed form at that creep)."""
    request = 1.3 * R * axle_force(target)
    creep, torque = run(make_controller(name, overrides), request, 3.0)
    assert creep == pytest.approx(target, rel=2e-3)
    assert torque == pytest.approx(R * axle_force(target), rel=2e-3)


def test_below_the_set_point_the_full_request_passes():
    request = 0.5 * R * axle_force(0.03)
    for name in CONTROLLERS:
        creep, torque = run(make_controller(name), request, 0.5)
        assert torque == pytest.approx(request, rel=1e-12), name
        assert creep < 0.04


def test_pi_loop_poles_equal_python_control_sampled_loop():
    """Linearised at the hold point: the sampled plant g/(s + a) (a = R^2 F'/(J V),
    g = R T_req/(J V)) with a zero-order hold, closed by kp + ki dt/(z - 1), has the poles of
    the simulated one-sample map (state: creep, integrator)."""
    s0, request = 0.03, 1.3 * R * axle_force(0.03)
    law = make_controller("pi", {"set_point": s0})
    kp, ki = law.params.proportional_gain, law.params.integral_gain
    f0 = R * axle_force(s0) / request

    def step(x):
        creep, integral = x
        law.reset(1)
        law.state[1, 0] = integral
        law.samples(1, DT, np.array([creep]), request, request, 1e12)
        return np.array([wheel_sample(creep, request * (1 - law.cut[0]), substeps=50),
                         law.state[1, 0]])

    x0 = np.array([s0, f0])
    jac = np.column_stack([(step(x0 + e) - step(x0 - e)) / (2 * np.linalg.norm(e))
                           for e in (np.array([1e-6, 0.0]), np.array([0.0, 1e-6]))])
    simulated = np.sort_complex(np.linalg.eigvals(jac))
    h = 1e-7
    slope = (axle_force(s0 + h) - axle_force(s0 - h)) / (2 * h)
    plant = control.tf([request * R / (J * V)], [1.0, R * R * slope / (J * V)])
    pi = control.tf([kp, ki * DT - kp], [1.0, -1.0], DT)  # kp + ki dt/(z - 1)
    loop = control.sample_system(plant, DT, "zoh") * pi
    closed = control.feedback(loop, 1)
    expected = np.sort_complex(closed.poles())
    assert np.allclose(simulated, expected, atol=1e-6)
    assert np.all(np.abs(expected) < 1)


def test_readhesion_cuts_by_severity_then_reapplies_along_the_s_curve():
    law = make_controller("readhesion")
    p = law.params
    cut, start, elapsed = readhesion_law(1.25 * p.detection, 0.0, 0.0, 1e9, DT, p.detection,
                                         p.severity_gain, p.hold_time, p.reapply_time)
    assert cut == pytest.approx(p.severity_gain * 0.25) and elapsed == -p.hold_time
    # no slip: held for hold_time, then cut(t) = cut0 (1 - (3 x^2 - 2 x^3)), x = t/T
    times, cuts = [], []
    for k in range(int((p.hold_time + p.reapply_time) / DT) + 10):
        cut, start, elapsed = readhesion_law(0.0, cut, start, elapsed, DT, p.detection,
                                             p.severity_gain, p.hold_time, p.reapply_time)
        times.append((k + 1) * DT)
        cuts.append(cut)
    times, cuts = np.array(times), np.array(cuts)
    x = np.clip((times - p.hold_time) / p.reapply_time, 0, 1)
    assert np.allclose(cuts, 0.5 * (1 - x * x * (3 - 2 * x)), atol=1e-9)


def test_unknown_controllers_and_parameters_are_refused_with_the_choices():
    with pytest.raises(ValueError, match="unknown controller 'fuzzy'; valid controllers: "
                                         "'threshold', 'pi', 'readhesion'"):
        make_controller("fuzzy")
    with pytest.raises(ValueError, match="controller 'pi' has no parameter 'setpoint'; valid: "):
        make_controller("pi", {"setpoint": 0.03})
    with pytest.raises(ValueError, match=r"PIControllerParameters.set_point = 1.5 1 is outside"):
        make_controller("pi", {"set_point": 1.5})
    assert math.isfinite(make_controller("readhesion").params.reapply_time)
