"""vcpflight.analysis: the analysis names live in the submodule only, the functions take the
controller and agree with the unpacked forms and with hand computations, and k_p "not given" is None."""

import math
import pickle

import numpy as np
import pytest

import vcpflight as vf
from vcpflight import analysis

MOVED = [
    "EquilibriumSet",
    "Linearisation",
    "SetDistance",
    "TangentCoordinates",
    "closed_loop_linearisation",
    "closed_loop_linearisation_analytic",
    "equilibrium_point",
    "equilibrium_set_distance",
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


@pytest.fixture(scope="module")
def controller():
    # not the paper's alpha, k_w nor model b_w, so that a form taking the wrong one would differ
    model = vf.VehicleParams().replace(b_w=2.6e-4)
    return vf.VcpController(model, vf.Gains.paper(3.0).replace(alpha=2.5, k_w=0.7e-9))


def test_analysis_names_are_in_the_submodule_and_not_at_the_top_level():
    import vcpflight._core as core
    import vcpflight._core.analysis as core_analysis  # importable: registered in sys.modules

    assert sorted(analysis.__all__) == sorted([*MOVED, "inverted_escape_rate"])
    for name in analysis.__all__:
        assert getattr(analysis, name) is getattr(core_analysis, name), name
        assert not hasattr(vf, name) and name not in vf.__all__, (
            f"vcpflight.{name} duplicates vcpflight.analysis"
        )
        assert not hasattr(core, name), f"vcpflight._core.{name} duplicates vcpflight._core.analysis"
    assert vf.analysis is analysis and core.analysis is core_analysis
    assert analysis.EquilibriumSet.__module__ == "vcpflight._core.analysis"
    # the design inputs stay at the top level (the module docstring's rule)
    for name in ["solve_care", "vcp_lqr", "vcp_A_c", "vcp_B_c", "paper_Q_c", "paper_R_c", "state_distance"]:
        assert hasattr(vf, name) and not hasattr(analysis, name), name


def test_analysis_objects_pickle_through_the_submodule():
    for obj in [analysis.EquilibriumSet.inverted, analysis.TangentCoordinates.original]:
        assert pickle.loads(pickle.dumps(obj)) == obj


def test_lyapunov_P_f_and_P_v_for_the_controller_match_eqs_24_and_26_by_hand(controller):
    c, p = controller, controller.params
    alpha, gamma, b = 2.5, 3.5, 3.1e-4
    Y = (b / p.m) * np.hstack([np.zeros((3, 3)), np.eye(3)]) - c.K  # (b_w / m) B_c^T - K
    Pf = np.block(
        [
            [b * alpha / (p.m * gamma) * np.eye(3), Y / (2 * p.l * gamma)],
            [Y.T / (2 * p.l * gamma), c.k_p * c.gains.Q_c],
        ]
    )
    np.testing.assert_allclose(analysis.lyapunov_P_f(c, b), Pf, rtol=1e-14, atol=0)
    # b_w omitted: the controller model's
    np.testing.assert_array_equal(analysis.lyapunov_P_f(c), analysis.lyapunov_P_f(c, p.b_w))
    Pv = analysis.lyapunov_P_v(c)
    np.testing.assert_array_equal(Pv[:3, :3], 0.5 * np.eye(3))
    np.testing.assert_array_equal(Pv[3:, 3:], c.k_p * c.P)
    assert not Pv[:3, 3:].any()


def test_lemma2_for_the_controller_is_the_eigenvalue_ratio_and_its_max_the_controllers_bound(controller):
    c, p = controller, controller.params
    S = analysis.lemma2_S(c, 3e-4)
    Y = (3e-4 / p.m) * np.hstack([np.zeros((3, 3)), np.eye(3)]) - c.K
    np.testing.assert_allclose(S, p.m / (4 * 3e-4 * p.l**2 * 3.5 * 2.5) * Y.T @ Y, rtol=1e-13, atol=0)
    assert analysis.lemma2_bound(c, 3e-4) == pytest.approx(np.linalg.eigvalsh(S)[-1] / 10.0, rel=1e-13)
    assert analysis.lemma2_bound_max(c) == c.k_p_bound
    lo, hi = c.gains.I_b
    grid = np.linspace(lo, hi, c.gains.k_p_grid)
    assert max(analysis.lemma2_bound(c, b) for b in grid) == pytest.approx(c.k_p_bound, rel=1e-13)
    assert analysis.lemma2_exact_threshold(c, 3e-4) <= analysis.lemma2_bound(c, 3e-4)


def test_forms_taking_params_and_the_controller_agree_exactly(controller):
    c, p = controller, controller.params
    for set_ in ["upright", "inverted"]:
        a = analysis.equilibrium_point(c, set_, psi=0.4, phi0=[0.1, 0, 0.2])
        b = analysis.equilibrium_point(p, 2.5, set_, psi=0.4, phi0=[0.1, 0, 0.2])
        assert repr(a) == repr(b)
        x = vf.State(r=[0.01, 0.02, -0.3], R=vf.axis_angle([1, 1, 0], 2.0), omega=[0.1, 0, 0.2])
        assert (
            analysis.equilibrium_set_distance(c, set_, x).distance
            == analysis.equilibrium_set_distance(p, 2.5, set_, x).distance
        )
        for b_w in [None, 3.1e-4]:
            by_c = analysis.linearisation_eq29(c, set_, b_w=b_w)
            by_p = analysis.linearisation_eq29(p, 2.5, 0.7e-9, set_, p.b_w if b_w is None else b_w)
            np.testing.assert_array_equal(by_c.A, by_p.A)


def test_zero_dynamics_for_the_controller_use_its_alpha_k_w_and_model(controller):
    c, p = controller, controller.params
    R, w = vf.axis_angle([0.3, -1, 0.2], 0.7), np.array([0.4, -0.2, 1.5])
    h = analysis.zero_dynamics_h(c, R, w)
    # Eq. (19), corrected, by hand: gamma = 3.5, a1 = (I_xx - I_yy) / I_zz
    a1, gamma = (p.I_xx - p.I_yy) / p.I_zz, 3.5
    y = R.T @ [0, 0, 1.0]
    expected = np.array([w[1] * w[2], -w[0] * w[2], a1 * w[0] * w[1] - 0.7e-9 / p.I_zz * w[2]])
    expected += p.b_w * 2.5 / (p.m * gamma) * np.array([-w[0], -w[1], 0])
    expected += p.g / (p.l * gamma) * np.array([-y[1], y[0], 0])
    np.testing.assert_allclose(h, expected, rtol=1e-13, atol=1e-13 * np.abs(expected).max())
    assert analysis.zero_dynamics_g1(c, R).shape == (3, 6)


def test_inverted_escape_rate_is_the_positive_root_and_matches_the_basin_study(controller):
    c, p = controller, controller.params
    b = 3.1e-4
    d, k = b * 2.5 / (p.m * 3.5), p.g / (p.l * 3.5)
    assert analysis.inverted_escape_rate(c, b) == pytest.approx(
        (-d + math.sqrt(d * d + 4 * k)) / 2, rel=1e-12
    )
    from vcpflight.experiments.basin import BasinConfig, inverted_escape_rate

    config = BasinConfig()
    paper = vf.VcpController(vf.VehicleParams(), vf.Gains(alpha=config.alpha, k_w=config.k_w))
    assert analysis.inverted_escape_rate(paper) == inverted_escape_rate(config)


def test_k_p_not_given_is_None_and_zero_is_refused():
    g = vf.Gains()
    assert g.k_p is None and "k_p=None" in repr(g)
    c = vf.VcpController(vf.VehicleParams(), g.replace(k_p_factor=1.5))
    assert c.k_p == 1.5 * c.k_p_bound  # the resolved value
    given = g.replace(k_p=2.0 * c.k_p_bound)
    assert given.k_p == 2.0 * c.k_p_bound and vf.VcpController(vf.VehicleParams(), given).k_p == given.k_p
    assert given.replace(k_p=None).k_p is None
    for obj in [g, given]:
        assert repr(pickle.loads(pickle.dumps(obj))) == repr(obj)
    for bad in [0.0, -1.0, math.nan, math.inf]:
        with pytest.raises(ValueError, match=r"^gains\.k_p must be finite and > 0 when given, got .*None"):
            vf.Gains(k_p=bad)
    with pytest.raises(ValueError, match=r"got 0; leave it not given \(None"):
        g.replace(k_p=0)
