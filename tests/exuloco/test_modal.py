"""Modal analysis: state space against the quadratic eigenproblem, the hand-built matrices at
rest, creep damping against the Polach slope, the completed normal-force terms, labels."""

import numpy as np
import pytest
from scipy.linalg import eig
from test_model_linear import COUPLER_K, hand_matrices

from contact import condition, hertz_patch, polach_force
from exuloco import LocomotiveParameters
from exuloco.locomotive.modal import (
    FD_COLUMNS,
    INPUT_NAMES,
    PAPER_TABLE2,
    _group,
    _mode_label,
    damped_modes,
    first_order_matrices,
    label_shares,
    linearize,
    linearize_running,
    match_table2,
    modes,
    running_model,
    slip_matrix,
    state_space,
)
from exuloco.locomotive.model import BOGIE, DOF_LABELS, WHEEL_SPIN, WHEEL_Z, build_locomotive
from exuloco.locomotive.statics import _Residual

P = LocomotiveParameters()
R = P.wheel_radius
SPEED = 12.5


@pytest.fixture(scope="module")
def notch8():
    model = running_model(P, SPEED, 8, "dry")
    return model, linearize_running(model)


@pytest.fixture(scope="module")
def light():
    """Light traction (about 1 kN per axle): creep ~1e-5, the Polach law is linear there."""
    model = build_locomotive(P, "dry", 500.0, SPEED, load_force=0.0)
    return model, linearize_running(model)


def _nearest_match(a, b):
    """Largest distance from each eigenvalue of a to the nearest of b, relative to |lambda|.

    The train's double zero (translation, a Jordan block) splits by ~sqrt(eps) in any
    eigensolver, so distances below 1e-5 1/s count as zero.
    """
    dist = np.array([np.min(np.abs(b - x)) for x in a])
    return float(np.max(np.where(dist < 1e-5, 0.0, dist / np.maximum(np.abs(a), 1.0))))


def test_state_space_eigenvalues_are_the_quadratic_eigenvalues(notch8):
    model, lin = notch8
    sys = state_space(model, lin)
    M, D, K = lin["M"], lin["D"], lin["K"]
    n = len(M)
    # det(lambda^2 M + lambda D + K) = 0 as a generalized eigenproblem of the companion pencil
    A_pen = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -D]])
    B_pen = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    lam_pencil = eig(A_pen, B_pen, right=False)
    lam_ss = np.linalg.eigvals(sys.A)
    assert _nearest_match(lam_ss, lam_pencil) < 1e-8
    assert _nearest_match(lam_pencil, lam_ss) < 1e-8
    # every damped mode satisfies the second-order equation with its own eigenvalue
    for m in damped_modes(lin):
        lam, phi = m["eigenvalue"], m["vector"]
        if m["kind"] == "rigid":
            continue
        r = (lam**2 * M + lam * D + K) @ phi
        # normwise backward error of the quadratic eigenpair
        scale = (
            abs(lam) ** 2 * np.linalg.norm(M, 2)
            + abs(lam) * np.linalg.norm(D, 2)
            + np.linalg.norm(K, 2)
        ) * np.linalg.norm(phi)
        assert np.linalg.norm(r) / scale < 1e-12, m["label"]


def test_state_space_names_and_torque_input_match_exudyn(notch8):
    model, lin = notch8
    sys = state_space(model, lin)
    assert sys.state_labels[:3] == ["q_body_x", "q_body_z", "q_body_pitch"]
    assert sys.state_labels[22 + 15] == "v_wheelset1_rotation"
    assert tuple(sys.input_labels) == INPUT_NAMES
    # the input matrix is what Exudyn's right-hand side does with one more N m on axle 2
    res = _Residual(model)
    q0, v0 = model.initial["q"], model.initial["v"]
    torque = model.initial["torque"].copy()
    f0 = res(q0, v0)
    torque[1] += 1.0
    model.apply_torque(torque)
    f1 = res(q0, v0)
    model.apply_torque(model.initial["torque"])
    np.testing.assert_allclose(f1 - f0, lin["B"][:, 1], atol=1e-9)
    # and the first-order B is M^-1 of it in the velocity rows
    _, B = first_order_matrices(lin)
    np.testing.assert_allclose(lin["M"] @ B[22:, 1], lin["B"][:, 1], atol=1e-9)


