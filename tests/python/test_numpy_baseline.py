"""The NumPy baseline of the benchmarks (benchmarks/numpy_baseline.py) computes what vcpflight
computes, to 1e-9 relative on random states, so that timing one against the other compares
the same work. The baseline is imported by path: it is not part of the package."""

import importlib.util
import math
import pathlib
import sys

import numpy as np
import pytest
from conftest import random_input, random_reference, random_state, rel_err

import vcpflight as vf

_PATH = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "numpy_baseline.py"


def _load():
    spec = importlib.util.spec_from_file_location("numpy_baseline", _PATH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look the module up by name
    spec.loader.exec_module(module)
    return module


nb = _load()
TOL = 1e-9
N = 300


@pytest.fixture(scope="module")
def baseline(paper_controller):
    return nb.Baseline.like(paper_controller)


def test_defaults_are_the_library_defaults(paper_controller):
    p = vf.VehicleParams()
    assert nb.Params() == nb.Params(m=p.m, I_xx=p.I_xx, I_yy=p.I_yy, I_zz=p.I_zz, l=p.l, b_w=p.b_w, g=p.g)
    g = paper_controller.gains
    d = nb.TrackingGains(P=None, K=None, k_p=0.0)
    assert (d.alpha, d.k_w, d.Gamma, d.b_lower, d.b_upper) == (g.alpha, g.k_w, g.Gamma, g.b_lower, g.b_upper)


def test_scipy_care_gives_the_library_design(paper_controller):
    for k_c in (0.0, 3.0):
        lib = vf.VcpController(vf.VehicleParams(), vf.Gains.paper(k_c))
        g = nb.TrackingGains.from_care(k_p=lib.k_p, k_c=k_c)
        assert rel_err(g.P, lib.P) < 1e-10
        assert rel_err(g.K, lib.K) < 1e-10


def test_plant_eqs_1_to_6(rng, baseline):
    p = vf.VehicleParams()
    for _ in range(N):
        x, u = random_state(rng), random_input(rng)
        d = vf.plant_derivative(p, x, u)
        r_dot, R_dot, v_dot, w_dot = baseline.plant(x.r, x.R, x.v, x.omega, u)
        assert np.array_equal(r_dot, d.r_dot)
        assert rel_err(R_dot, d.R_dot) < TOL
        assert rel_err(v_dot, d.v_dot) < TOL
        assert rel_err(w_dot, d.omega_dot) < TOL


def test_tracking_eq33_with_adaptive_law_31(rng, paper_controller, baseline):
    c = paper_controller
    lo, hi = c.gains.I_b
    projected = 0
    for i in range(N):
        x, ref = random_state(rng), random_reference(rng)
        b_hat = lo if i % 10 == 0 else hi if i % 10 == 5 else rng.uniform(lo, hi)
        out = c.tracking(x, b_hat, ref)
        u, b_hat_dot, f4 = baseline.tracking(
            x.r, x.R, x.v, x.omega, b_hat, ref.phi, ref.phi_dot, ref.phi_ddot
        )
        # T [m/s^2] and tau [N m] differ by seven orders of magnitude: compare each on its own.
        assert rel_err(u[0], out.u[0]) < TOL
        assert rel_err(u[1:], out.u[1:]) < TOL
        assert rel_err(f4, out.f4) < TOL
        if out.b_hat_dot == 0.0:
            projected += 1
            assert b_hat_dot == 0.0
        else:
            assert rel_err(b_hat_dot, out.b_hat_dot) < TOL
    assert projected > 0  # the projection of (31) was exercised


def test_adaptive_eq30_is_tracking_of_the_origin(rng, paper_controller, baseline):
    z = np.zeros(3)
    for _ in range(50):
        x = random_state(rng)
        b_hat = rng.uniform(*paper_controller.gains.I_b)
        out = paper_controller.adaptive(x, b_hat)
        u, _, f4 = baseline.tracking(x.r, x.R, x.v, x.omega, b_hat, z, z, z)
        assert rel_err(u[0], out.u[0]) < TOL and rel_err(u[1:], out.u[1:]) < TOL
        assert rel_err(f4, out.f4) < TOL


def test_closed_loop_rhs_is_plant_under_the_controller(rng, paper_controller, baseline):
    c, p = paper_controller, vf.VehicleParams()
    for _ in range(50):
        x = random_state(rng)
        b_hat = rng.uniform(*c.gains.I_b)
        t = rng.uniform(0, 10)
        q = vf.rot_to_quat(x.R)
        y = np.concatenate([x.r, q, x.v, x.omega, [b_hat]])
        dy = baseline.closed_loop_rhs(t, y)
        phi, phi_dot, phi_ddot = nb.lissajous(t)
        out = c.tracking(x, b_hat, vf.Reference(phi=phi, phi_dot=phi_dot, phi_ddot=phi_ddot))
        d = vf.plant_derivative(p, x, out.u)
        assert rel_err(dy[0:3], d.r_dot) < TOL
        assert rel_err(dy[3:7], vf.quat_derivative(q, x.omega)) < TOL
        assert rel_err(dy[7:10], d.v_dot) < TOL
        assert rel_err(dy[10:13], d.omega_dot) < TOL
        assert dy[13] == 0.0 if out.b_hat_dot == 0.0 else rel_err(dy[13], out.b_hat_dot) < TOL


def test_lissajous_eqs_35_to_37_and_its_derivatives():
    phi0, _, _ = nb.lissajous(0.0)
    assert np.allclose(phi0, [0.1 * math.cos(math.pi / 2), 0.1, 0.3], rtol=0, atol=1e-15)
    h = 1e-5
    for t in (0.0, 0.37, 2.9):
        (pm, vm, _), (pp, vp, _) = nb.lissajous(t - h), nb.lissajous(t + h)
        _, v, a = nb.lissajous(t)
        assert rel_err((pp - pm) / (2 * h), v) < 1e-8
        assert rel_err((vp - vm) / (2 * h), a) < 1e-8


def test_paper_initial_state():
    y0 = nb.paper_initial_state()
    assert y0.shape == (14,)
    assert rel_err(nb.quat_to_rot(y0[3:7]), vf.axis_angle([1, 0, 0], math.pi / 4)) < 1e-15
    assert np.array_equal(y0[:3], [0, 0, 0.05]) and y0[13] == 0.8e-4
