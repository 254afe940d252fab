"""The equilibrium sets (21)-(22), the distance (8) to them and the linearisation (29), through the
bindings, checked against independent NumPy computations (reference_model.py, brute force)."""

import numpy as np
import pytest
from reference_model import E3, hat, plant
from scipy.linalg import expm

import vcpflight as vf

P = vf.VehicleParams()
ALPHA = 3.0
GAMMA = 1.0 + ALPHA
UP, INV = vf.analysis.EquilibriumSet.upright, vf.analysis.EquilibriumSet.inverted


def rz(psi):
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def set_point_np(sign, psi, phi0):
    """y(psi) of (21)-(22) written out in NumPy: (phi0 - s gamma l e3, Rz(psi) diag(1, s, s), 0, 0)."""
    return phi0 - sign * GAMMA * P.l * E3, rz(psi) @ np.diag([1.0, sign, sign])


def d_np(x, r_y, R_y):
    """Eq. (8) with (7), to a point with v = omega = 0."""
    return np.sqrt(
        np.sum((x.r - r_y) ** 2)
        + np.sum(x.v**2)
        + np.sum(x.omega**2)
        + np.linalg.norm(np.eye(3) - x.R.T @ R_y) ** 2
    )


def test_eq8_distance_matches_numpy_brute_force(rng):
    from conftest import random_state

    psis = np.linspace(-np.pi, np.pi, 20001)
    for i in range(10):
        x = random_state(rng)
        phi0 = rng.uniform(-0.5, 0.5, 3) if i % 2 else np.zeros(3)
        for set_, sign in [(UP, 1.0), (INV, -1.0)]:
            d = vf.analysis.equilibrium_set_distance(P, ALPHA, set_, x, phi0=phi0)
            brute = min(d_np(x, *set_point_np(sign, psi, phi0)) for psi in psis)
            assert d.distance <= brute * (1 + 1e-15)
            assert brute**2 - d.distance**2 <= 2 * (np.pi / 20000) ** 2 + 1e-14
            r_y, R_y = set_point_np(sign, d.psi, phi0)
            np.testing.assert_allclose(d.nearest.R, R_y, atol=1e-15)
            np.testing.assert_allclose(d.nearest.r, r_y, atol=1e-15)
            assert abs(d_np(x, r_y, R_y) - d.distance) < 1e-14


def test_eq21_eq22_points_are_in_the_sets_and_the_flip_exchanges_them():
    tf = vf.VcpTransform(P, ALPHA)
    for psi in [0.0, 1.3, -3.0]:
        up = vf.analysis.equilibrium_point(P, ALPHA, UP, psi=psi)
        inv = vf.analysis.equilibrium_point(P, ALPHA, INV, psi=psi)
        for y, s in [(up, 1.0), (inv, -1.0)]:
            np.testing.assert_allclose(tf.eta(y), 0.0, atol=1e-17)
            assert y.R[2, 2] == s
        assert vf.analysis.equilibrium_set_distance(P, ALPHA, UP, up).distance < 1e-15
        assert vf.analysis.equilibrium_set_distance(P, ALPHA, INV, inv).distance < 1e-15
        expected = np.sqrt((2 * GAMMA * P.l) ** 2 + 8.0)
        assert vf.analysis.equilibrium_set_distance(P, ALPHA, INV, up).distance == pytest.approx(
            expected, rel=1e-14
        )
        assert vf.analysis.equilibrium_set_distance(P, ALPHA, UP, inv).distance == pytest.approx(
            expected, rel=1e-14
        )


def closed_loop_jacobian_np(controller, x_e, h=1e-5):
    """Central differences of reference_model.plant under controller.pfl in (dr, delta_theta, dv, d omega)."""
    ref = vf.Reference(phi=vf.VcpTransform(P, ALPHA).eta(x_e)[:3])

    def G(z):
        R = x_e.R @ expm(hat(z[3:6]))
        x = vf.State(r=x_e.r + z[:3], R=vf.project_to_so3(R), v=x_e.v + z[6:9], omega=x_e.omega + z[9:])
        r_dot, R_dot, v_dot, w_dot = plant(P, x.r, x.R, x.v, x.omega, controller.pfl(x, ref))
        return np.concatenate([r_dot, vf.vee(x.R.T @ R_dot), v_dot, w_dot])

    A = np.empty((12, 12))
    for j in range(12):
        e = np.zeros(12)
        e[j] = h
        A[:, j] = (G(e) - G(-e)) / (2 * h)
    return A