def test_at_rest_damped_modes_equal_the_hand_built_ones():
    model = build_locomotive(P, "dry", 0.0, 0.0, load_force=0.0, coupler_stiffness=COUPLER_K)
    lin = linearize(model)
    M, K, D = hand_matrices(P, COUPLER_K, model.coupler_damping, model.min_speed)
    lam_hand = np.linalg.eigvals(first_order_matrices({"M": M, "K": K, "D": D})[0])
    lam_exu = np.array([m["eigenvalue"] for m in damped_modes(lin)])
    lam_exu = np.concatenate([lam_exu, np.conj(lam_exu[np.abs(lam_exu.imag) > 0])])
    assert len(lam_exu) == len(lam_hand) == 44
    assert _nearest_match(lam_hand, lam_exu) < 1e-7
    assert _nearest_match(lam_exu, lam_hand) < 1e-7
    # at rest the finite-difference completion adds nothing (zero creep: no N or V dependence)
    full = linearize_running(model)
    for name in "KD":
        scale = np.max(np.abs(lin[name]), axis=0) + 1e-300
        assert np.max(np.abs(full[name] - lin[name]) / scale) < 1e-6, name


def _small_creep_damping(Q, cond, V):
    """Axle creep damping [N s/m] from Kalker/Polach: 2 wheels x ((kA+kS)/2) G a b c11 / V."""
    C = float(
        hertz_patch(Q, R, P.rail_crown_radius, P.youngs_modulus, P.poisson_ratio).creep_stiffness
    )
    return 2 * (cond.kA + cond.kS) / 2 * C / V


def test_creep_damping_is_the_analytic_creep_slope(light):
    model, lin = light
    op = lin["operating_point"]
    assert np.max(np.abs(op["creep"])) < 1e-4
    cond = condition("dry")
    for i in range(6):
        c = _small_creep_damping(op["normal_force"][i] / 2, cond, op["speed"])
        j = WHEEL_SPIN.start + i
        assert lin["D"][j, j] == pytest.approx(c * R**2, rel=2e-3)


def test_creep_modes_decay_at_the_analytic_rate(light):
    """Spin vectors summing to zero on a bogie leave the bogie at rest: lambda = -c R^2 / J."""
    model, lin = light
    op = lin["operating_point"]
    cond = condition("dry")
    creep_modes = [
        m for m in damped_modes(lin) if m["kind"] == "overdamped" and "spin/creep" in m["label"]
    ]
    assert len(creep_modes) == 6
    rates = np.sort([-m["eigenvalue"].real for m in creep_modes])
    expected = [
        _small_creep_damping(op["normal_force"][i] / 2, cond, op["speed"])
        * R**2
        / P.wheelset_spin_inertia
        for i in range(6)
    ]
    # four of the six are relative spin modes at (nearly) the single-axle rate; the other two
    # carry the bogie along and decay slower
    close = [r for r in rates if abs(r / np.mean(expected) - 1) < 5e-3]
    assert len(close) == 4, (rates, np.mean(expected))


def test_creep_damping_at_notch8_is_the_local_polach_slope(notch8):
    model, lin = notch8
    op = lin["operating_point"]
    V = op["speed"]
    for i in range(6):
        Q, s = op["normal_force"][i] / 2, op["creep"][i]
        patch = hertz_patch(Q, R, P.rail_crown_radius, P.youngs_modulus, P.poisson_ratio)
        h = 1e-7
        slope = (
            polach_force(Q, s + h, V, "dry", patch) - polach_force(Q, s - h, V, "dry", patch)
        ) / (2 * h)
        j = WHEEL_SPIN.start + i
        assert lin["D"][j, j] == pytest.approx(2 * slope / V * R**2, rel=1e-4)
    # saturated: the leading axles of the unloaded bogie ends are below the linear slope
    # (0.61 of it at the envelope's 18.8 kN m per axle with the low traction link; 0.37 with
    # the rod at the bogie's mass centre)
    c1 = lin["D"][WHEEL_SPIN.start, WHEEL_SPIN.start] / R**2
    assert c1 < 0.7 * _small_creep_damping(op["normal_force"][0] / 2, condition("dry"), V)


