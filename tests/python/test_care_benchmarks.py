"""vcpflight.solve_care as a general CARE solver, on problems of the benchmark collection CAREX
(P. Benner, A. J. Laub, V. Mehrmann, "A collection of benchmark examples for the numerical solution
of algebraic Riccati equations I: continuous-time case", TU Chemnitz-Zwickau SPC 95_23, 1995;
examples numbered as there, with the default parameters): exact solutions where the collection
gives them, otherwise SciPy's solve_continuous_are, and residuals against SciPy's.

CARE: A^T X + X A - X G X + Q = 0, G = B R^-1 B^T.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import vcpflight as vf


def residual(A, B, Q, R, X) -> float:
    """Relative backward residual, the solver's definition, computed here."""
    G = B @ np.linalg.solve(R, B.T)
    XGX = X @ G @ X
    res = A.T @ X + X @ A - XGX + Q
    return np.linalg.norm(res) / (np.linalg.norm(Q) + 2 * np.linalg.norm(A.T @ X) + np.linalg.norm(XGX))


def solve_both(A, B, Q, R):
    ours = vf.solve_care(A, B, Q, R)
    theirs = sla.solve_continuous_are(A, B, Q, R)
    return ours, theirs


def check_stabilising(A, B, res) -> None:
    assert np.max(np.linalg.eigvals(A - B @ res.K).real) < 0


def test_carex_1_2_laub_exact_solution():
    # Example 1.2: X = (1 + sqrt 2) Q
    A = np.array([[4.0, 3.0], [-4.5, -3.5]])
    B = np.array([[1.0], [-1.0]])
    Q = np.array([[9.0, 6.0], [6.0, 4.0]])
    res = vf.solve_care(A, B, Q, np.eye(1))
    np.testing.assert_allclose(res.P, (1 + np.sqrt(2)) * Q, rtol=1e-13)


def test_carex_2_1_nearly_unstabilisable_exact_solution():
    # Example 2.1, d = 1e-6: the unstable mode 1 is reached through B = (d, 0) only; X11 ~ 2 / d^2
    d = 1e-6
    A = np.array([[1.0, 0.0], [0.0, -2.0]])
    B = np.array([[d], [0.0]])
    Q = np.ones((2, 2))
    s = np.sqrt(1 + d * d)
    X = np.array([[(1 + s) / d**2, 1 / (2 + s)], [1 / (2 + s), (1 - d**2 / (2 + s) ** 2) / 4]])
    ours, theirs = solve_both(A, B, Q, np.eye(1))
    np.testing.assert_allclose(ours.P, X, rtol=1e-9)
    check_stabilising(A, B, ours)
    assert residual(A, B, Q, np.eye(1), ours.P) <= max(10 * residual(A, B, Q, np.eye(1), theirs), 1e-13)


def test_carex_2_2_ill_conditioned_R_agrees_with_scipy():
    # Example 2.2, d = 1e-8: R = [[1 + d, 1], [1, 1]] has condition number ~4e8
    d = 1e-8
    A = np.diag([-0.1, -0.02])
    B = np.array([[0.1, 0.0], [0.001, 0.01]])
    R = np.array([[1 + d, 1.0], [1.0, 1.0]])
    Q = np.array([[100.0, 1000.0], [1000.0, 10000.0]])
    ours, theirs = solve_both(A, B, Q, R)
    check_stabilising(A, B, ours)
    assert residual(A, B, Q, R, ours.P) <= max(10 * residual(A, B, Q, R, theirs), 1e-10)
    np.testing.assert_allclose(ours.P, theirs, rtol=1e-5)


