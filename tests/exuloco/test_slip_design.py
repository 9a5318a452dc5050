"""The creep loop of each power circuit, linearised, and the PI designed on it (issue 18).

Physics checks: the plant of a torque source against the closed form of a wheel on its
adhesion slope; the series circuit's slow wheel pole against the stiffness of one series motor
on the current-regulated bus (from the circuit's steady states, another code path); the
paper's gains unstable through the excitation lag, the designed ones stable with their margins
over the speed range; the coupled run after dry to wet; named refusals.
"""

import math

import control
import numpy as np
import pytest

from drives.circuits import make_circuit
from drives.slip_gains import DESIGNED_GAINS, PAPER_GAINS, schedule_factor, split_gains
from drives.slip_loop import SlipLoopPoint, design_pi, max_crossover, slip_loop, slip_plant
from exuloco import LocomotiveParameters
from exuloco.simulation.slip_design import (
    DESIGN_POINT,
    check,
    design,
    loop_point,
    plant,
    worst_stable_margin,
)

P = LocomotiveParameters()
R, G, J = P.wheel_radius, P.gear_ratio, P.wheelset_spin_inertia


def test_torque_source_plant_is_the_wheel_on_its_slope():
    """DC drive (current loop at 126 rad/s): cut -> creep is -G T/(R k) at DC and the wheel's
    pole is -R^2 k/(J v), the closed form of J w' = G T (1 - cut) - R k s."""
    v, k, torque = 12.5, 4.0e5, 3000.0
    point = SlipLoopPoint(
        speed=v,
        request=torque,
        creeps=(0.005,),
        slopes=(k,),
        commands=(torque,),
        wheel_radius=R,
        gear_ratio=G,
        spin_inertia=J,
    )
    sys = slip_plant(make_circuit("dc", axles=1), point)
    assert float(sys.dcgain()) == pytest.approx(-G * torque / (R * k), rel=1e-5)
    wheel = -(R**2) * k / (J * v)
    poles = np.asarray(sys.poles()).real
    assert poles[np.argmin(abs(poles - wheel))] == pytest.approx(wheel, rel=0.02)


def test_the_plant_measures_the_controlled_axle():
    """Two axles on their own slopes: the plant of axle 2 is axle 2's closed form."""
    v, torque = 12.5, 3000.0
    slopes = (4.0e5, 1.0e6)
    point = SlipLoopPoint(
        speed=v,
        request=torque,
        creeps=(0.005, 0.002),
        slopes=slopes,
        commands=(torque, torque),
        wheel_radius=R,
        gear_ratio=G,
        spin_inertia=J,
        controlled_axle=1,
    )
    sys = slip_plant(make_circuit("dc", axles=2), point)
    assert float(sys.dcgain()) == pytest.approx(-G * torque / (R * slopes[1]), rel=1e-5)


def test_below_the_crossover_speed_the_loop_measures_slip_velocity():
    """At 2 m/s with v_x = 4 m/s the controller's creep is w / 4 m/s: the plant's gain is half
    that of a measurement against the train speed."""
    base = dict(
        speed=2.0,
        request=3000.0,
        creeps=(0.05,),
        slopes=(3e4,),
        commands=(3000.0,),
        wheel_radius=R,
        gear_ratio=G,
        spin_inertia=J,
    )
    c = make_circuit("dc", axles=1)
    train = float(slip_plant(c, SlipLoopPoint(**base, control_floor=1.0)).dcgain())
    floored = float(slip_plant(c, SlipLoopPoint(**base, control_floor=4.0)).dcgain())
    assert floored == pytest.approx(train * 2.0 / 4.0, rel=1e-9)