def test_normal_force_coupling_is_completed(notch8):
    """K[bogie1 x, wheelset1 z] = k_contact dF/dN: the traction a wheelset loses when it lifts."""
    model, lin = notch8
    op = lin["operating_point"]
    Q, s, V = op["normal_force"][0] / 2, op["creep"][0], op["speed"]
    h = 1.0

    def axle_force(q):
        patch = hertz_patch(q, R, P.rail_crown_radius, P.youngs_modulus, P.poisson_ratio)
        return 2 * float(polach_force(q, s, V, "dry", patch))

    dF_dN = (axle_force(Q + h / 2) - axle_force(Q - h / 2)) / (2 * h)  # N = 2 Q
    assert lin["K"][3, WHEEL_Z.start] == pytest.approx(P.contact_stiffness * dF_dN, rel=1e-4)
    assert lin["K_exudyn"][3, WHEEL_Z.start] == 0.0  # what ComputeLinearizedSystem misses
    # elsewhere Exudyn's own Jacobians (with the creep connectors) agree with the differences
    assert lin["check"]["D"] < 1e-4 and lin["check"]["K"] < 1e-6
    assert FD_COLUMNS["D"][0] == 0 and set(FD_COLUMNS["K"]) == set(range(9, 15))


def test_running_labels_and_rigid_modes(notch8):
    _, lin = notch8
    found = damped_modes(lin)
    labels = [m["label"] for m in found]
    rigid = [m for m in found if m["kind"] == "rigid"]
    assert len(rigid) == 8 and all(m["frequency"] < 1e-3 for m in rigid)
    assert sorted(m["label"] for m in rigid) == sorted(
        [f"rigid: wheelset {i} spin angle" for i in range(1, 7)] + ["rigid: train translation"] * 2
    )
    for name in (
        "car body vertical",
        "car body pitch",
        "bogie 1 pitch",
        "bogie 2 pitch",
        "car body longitudinal",
        "bogies vertical in phase",
        "bogies vertical in antiphase",
    ):
        assert labels.count(name) == 1, name
    # the bogies' longitudinal modes on their rods: with the low traction link the two are
    # near one frequency (1.82 Hz) and mix, in phase and in antiphase (with the rod at the
    # mass centre, 1.73 Hz, they were one bogie each)
    horizontal = sorted(label for label in labels if "horizontal" in label)
    assert horizontal in (
        ["bogie 1 horizontal", "bogie 2 horizontal"],
        ["bogies horizontal in antiphase", "bogies horizontal in phase"],
    )
    assert labels.count("wheelsets vertical") == 6
    # six spin/creep modes: the unloaded leading axles' own, the four others (near one load
    # with the low traction link) mixed
    spin = [label for label in labels if "spin/creep" in label]
    assert len(spin) == 6 and {"wheelset 1 spin/creep", "wheelset 4 spin/creep"} <= set(spin)
    assert all(m["kind"] != "unstable" for m in found)
    assert all(0 < m["damping_ratio"] < 1 for m in found if m["kind"] == "oscillatory")


def test_label_phase_and_localisation():
    share = np.zeros(len(DOF_LABELS))
    phi = np.zeros(len(DOF_LABELS), complex)
    share[[5, 8]], phi[[5, 8]] = 0.5, [1.0, -1.0 + 0.1j]
    assert _mode_label(phi, share) == "bogies pitch in antiphase"
    phi[8] = 1.0 - 0.1j
    assert _mode_label(phi, share) == "bogies pitch in phase"
    share[8] = 0.05
    assert _mode_label(phi, share) == "bogie 1 pitch"


def _group_shares(share):
    out = {}
    for name, v in zip(DOF_LABELS, share):
        out[_group(name)] = out.get(_group(name), 0.0) + v
    return out


