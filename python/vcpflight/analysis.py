"""The stability analysis of the VCP controllers (sections 5.2-5.3 and 7 of the paper).

``from vcpflight import analysis`` (or ``vf.analysis``). What is here, and what is not, follows
one rule: **a name is in** ``vcpflight.analysis`` **when it computes something the stability
theory says about a closed loop** (the Lyapunov function and Lemma 2 behind Theorems 7-8, the
zero dynamics, the equilibrium sets, the distance to them, the linearisations at them); what a
controller is built from or runs with stays at the top level of :mod:`vcpflight`.

In here:

- the Lyapunov function (23)-(27): :func:`lyapunov_V`, :func:`lyapunov_V_dot`, :func:`lyapunov_nu`,
  :func:`lyapunov_P_v`, :func:`lyapunov_P_f`;
- Lemma 2 and Theorem 8: :func:`lemma2_S`, :func:`lemma2_bound`, :func:`lemma2_bound_max`,
  :func:`lemma2_exact_threshold`;
- the closed-loop attitude (zero) dynamics (19)-(20): :func:`zero_dynamics_h`, :func:`zero_dynamics_g1`;
- the equilibrium sets (21)-(22) and the distance (8): :class:`EquilibriumSet`,
  :func:`equilibrium_point`, :func:`equilibrium_set_distance`, :class:`SetDistance`,
  :func:`regulation_set_distance` (the batch runner's form, with a set point);
- the linearisations at the sets (29) and the escape rate from M_inv:
  :func:`closed_loop_linearisation`, :func:`closed_loop_linearisation_analytic`,
  :func:`linearisation_eq29`, :class:`Linearisation`, :class:`TangentCoordinates`,
  :func:`inverted_escape_rate`.

Not in here (top level): the design inputs of a controller, even where the analysis uses them
(:func:`vcpflight.solve_care`, :func:`vcpflight.vcp_lqr`, :func:`vcpflight.vcp_A_c`,
:func:`vcpflight.vcp_B_c`, :func:`vcpflight.paper_Q_c`, :func:`vcpflight.paper_R_c`; the resolved
Lemma 2 bound of a controller is :attr:`vcpflight.VcpController.k_p_bound`), the geometry of SO(3)
and the metric of section 3 (:func:`vcpflight.state_distance`, :func:`vcpflight.rotation_distance`,
:func:`vcpflight.tilt_angle`), the baselines' error functions (:func:`vcpflight.attitude_error`),
and the Monte Carlo study's metrics (:func:`vcpflight.settle_time`). The basin-of-attraction study
itself is an experiment (:mod:`vcpflight.experiments.basin`).

**Functions take the controller.** Every function whose inputs are a controller's (its model, alpha,
Q_c, k_w, K, P, k_p) takes the :class:`vcpflight.VcpController`; an omitted drag coefficient ``b_w``
is the controller model's. The forms taking (params, alpha, ...) remain only where no controller is
at hand: :func:`equilibrium_point`, :func:`equilibrium_set_distance` and :func:`linearisation_eq29`
(the sets and (29) depend only on the vehicle and alpha; the basin study's escape rate uses the
latter) and :func:`regulation_set_distance`. Both forms agree exactly (tests/python/test_analysis.py).

Units are SI, angles in rad, as everywhere in vcpflight.
"""

from __future__ import annotations

from ._core.analysis import (
    EquilibriumSet,
    Linearisation,
    SetDistance,
    TangentCoordinates,
    closed_loop_linearisation,
    closed_loop_linearisation_analytic,
    equilibrium_point,
    equilibrium_set_distance,
    inverted_escape_rate,
    lemma2_bound,
    lemma2_bound_max,
    lemma2_exact_threshold,
    lemma2_S,
    linearisation_eq29,
    lyapunov_nu,
    lyapunov_P_f,
    lyapunov_P_v,
    lyapunov_V,
    lyapunov_V_dot,
    regulation_set_distance,
    zero_dynamics_g1,
    zero_dynamics_h,
)

__all__ = [
    "EquilibriumSet",
    "Linearisation",
    "SetDistance",
    "TangentCoordinates",
    "closed_loop_linearisation",
    "closed_loop_linearisation_analytic",
    "equilibrium_point",
    "equilibrium_set_distance",
    "inverted_escape_rate",
    "lemma2_S",
    "lemma2_bound",
    "lemma2_bound_max",
    "lemma2_exact_threshold",
    "linearisation_eq29",
    "lyapunov_P_f",
    "lyapunov_P_v",
    "lyapunov_V",
    "lyapunov_V_dot",
    "lyapunov_nu",
    "regulation_set_distance",
    "zero_dynamics_g1",
    "zero_dynamics_h",
]