def test_series_circuit_wheel_pole_is_the_series_motor_stiffness():
    """At the adhesion peak (zero slope) a slipping axle of the dc-series circuit is damped only
    by its motor: below the excitation's bandwidth the bus current is held and the wheel's pole
    is -n G T/(J w), n the stiffness index of one motor among six on that bus
    (studies._circuit_stiffness, from the circuit's steady states)."""
    from studies._circuit_stiffness import series_stiffness

    pt = loop_point("dc-series", "polach-wet", 115 / 3.6, "peak")
    sys = plant("dc-series", pt)
    w_motor = pt.motor_speeds(pt.circuit_creeps)[0]
    n = series_stiffness(pt.commands[0], w_motor)
    expected = -n * G * pt.commands[0] / (J * w_motor / G)
    slowest = min(np.asarray(sys.poles()).real, key=abs)
    # the pole is well below the 1/0.3 s excitation and the contact's own slope is ~0
    assert abs(expected) < 1.0
    assert slowest == pytest.approx(expected, rel=0.03)  # measured 1.1 %


def test_the_papers_gains_through_the_excitation_lag_are_unstable():
    """Issue 18: the paper's PI (20, 200 /s) on dc-series where the controller holds the
    leading axle at its 4 % threshold on Polach's wet rail (with the rod at the bogie's mass
    centre; on the low traction link that axle runs at 1.7 % there and no loop is closed)
    hunts near 1 Hz; the designed PI is stable there with its 60 deg."""
    from exuloco.inputs.parameters import HIGH_ROD_SET, parameter_set

    pt = loop_point("dc-series", "polach-wet", 12.5, "stable", params=parameter_set(HIGH_ROD_SET))
    assert pt.creeps[0] == pytest.approx(0.04)
    sys = plant("dc-series", pt)
    paper = slip_loop(sys, *PAPER_GAINS, 1e-3)
    assert not paper.closed_loop_stable
    pole = paper.dominant_pole()
    assert pole.real > 0 and 0.7 < abs(pole.imag) / (2 * math.pi) < 1.6
    g = DESIGNED_GAINS["dc-series"]
    designed = slip_loop(sys, g.kp, g.ki, 1e-3)
    assert designed.closed_loop_stable and designed.phase_margin >= 60.0 - 1.0


def test_design_pi_on_a_first_order_plant_meets_its_target_exactly():
    """-P = 2/(s + 1): a PI (kp, ki) puts |L| = 1 at the stated crossover with the phase margin
    asked for (continuous loop, closed form)."""
    sys = -control.tf([2.0], [1.0, 1.0])
    g = design_pi(sys, crossover=4.0, phase_margin=60.0)
    loop = control.tf([g.kp, g.ki], [1.0, 0.0]) * (-sys)
    response = complex(np.asarray(loop(4.0j)).ravel()[0])
    assert abs(response) == pytest.approx(1.0, rel=1e-9)
    assert 180 + math.degrees(np.angle(response)) == pytest.approx(60.0, abs=1e-6)
    # a smaller target would need more lag than MAX_PI_LAG (the zero above the crossover):
    # the zero stays at the crossover and the margin ends above the target
    g = design_pi(sys, crossover=4.0, phase_margin=50.0)
    assert g.ki / g.kp == pytest.approx(4.0, rel=1e-9)
    loop = control.tf([g.kp, g.ki], [1.0, 0.0]) * (-sys)
    response = complex(np.asarray(loop(4.0j)).ravel()[0])
    assert abs(response) == pytest.approx(1.0, rel=1e-9)
    assert 180 + math.degrees(np.angle(response)) == pytest.approx(180 - 45 - 75.96, abs=0.01)


def test_designed_gains_are_those_of_the_design():
    """The table in drives.slip_gains re-derived from each circuit's plant (to 1 %)."""
    for drive, table in DESIGNED_GAINS.items():
        g = design(drive, table.crossover, table.phase_margin)
        assert g.kp == pytest.approx(table.kp, rel=0.01), drive
        assert g.ki == pytest.approx(table.ki, rel=0.01), drive
        pt = loop_point(drive, *DESIGN_POINT)
        assert table.design_request == pytest.approx(pt.request, rel=1e-4)