def test_labels_count_rolling_spin_with_the_bogie(notch8):
    """The label rule (``label_shares``): kinetic energy in slip coordinates, so the spin of a
    wheel rolling with its bogie is the bogie's and "spin/creep" is only the slip."""
    model, lin = notch8
    M, S = lin["M"], lin["slip"]
    np.testing.assert_array_equal(S, slip_matrix(model))
    e = model.layout.wheel_centre_below_bogie
    b = BOGIE[0].start
    # pure rolling of bogie 1 (x with a little pitch, every wheel turning with its wheel
    # centre, the shape of the running 1.7 Hz mode): in Exudyn's coordinates the label flips
    # between bogie x and wheel spin when the pitch part goes from 0.2 to 0.3 ...
    labels = {}
    for pitch in (0.2, 0.3):
        phi = np.zeros(len(M))
        phi[b], phi[b + 2] = 1.0, pitch
        phi[WHEEL_SPIN.start : WHEEL_SPIN.start + 3] = -(1.0 + e * pitch) / R
        coord = np.abs(np.real(phi * (M @ phi))) / np.real(phi @ M @ phi)
        share = label_shares(phi, M, S)
        labels[pitch] = (_mode_label(phi, coord), _mode_label(phi, share))
        # ... in slip coordinates the slip is zero and the motion is the bogie's
        assert np.max(share[WHEEL_SPIN]) < 1e-12 and share[b] > 0.75
    assert labels == {
        0.2: ("bogie 1 horizontal", "bogie 1 horizontal"),
        0.3: ("wheelsets spin/creep", "bogie 1 horizontal"),
    }
    # the energy itself is unchanged by the change of coordinates (before the normalisation)
    Q = np.eye(len(M))
    Q[WHEEL_SPIN] = S
    Qi = np.linalg.inv(Q)
    assert (Q @ phi) @ (Qi.T @ M @ Qi) @ (Q @ phi) == pytest.approx(phi @ M @ phi, rel=1e-12)
    # pure creep (wheels turning, bogie still): all slip, the same as Exudyn's coordinates
    creep = np.zeros(len(M))
    creep[WHEEL_SPIN.start + 1] = 1.0
    np.testing.assert_allclose(label_shares(creep, M, S), label_shares(creep, M, None), atol=1e-14)
    assert _mode_label(creep, label_shares(creep, M, S)) == "wheelset 2 spin/creep"
    # wheels that do not turn (every non-rigid mode at rest): the shares of Exudyn's coordinates
    still = np.zeros(len(M))
    still[[0, 3, 5, 6]] = [1.0, 0.4, 0.1, -0.3]
    np.testing.assert_allclose(label_shares(still, M, S), label_shares(still, M, None), atol=1e-14)
    # the running bogie horizontal modes: spin takes a third of the energy in Exudyn's
    # coordinates (a near tie with the rod at the mass centre), no tie in slip coordinates
    # (bogie x against under 1 % slip)
    # (the two bogies' modes, near one frequency with the low traction link: in phase and in
    # antiphase, each bogie's x coordinates sharing the energy)
    horizontal = [m for m in damped_modes(lin) if "horizontal" in m["label"]]
    assert len(horizontal) == 2
    for m in horizontal:
        assert m["frequency"] == pytest.approx(1.77, rel=0.05)
        coord = _group_shares(m["energy_shares"])
        assert coord["wheelsets spin/creep"] > 0.25  # spin shares much of it here
        slip = label_shares(m["vector"], M, S)
        assert slip[BOGIE[0].start] + slip[BOGIE[1].start] > 0.7
        assert np.sum(slip[WHEEL_SPIN]) < 0.01


def test_at_rest_labels_and_table2_pairs():
    model = build_locomotive(P, "dry", 0.0, 0.0, load_force=0.0)
    found = modes(model)
    rows = match_table2(found)
    assert [r["label"] for r in rows] == [name for name, _ in PAPER_TABLE2]
    by = {r["label"]: r for r in rows}
    # a symmetric locomotive: in-phase / antiphase pairs, assigned by frequency
    assert {by["bogie 1 horizontal"]["mode_label"], by["bogie 2 horizontal"]["mode_label"]} == {
        "bogies horizontal in phase",
        "bogies horizontal in antiphase",
    }
    assert by["bogie 1 horizontal"]["model_hz"] <= by["bogie 2 horizontal"]["model_hz"]
    assert len({r["mode_index"] for r in rows}) == len(rows)
    assert by["wheelsets vertical"]["model_hz"] == pytest.approx(137.53, rel=1e-4)


def test_linearize_running_rejects_a_torque_controller():
    model = build_locomotive(P, "dry", lambda t, state: np.zeros(6), SPEED)
    with pytest.raises(ValueError, match="torque is a callable"):
        linearize_running(model)