@pytest.mark.parametrize(
    "number, d",
    [("2.3", 1e6), ("2.4", 1e-7)],
)
def test_carex_badly_scaled_exact_solutions(number, d):
    if number == "2.3":  # A = [[0, d], [0, 0]]: X = [[s / d, 1], [1, s]], s = sqrt(1 + 2 d)
        A = np.array([[0.0, d], [0.0, 0.0]])
        B = np.array([[0.0], [1.0]])
        Q, R = np.eye(2), np.eye(1)
        s = np.sqrt(1 + 2 * d)
        X = np.array([[s / d, 1.0], [1.0, s]])
    else:  # A = [[d + 1, 1], [1, d + 1]], G = I, Q = d^2 I: a nearly singular Hamiltonian
        A = np.array([[d + 1, 1.0], [1.0, d + 1]])
        B, R = np.eye(2), np.eye(2)
        Q = d * d * np.eye(2)
        d1 = d + 1
        x1 = (2 * d1 + np.sqrt(2 * d1**2 + 2) + np.sqrt(2) * d) / 2
        x2 = x1 / (x1 - d1)
        X = np.array([[x1, x2], [x2, x1]])
    ours, theirs = solve_both(A, B, Q, R)
    np.testing.assert_allclose(ours.P, X, rtol=1e-8)
    assert np.max(np.abs(ours.P - X)) <= 10 * np.max(np.abs(theirs - X)) + 1e-12 * np.max(np.abs(X))


@pytest.mark.parametrize("d", [1.0, 1e-2])
def test_carex_2_5_indefinite_Q_exact_solution(d):
    # Example 2.5: A = [[3 - d, 1], [4, 2 - d]], G = 1 1^T, Q = [[4d - 11, 2d - 5], [2d - 5, 2d - 2]]
    # (indefinite for these d), X = [[2, 1], [1, 1]] with A - G X = [[-d, -1], [1, -d]]: eigenvalues
    # -d +- i, stabilising for d > 0
    A = np.array([[3.0 - d, 1.0], [4.0, 2.0 - d]])
    B = np.ones((2, 1))
    Q = np.array([[4 * d - 11, 2 * d - 5], [2 * d - 5, 2 * d - 2]])
    assert np.linalg.eigvalsh(Q).min() < 0 < np.linalg.eigvalsh(Q).max()
    ours, theirs = solve_both(A, B, Q, np.eye(1))
    np.testing.assert_allclose(ours.P, [[2.0, 1.0], [1.0, 1.0]], rtol=1e-12)
    check_stabilising(A, B, ours)
    assert np.max(np.abs(ours.P - [[2, 1], [1, 1]])) <= 10 * np.max(np.abs(theirs - [[2, 1], [1, 1]])) + 1e-14


def test_carex_2_5_at_d_0_the_boundary_case_is_solved_to_rounding_like_scipy():
    # d = 0: A - G X has eigenvalues +-i exactly, so there is no stabilising solution in exact
    # arithmetic; but the Hamiltonian's eigenvalues +-i are double (a Jordan block), which rounding
    # splits by ~sqrt(eps) = 6e-9 off the axis, farther than the solver's 1e-10 ||H|| test. Like
    # SciPy it returns X to ~1e-7, with closed-loop eigenvalues within 1e-7 of the axis (a finding,
    # stated in docs/performance.md: such boundary cases are not refused).
    A = np.array([[3.0, 1.0], [4.0, 2.0]])
    B = np.ones((2, 1))
    Q = np.array([[-11.0, -5.0], [-5.0, -2.0]])
    ours, theirs = solve_both(A, B, Q, np.eye(1))
    X = np.array([[2.0, 1.0], [1.0, 1.0]])
    assert np.max(np.abs(ours.P - X)) < 1e-6 and np.max(np.abs(theirs - X)) < 1e-6
    assert -1e-6 < np.max(np.linalg.eigvals(A - B @ ours.K).real) < 0