@pytest.mark.parametrize("drive", ["dc", "ac", "dc-series", "ac-bogie"])
def test_designed_loops_keep_45_degrees_over_the_range(drive):
    """Scheduled as the chain schedules them, each circuit's designed PI keeps at least
    45 deg wherever the wheel is on the rising side or at the peak, 0-115 km/h, dry and wet."""
    g = DESIGNED_GAINS[drive]
    rows = check(
        drive,
        g.kp,
        g.ki,
        speeds=(0.0, 20 / 3.6, 12.5, 80 / 3.6, 115 / 3.6),
        conditions=("dry", "polach-wet", "wet"),
        sides=("stable", "peak"),
        schedule=g,
    )
    assert worst_stable_margin(rows) >= 45.0
    # the gain schedule keeps the crossover of the peak points near the stated one from
    # 45 km/h up; below, the schedule's floor (a fast actuator keeps half its gains at
    # standstill) and an induction motor's own stiffness raise it, the margin kept above
    # (not for ac-bogie: one frequency ties the controlled axle to its bogie's loaded axles,
    # whose slopes set the loop's gain: 5 rad/s at the design point, 41 rad/s at dry 45 km/h)
    peaks = [r.crossover for r in rows if r.side == "peak" and r.speed >= 12.5]
    if drive != "ac-bogie":
        assert max(peaks) < 3.0 * g.crossover


def test_schedule_is_one_at_the_design_point_and_follows_the_plant_gain():
    g = DESIGNED_GAINS["dc"]
    assert schedule_factor(g, g.design_request, g.design_speed, 4.0) == pytest.approx(1.0)
    # half the request at the same speed: twice the gain; below v_x the speed no longer counts
    assert schedule_factor(g, g.design_request / 2, g.design_speed, 4.0) == pytest.approx(2.0)
    assert schedule_factor(g, 1000.0, 1.0, 4.0) == schedule_factor(g, 1000.0, 3.0, 4.0)


def test_refused_targets_name_the_field():
    pt = loop_point("dc-series", *DESIGN_POINT)
    sys = plant("dc-series", pt)
    top = max_crossover(sys, 60.0)
    assert 1.5 < top < 20.0
    with pytest.raises(ValueError, match=r"crossover = 40 rad/s is beyond .*largest crossover"):
        design_pi(sys, 40.0, 60.0)
    with pytest.raises(ValueError, match="phase_margin = -10"):
        design_pi(sys, 1.0, -10.0)
    with pytest.raises(ValueError, match="crossover = 0"):
        design("dc", 0.0)
    with pytest.raises(ValueError, match="gains = 'fast'.*'designed', 'paper'"):
        split_gains({"gains": "fast"})


def test_unknown_gain_set_is_refused_before_the_run():
    from exuloco import simulate

    with pytest.raises(ValueError, match="gains = 'fast'"):
        simulate("dry-wet-dry-polach", drive="dc", controller_params={"gains": "fast"})


def test_dc_series_traction_settles_after_dry_to_wet():
    """Issue 18: with its designed controller the dc-series circuit's traction is within 2 %
    of its final value (the wet phase's last 5 s) in under 2.5 s after dry to wet; with the
    paper's gains it takes longer."""
    from exuloco import simulate
    from exuloco.inputs.parameters import HIGH_ROD_SET, parameter_set
    from studies.wear.analysis import settling_time

    # the rod at the bogie's mass centre: the leading axles slip in the wet, the loop acts
    # (on the default's low traction link no axle reaches the threshold there)
    high_rod = parameter_set(HIGH_ROD_SET)
    designed = simulate("dry-wet-dry-polach", drive="dc-series", params=high_rod)
    assert settling_time(designed, 10.0, 20.0) < 2.5
    paper = simulate(
        "dry-wet-dry-polach",
        drive="dc-series",
        params=high_rod,
        controller_params={"gains": "paper"},
    )
    assert settling_time(paper, 10.0, 20.0) > settling_time(designed, 10.0, 20.0)