@pytest.mark.parametrize("k_c", [0.0, 3.0])
def test_eq29_numerical_linearisation_against_numpy_and_the_roots(k_c):
    c = vf.VcpController(P, vf.Gains.paper(k_c))
    damping, stiffness = P.b_w * ALPHA / (P.m * GAMMA), P.g / (P.l * GAMMA)
    yaw = c.gains.k_w / P.I_zz
    for set_, s in [(INV, -1.0), (UP, 1.0)]:
        x_e = vf.analysis.equilibrium_point(P, ALPHA, set_, psi=0.6)
        A_np = closed_loop_jacobian_np(c, x_e)
        lin = vf.analysis.closed_loop_linearisation(
            c, x_e, coordinates=vf.analysis.TangentCoordinates.original
        )
        assert np.linalg.norm(lin.A - A_np) / np.linalg.norm(A_np) < 1e-7
        A, ev = lin  # C++ order: A, eigenvalues
        assert A.shape == (12, 12) and ev.dtype == np.complex128 and ev.shape == (12,)
        # the roots of lambda^2 + (b_w alpha / (m gamma)) lambda + s g / (l gamma), twice, 0, -k_w / I_zz
        roots = np.roots([1.0, damping, s * stiffness])
        expected = np.concatenate([np.linalg.eigvals(c.A_cl), roots, roots, [0.0, -yaw]])
        for lam in expected:
            assert np.min(np.abs(ev - lam)) < 1e-7
        eq29 = vf.analysis.linearisation_eq29(P, ALPHA, c.gains.k_w, set_, P.b_w)
        vcp = vf.analysis.closed_loop_linearisation(c, x_e)
        np.testing.assert_allclose(vcp.A[6:, 6:], eq29.A, atol=1e-10 * np.linalg.norm(vcp.A))
        n_pos = int(np.sum(ev.real > 1e-6))
        assert n_pos == (2 if set_ == INV else 0)
        # the printed (29), damping b_w alpha / gamma: its roots are not the closed loop's
        printed = np.roots([1.0, P.b_w * ALPHA / GAMMA, s * stiffness])
        assert max(np.min(np.abs(ev - lam)) for lam in printed) > 0.5


def test_adaptive_frozen_estimate_analytic_matches_finite_differences():
    c = vf.VcpController(P, vf.Gains.paper(3.0))
    x_e = vf.analysis.equilibrium_point(P, ALPHA, INV, psi=-1.0, phi0=[0.1, 0.0, 0.3])
    for b_hat in c.gains.I_b:
        fd = vf.analysis.closed_loop_linearisation(c, x_e, b_hat=b_hat)
        an = vf.analysis.closed_loop_linearisation_analytic(c, x_e, b_hat=b_hat)
        assert np.linalg.norm(fd.A - an.A) / np.linalg.norm(an.A) < 1e-10


@pytest.mark.parametrize(
    "call, exc, pattern",
    [
        (
            lambda c: vf.analysis.equilibrium_point(P, -1.0, UP),
            ValueError,
            r"alpha must be finite and > 0, got -1",
        ),
        (
            lambda c: vf.analysis.equilibrium_point(P, ALPHA, UP, psi=np.nan),
            ValueError,
            r"psi must be finite, got nan",
        ),
        (
            lambda c: vf.analysis.equilibrium_point(P, ALPHA, UP, phi0=[0, 0]),
            ValueError,
            r"phi0 must be a real array of shape \(3,\)",
        ),
        (
            lambda c: vf.analysis.equilibrium_point(P, ALPHA, "up"),
            TypeError,
            r"incompatible function arguments",
        ),
        (
            lambda c: vf.analysis.equilibrium_set_distance(P, ALPHA, INV, vf.State(), phi0=[np.inf, 0, 0]),
            ValueError,
            r"phi0 must be finite",
        ),
        (
            lambda c: vf.analysis.closed_loop_linearisation(c, vf.State(R=vf.axis_angle([1, 0, 0], 0.2))),
            ValueError,
            r"x_e must be a point of M_up \(21\) or M_inv \(22\).*got distance 0.28\d* to M_up",
        ),
        (
            lambda c: vf.analysis.closed_loop_linearisation(c, vf.State(omega=[0, 0, 1])),
            ValueError,
            r"x_e must be a point of M_up.*got distance 1 to M_up",
        ),
        (
            lambda c: vf.analysis.closed_loop_linearisation(c, vf.State(), b_hat=-1e-4),
            ValueError,
            r"b_hat must be finite and > 0",
        ),
        (
            lambda c: vf.analysis.closed_loop_linearisation(c, vf.State(), b_w=0.0),
            ValueError,
            r"b_w must be finite and > 0, got 0",
        ),
        (
            lambda c: vf.analysis.closed_loop_linearisation(c, vf.State(), step=-1.0),
            ValueError,
            r"step must be finite and > 0",
        ),
        (
            lambda c: vf.analysis.closed_loop_linearisation(c, vf.State(), 1e-4),
            TypeError,
            r"incompatible function arguments",
        ),
        (
            lambda c: vf.analysis.closed_loop_linearisation_analytic(c, vf.State(), coordinates="tangent"),
            TypeError,
            r"incompatible function arguments",
        ),
        (
            lambda c: vf.analysis.linearisation_eq29(P, ALPHA, -1.0, INV, 2e-4),
            ValueError,
            r"k_w must be finite and >= 0, got -1",
        ),
        (
            lambda c: vf.analysis.linearisation_eq29(P, ALPHA, 0.0, INV, -2e-4),
            ValueError,
            r"b_w must be finite and > 0",
        ),
    ],
)
def test_bad_input_gets_a_clear_error(paper_controller, call, exc, pattern):
    with pytest.raises(exc, match=pattern):
        call(paper_controller)


def test_state_at_the_origin_is_a_point_of_m_up_for_its_own_set_point(paper_controller):
    # phi0 = eta1(x_e): the identity attitude at rest is an equilibrium of the tracking law with that set point
    lin = vf.analysis.closed_loop_linearisation(paper_controller, vf.State())
    assert np.all(lin.eigenvalues.real < 1e-6)
    assert "Linearisation(A=<12x12>" in repr(lin)
    assert "SetDistance(distance=0" in repr(
        vf.analysis.equilibrium_set_distance(P, ALPHA, UP, vf.State(r=[0, 0, -GAMMA * P.l]))
    )