def test_indefinite_Q_without_a_stabilising_solution_is_refused_saying_so():
    # scalar: 2 p - p^2 + q = 0 has no real root for q < -1
    with pytest.raises(vf.NoStabilizingSolutionError, match="no stabilising solution"):
        vf.solve_care(np.eye(1), np.eye(1), -2.0 * np.eye(1), np.eye(1))
    # the LQR design of the paper keeps its rule: Q_c positive definite
    with pytest.raises(ValueError, match="Q_c must be symmetric positive definite"):
        vf.vcp_lqr(Q_c=-np.eye(6))


def test_carex_2_6_wide_range_exact_solution():
    # Example 2.6, d = 1e6: A = d C diag(1, 2, 3) C, G = I / d, Q = C diag(1/d, 1, d) C,
    # C = I - (2/3) 1 1^T (orthogonal and symmetric); X has entries from ~1 to ~1e12
    d = 1e6
    C = np.eye(3) - (2 / 3) * np.ones((3, 3))
    A = d * (C @ np.diag([1.0, 2.0, 3.0]) @ C)
    B, R = np.eye(3), d * np.eye(3)
    Q = C @ np.diag([1 / d, 1.0, d]) @ C
    Q = (Q + Q.T) / 2
    dd = d * d
    X = (
        C
        @ np.diag(
            [dd + np.sqrt(1 + dd * dd), 2 * dd + np.sqrt(d + 4 * dd * dd), 3 * dd + d * np.sqrt(1 + 9 * dd)]
        )
        @ C
    )
    ours, theirs = solve_both(A, B, Q, R)
    err_ours = np.linalg.norm(ours.P - X) / np.linalg.norm(X)
    err_scipy = np.linalg.norm(theirs - X) / np.linalg.norm(X)
    assert err_ours <= max(10 * err_scipy, 1e-12), (err_ours, err_scipy)


def test_carex_3_1_string_of_vehicles_n_199_against_scipy():
    # Example 3.1 with l = 100 vehicles: n = 2 l - 1 = 199, m = l, Q = 10 C^T C of rank l - 1
    l = 100
    n = 2 * l - 1
    A = np.zeros((n, n))
    B = np.zeros((n, l))
    C = np.zeros((l - 1, n))
    for i in range(l - 1):
        j, k = 2 * i + 1, 2 * i  # 0-based: position k (velocity), j (distance)
        A[k, k] = -1.0
        A[j, k] = 1.0
        A[j, j + 1] = -1.0
        B[k, i] = 1.0
        C[i, j] = 1.0
    A[n - 1, n - 1] = -1.0
    B[n - 1, l - 1] = 1.0
    Q = 10.0 * C.T @ C
    R = np.eye(l)
    ours = vf.solve_care(A, B, Q, R)
    theirs = sla.solve_continuous_are(A, B, Q, R)
    check_stabilising(A, B, ours)
    assert residual(A, B, Q, R, ours.P) <= max(10 * residual(A, B, Q, R, theirs), 1e-13)
    np.testing.assert_allclose(ours.P, theirs, atol=1e-9 * np.abs(theirs).max())


def test_carex_3_2_heat_ring_n_256_exact_solution():
    # Example 3.2 (circulant A, the 1D heat equation on a ring), n = 256, G = Q = I: the exact
    # solution is the circulant whose eigenvalues are -2 + 2 cos(w) + sqrt(5 - 8 cos(w) + 4 cos(w)^2)
    n = 256
    A = np.diag(np.ones(n - 1), -1) + np.diag(-2.0 * np.ones(n)) + np.diag(np.ones(n - 1), 1)
    A[n - 1, 0] = A[0, n - 1] = 1.0
    c = np.cos(2 * np.pi * np.arange(n) / n)
    su = -2 + 2 * c + np.sqrt(5 - 8 * c + 4 * c * c)
    first = np.real(np.fft.fft(su)) / n
    X = sla.toeplitz(first)
    res = vf.solve_care(A, np.eye(n), np.eye(n), np.eye(n))
    np.testing.assert_allclose(res.P, X, atol=1e-12)
    assert res.residual < 1e-14
