"""Sections 5-7 through the bindings: exact closed-loop properties of (15), (30)-(31), (33)."""

import pickle

import numpy as np
import pytest
import reference_model as ref
from conftest import eq32_error, random_reference, random_state, rel_err

import vcpflight as vf

P = vf.VehicleParams()


def xi_dot(c, plant_params, x, u, r=None):
    d = ref.eta_dot_from_plant(plant_params, c.gains.alpha, x.r, x.R, x.v, x.omega, u)
    if r is not None:
        d = d - np.concatenate([r.phi_dot, r.phi_ddot])
    return d


def test_eq15_output_dynamics_are_linear(rng, paper_controller):
    c = paper_controller
    for _ in range(100):
        x = random_state(rng)
        assert rel_err(xi_dot(c, P, x, c.pfl(x)), c.A_cl @ c.xi(x)) < 1e-9


def test_eq33_tracking_error_is_linear_with_b_hat_equal_b(rng, paper_controller):
    c = paper_controller
    for _ in range(100):
        x, r = random_state(rng), random_reference(rng)
        out = c.tracking(x, P.b_w, r)
        assert rel_err(xi_dot(c, P, x, out.u, r), c.A_cl @ c.xi(x, r)) < 1e-9


def test_eq32_identity_pins_f4(rng, paper_controller):
    c = paper_controller
    for _ in range(100):
        x, r = random_state(rng), random_reference(rng)
        error, out = eq32_error(c, P, x, r, rng.uniform(*c.gains.I_b))
        assert error <= 1e-10
        assert out.f4 == c.f4(x, r)


def test_eq19_eq20_closed_loop_attitude(rng):
    g = vf.Gains.paper(3.0).replace(k_w=2.3e-9)
    c = vf.VcpController(P, g)
    for _ in range(50):
        x = random_state(rng)
        w_dot = vf.plant_derivative(P, x, c.pfl(x)).omega_dot
        h = vf.analysis.zero_dynamics_h(c, x.R, x.omega)  # the model's b_w, the gains' alpha and k_w
        g1 = vf.analysis.zero_dynamics_g1(c, x.R)
        assert rel_err(h + g1 @ c.xi(x), w_dot) < 1e-9


def test_projection_and_gain_defaults(paper_controller):
    c = paper_controller
    lo, hi = c.gains.I_b
    assert (lo, hi) == (0.8e-4, 8e-4)
    assert c.b_hat_dot(lo, -1.0) == 0.0 and c.b_hat_dot(hi, 1.0) == 0.0
    assert c.b_hat_dot(lo, 1.0) == pytest.approx(0.3e-12)
    assert c.gains.Gamma == vf.gamma_from_mg_m_s(0.3) == pytest.approx(0.3e-12)
    assert c.k_p == pytest.approx(1.01 * c.k_p_bound, rel=1e-15)
    assert c.k_p_bound == pytest.approx(1737931.2982902818, rel=1e-9)
    assert 1.75e6 < c.k_p < 1.77e6  # docs/errata.md, N3: "about 1.76e6"


def test_k_p_below_bound_refused_unless_overridden():
    with pytest.raises(ValueError, match=r"gains.k_p must be > the Lemma 2 bound"):
        vf.VcpController(P, vf.Gains(k_p=10.0))
    assert vf.VcpController(P, vf.Gains(k_p=10.0, allow_k_p_below_bound=True)).k_p == 10.0


def test_objects_pickle_and_repr(paper_controller):
    for obj in [P, vf.Gains.paper(3.0), vf.State(r=[1, 2, 3]), vf.Reference(phi=[0, 0, 1])]:
        back = pickle.loads(pickle.dumps(obj))
        assert repr(back) == repr(obj)
    assert "k_p=" in repr(paper_controller)
    assert repr(vf.VehicleParams()).startswith("VehicleParams(m=8.1e-05")
    assert repr(vf.PaperScenario.make(3.0)).startswith(
        "PaperScenario(k_c=3, b_hat0=8e-05, t_final=10, reference=Lissajous("
    )


def test_every_bound_class_has_its_own_repr():
    import inspect

    import vcpflight._core as core

    missing = [
        name
        for module in (core, core.analysis)
        for name, cls in inspect.getmembers(module, inspect.isclass)
        if not issubclass(cls, BaseException) and "__repr__" not in cls.__dict__
    ]
    assert missing == []


def test_lemma2_objects(paper_controller):
    c = paper_controller
    Pf = vf.analysis.lyapunov_P_f(c, P.b_w)
    assert np.linalg.eigvalsh(Pf)[0] > 0
    S = vf.analysis.lemma2_S(c, P.b_w)
    assert vf.analysis.lemma2_bound(c, P.b_w) == pytest.approx(np.linalg.eigvalsh(S)[-1] / 10.0)
    assert vf.analysis.lemma2_exact_threshold(c, P.b_w) <= vf.analysis.lemma2_bound(c, P.b_w)
    Pv = vf.analysis.lyapunov_P_v(c)
    assert Pv.shape == (9, 9) and Pv[0, 0] == 0.5
