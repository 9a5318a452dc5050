"""The GT46Ace parameter set: provenance, derived quantities, validation, picklability."""
import math
import pickle

import pytest

from exuloco import LocomotiveParameters, parameter_set


def test_every_parameter_has_a_unit_and_a_source():
    rows = LocomotiveParameters().describe()
    assert len(rows) > 30
    for row in rows:
        assert row["unit"], row
        assert row["source"].startswith(("paper", "assumed:", "public data", "standard")), row


def test_mass_budget_and_static_loads():
    p = LocomotiveParameters()
    assert p.body_mass == pytest.approx(134e3 - 2 * 12121 - 6 * 3221)
    assert p.body_mass + 2 * p.bogie_mass + 6 * p.wheelset_mass == pytest.approx(p.total_mass)
    assert 6 * p.static_axle_load == pytest.approx(p.total_mass * p.gravity)
    assert p.static_wheel_load == pytest.approx(109.5e3, rel=1e-3)


def test_wheelset_mass_reproduces_table2_wheelset_mode():
    p = LocomotiveParameters()
    k = p.contact_stiffness + p.bogie_wheelset_stiffness
    assert math.sqrt(k / p.wheelset_mass) / (2 * math.pi) == pytest.approx(137.53, rel=1e-3)


def test_heights_follow_table1():
    p = LocomotiveParameters()
    assert p.bogie_cg_height - p.wheel_centre_height == pytest.approx(1.0015)
    assert p.body_cg_height == pytest.approx(1.016 + 0.127 + 0.733 + 0.3605 + 1.93 / 2)
    assert p.axle_positions[0] == pytest.approx(13.7 / 2 + 1.3)
    assert p.axle_positions[5] == pytest.approx(-(13.7 / 2 + 1.3))


def test_replace_validates_and_names_the_field():
    p = LocomotiveParameters()
    assert p.replace(wheel_radius=0.5).wheel_radius == 0.5
    with pytest.raises(ValueError, match=r"wheel_radius = -0.5 m is outside the allowed range \(0, 1.0\]"):
        p.replace(wheel_radius=-0.5)
    with pytest.raises(ValueError, match="poisson_ratio"):
        p.replace(poisson_ratio=float("nan"))
    with pytest.raises(ValueError, match="total_mass"):
        p.replace(total_mass=40e3)
    with pytest.raises(TypeError, match="did you mean wheel_radius"):
        p.replace(wheel_radus=0.5)
    assert p.wheel_radius == 0.508  # the original is never changed


def test_picklable_and_equal_after_round_trip():
    p = LocomotiveParameters().replace(load_force=3e5)
    assert pickle.loads(pickle.dumps(p)) == p


def test_named_sets():
    assert parameter_set("gt46ace") == LocomotiveParameters()
    with pytest.raises(KeyError, match="known sets: gt46ace"):
        parameter_set("gt46")
