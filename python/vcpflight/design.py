"""Gain design report: what the controller's construction computes, laid out for a reader.

:func:`design_report` solves the Riccati equation of section 7.1 for a set of gains and
collects the numbers that decide stability: the LQR gain, the closed-loop eigenvalues of
(A_c - B_c K) (all below -k_c), the Lemma 2 bound maximised over I_b (Theorem 8), the exact
definiteness threshold of P_f, and the smallest eigenvalue of P_f over I_b at the chosen k_p.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._core import Gains, VcpController, VehicleParams
from .analysis import lemma2_exact_threshold, lyapunov_P_f

__all__ = ["design_report", "format_design_report"]


def design_report(
    params: VehicleParams | None = None, gains: Gains | None = None, n_grid: int = 201
) -> dict[str, Any]:
    """Numbers of the gain design for ``params`` and ``gains`` (defaults: the paper's).

    Returns a JSON-serialisable dict: ``K`` (3x6), ``P`` (6x6), ``closed_loop_eigenvalues``
    (real and imaginary parts), ``k_p``, ``k_p_bound`` (Lemma 2 maximised over I_b),
    ``k_p_exact_threshold`` (the smallest k_p with P_f > 0 for every b in I_b, on ``n_grid``
    points), ``min_eig_P_f`` (the smallest eigenvalue of P_f over I_b at k_p).
    """
    params = params if params is not None else VehicleParams()
    gains = gains if gains is not None else Gains()
    c = VcpController(params, gains)
    eig = np.linalg.eigvals(c.A_cl)
    grid = np.linspace(gains.b_lower, gains.b_upper, n_grid)
    exact = max(lemma2_exact_threshold(c, b) for b in grid)
    min_pf = min(float(np.linalg.eigvalsh(lyapunov_P_f(c, b))[0]) for b in grid)
    return {
        "params": repr(params),
        "gains": repr(gains),
        "K": c.K.tolist(),
        "P": c.P.tolist(),
        "closed_loop_eigenvalues": {"real": eig.real.tolist(), "imag": eig.imag.tolist()},
        "max_real_closed_loop_eigenvalue": float(eig.real.max()),
        "k_c": gains.k_c,
        "k_p": c.k_p,
        "k_p_bound": c.k_p_bound,
        "k_p_exact_threshold": float(exact),
        "min_eig_P_f": min_pf,
    }


def format_design_report(report: dict[str, Any]) -> str:
    """A few lines of text for a design report."""
    K = np.asarray(report["K"])
    lines = [
        f"k_c = {report['k_c']:g} 1/s",
        f"  K = [{K[0, 0]:.6g} I, {K[0, 3]:.6g} I]"
        if np.allclose(K, np.kron([[K[0, 0], K[0, 3]]], np.eye(3)))
        else f"  K = {np.array2string(K, precision=4)}",
        f"  max Re eig(A_c - B_c K) = {report['max_real_closed_loop_eigenvalue']:.6g} 1/s (< -k_c)",
        f"  Lemma 2 bound over I_b  = {report['k_p_bound']:.6g}",
        f"  exact P_f threshold     = {report['k_p_exact_threshold']:.6g}",
        f"  k_p                     = {report['k_p']:.6g}",
        f"  min eig P_f over I_b    = {report['min_eig_P_f']:.6g} (> 0)",
    ]
    return "\n".join(lines)
