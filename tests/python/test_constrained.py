"""The CLF-QP variant of (33) (vf.ClfQpController): its closed-form QP against the interior-point
solver Clarabel, the box, the identity with (33) when the bounds are inactive, the Lyapunov
decrease wherever the box allows it, and the closed loop within the authors' limits."""

from __future__ import annotations

import itertools

import clarabel
import numpy as np
import pytest
import scipy.sparse as sp

import vcpflight as vf

RNG_SEED = 20261217


def paper_vcp(k_c: float = 3.0) -> vf.VcpController:
    sc = vf.PaperScenario.make(k_c)
    return vf.VcpController(sc.plant, sc.gains)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return vf.quat_to_rot(q / np.linalg.norm(q))


def random_case(rng: np.random.Generator) -> tuple[vf.State, vf.Reference, float]:
    """A state near hover (errors of cm, tilts to 60 deg) or a wild one, a reference, a b_hat."""
    wild = rng.random() < 0.3
    x = vf.State(
        r=rng.uniform(-1, 1, 3) if wild else rng.uniform(-0.05, 0.05, 3),
        R=random_rotation(rng) if wild else vf.exp_so3(rng.uniform(-0.6, 0.6, 3)),
        v=rng.uniform(-0.5, 0.5, 3),
        omega=rng.uniform(-8, 8, 3),
    )
    ref = vf.Reference(
        phi=np.array([0, 0, 0.036]) + rng.uniform(-0.05, 0.05, 3),
        phi_dot=rng.uniform(-0.3, 0.3, 3),
        phi_ddot=rng.uniform(-5, 5, 3),
    )
    return x, ref, float(rng.uniform(0.8e-4, 8e-4))


def random_limits(rng: np.random.Generator) -> vf.InputLimits:
    t_min = float(rng.uniform(0.0, 8.0))
    return vf.InputLimits(
        thrust_min=t_min,
        thrust_max=t_min + float(rng.uniform(5.0, 40.0)),
        torque_max=float(rng.uniform(2e-7, 4e-6)),
        yaw_torque_max=float(rng.uniform(2e-7, 4e-6)),
    )


def clf_V(vcp: vf.VcpController, x: vf.State, ref: vf.Reference) -> float:
    """The CLF of the QP, V = xi^T P xi (not (23), which adds k_p and omega terms)."""
    xi = vcp.xi(x, ref)
    return float(xi @ vcp.P @ xi)


def model_v_dot(vcp: vf.VcpController, x: vf.State, ref: vf.Reference, u: np.ndarray, b: float) -> float:
    """V_dot = 2 xi^T P xi_dot with xi_dot from the plant model's eta_dot (12): independent of the
    controller's own a and V_dot(u33)."""
    xi = vcp.xi(x, ref)
    xi_dot = vcp.transform.eta_dot(x, u, b) - np.concatenate([ref.phi_dot, ref.phi_ddot])
    return float(2.0 * xi @ vcp.P @ xi_dot)


def clarabel_qp(u33, w, grad, v0, rhs, lo, hi):
    """min 1/2 (u - u33)^T W (u - u33) s.t. V_dot(u33) + grad^T (u - u33) <= rhs, lo <= u <= hi, by
    Clarabel in the scaled variable y = (u - u33) / s (s the half ranges) so that every entry is O(1)."""
    s = 0.5 * (hi - lo)
    P = sp.csc_matrix(np.diag(w * s * s))
    q = np.zeros(4)
    g = grad * s
    gs = np.abs(g).max()
    A = sp.csc_matrix(np.vstack([g / gs, np.eye(4), -np.eye(4)]))
    b = np.concatenate([[(rhs - v0) / gs], (hi - u33) / s, (u33 - lo) / s])
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-12
    sol = clarabel.DefaultSolver(P, q, A, b, [clarabel.NonnegativeConeT(9)], settings)
    res = sol.solve()
    return res.status, u33 + s * np.asarray(res.x)


def test_clf_qp_closed_form_equals_clarabel_on_random_attitudes_errors_and_boxes():
    rng = np.random.default_rng(RNG_SEED)
    vcp = paper_vcp()
    compared = constrained = infeasible = 0
    for _ in range(500):
        limits = random_limits(rng)
        qp = vf.ClfQpController(vcp, limits)
        x, ref, b = random_case(rng)
        st = qp.step(x, ref, b)
        lo, hi = np.asarray(qp.lower), np.asarray(qp.upper)
        c, V = qp.decay_rate, clf_V(vcp, x, ref)
        # the gradient of the model's V_dot by exact differences (V_dot is affine in u)
        u33 = np.asarray(st.u33)
        v0 = model_v_dot(vcp, x, ref, u33, b)
        half = 0.5 * (hi - lo)
        grad = np.array(
            [(model_v_dot(vcp, x, ref, u33 + half[i] * np.eye(4)[i], b) - v0) / half[i] for i in range(4)]
        )
        status, u_ref = clarabel_qp(u33, np.asarray(qp.weights), grad, v0, -c * V, lo, hi)
        if not st.feasible:
            infeasible += 1
            assert str(status) == "PrimalInfeasible"
            continue
        assert str(status) == "Solved"
        compared += 1
        constrained += st.lambda_ > 0
        assert np.all(np.abs(np.asarray(st.u) - u_ref) <= 1e-6 * (hi - lo)), (st.u, u_ref)
    assert compared > 200 and constrained > 12 and infeasible > 20


def test_clf_qp_never_leaves_the_box():
    rng = np.random.default_rng(RNG_SEED + 1)
    vcp = paper_vcp()
    for k in range(300):
        qp = vf.ClfQpController(vcp, random_limits(rng), vf.ClfQpOptions(adaptive=bool(k % 2)))
        x, ref, b = random_case(rng)
        u = np.asarray(qp.input(x, ref, b))
        assert np.all(u >= np.asarray(qp.lower)) and np.all(u <= np.asarray(qp.upper)), (u, qp)


def test_clf_qp_equals_33_bit_for_bit_when_the_bounds_are_inactive():
    rng = np.random.default_rng(RNG_SEED + 2)
    vcp = paper_vcp()
    wide = vf.InputLimits(thrust_min=-1e6, thrust_max=1e6, torque_max=1.0, yaw_torque_max=1.0)
    qp = vf.ClfQpController(vcp, wide)
    known = vf.ClfQpController(vcp, wide, vf.ClfQpOptions(adaptive=False))
    for _ in range(200):
        x, ref, b = random_case(rng)
        st = qp.step(x, ref, b)
        out = vcp.tracking(x, b, ref)
        assert np.array_equal(np.asarray(st.u), np.asarray(out.u))
        assert st.b_hat_dot == out.b_hat_dot and st.lambda_ == 0.0
        assert np.array_equal(np.asarray(known.input(x, ref)), np.asarray(vcp.pfl(x, ref)))


def test_clf_qp_keeps_v_dot_below_minus_c_v_whenever_some_box_point_does():
    rng = np.random.default_rng(RNG_SEED + 3)
    vcp = paper_vcp()
    limits = vf.InputLimits.authors_code()
    qp = vf.ClfQpController(vcp, limits)
    lo, hi = np.asarray(qp.lower), np.asarray(qp.upper)
    kept = 0
    for _ in range(300):
        x, ref, b = random_case(rng)
        V = clf_V(vcp, x, ref)
        u = np.asarray(qp.input(x, ref, b))
        best = min(
            model_v_dot(vcp, x, ref, np.array([T, t1, t2, 0.0]), b)
            for T, t1, t2 in itertools.product((lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2]))
        )
        scale = abs(qp.decay_rate * V) + abs(best) + 1e-300
        if best <= -qp.decay_rate * V - 1e-9 * scale:
            kept += 1
            assert model_v_dot(vcp, x, ref, u, b) <= -qp.decay_rate * V + 1e-7 * scale
    assert kept > 100


def test_clf_qp_options_are_validated_with_the_rule_in_the_message():
    vcp = paper_vcp()
    with pytest.raises(ValueError, match="options.decay_rate must be <= the decay"):
        vf.ClfQpController(vcp, vf.InputLimits.authors_code(), vf.ClfQpOptions(decay_rate=1e6))
    with pytest.raises(ValueError, match="options.weights"):
        vf.ClfQpOptions(weights=[1.0, -1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="lo and hi must satisfy"):
        vf.solve_box_halfspace_qp(np.zeros(4), np.ones(4), np.ones(4), 0.0, np.ones(4), -np.ones(4))


def test_clf_qp_b_hat0_not_given_is_the_models_b_w_and_an_explicit_value_must_be_positive():
    vcp = paper_vcp()
    limits = vf.InputLimits.authors_code()
    assert vf.ClfQpOptions().b_hat0 is None and vf.ClfQpOptions(b_hat0=None) == vf.ClfQpOptions()
    assert vf.ClfQpController(vcp, limits).initial_state() == vcp.params.b_w
    b = vcp.gains.b_lower
    assert vf.ClfQpOptions(b_hat0=b).b_hat0 == b
    assert vf.ClfQpController(vcp, limits, vf.ClfQpOptions(b_hat0=b)).initial_state() == b
    # 0 no longer stands for the model's b_w: it is refused, as any value not > 0
    for bad in (0.0, -1e-4, float("inf")):
        with pytest.raises(ValueError, match=r"options.b_hat0 must be finite and > 0 when given, got "):
            vf.ClfQpOptions(b_hat0=bad)
        with pytest.raises(ValueError, match=r"options.b_hat0 must be finite and > 0 when given"):
            vf.ClfQpOptions().replace(b_hat0=bad)
    with pytest.raises(ValueError, match=r"options.b_hat0 \(not given: the model's b_w\) must lie in I_b"):
        vf.ClfQpController(vcp, limits, vf.ClfQpOptions(b_hat0=10 * vcp.gains.b_upper))
    with pytest.raises(TypeError, match="b_hat0 must be"):
        vf.ClfQpOptions().replace(b_hat0="b_w")
    with pytest.raises(
        TypeError, match=r"b_hat0: typing.SupportsFloat \| typing.SupportsIndex \| None = None"
    ):
        vf.ClfQpOptions(b_hat0="b_w")


def test_clf_qp_reprs_show_what_is_in_use():
    assert repr(vf.ClfQpOptions()) == (
        "ClfQpOptions(decay_rate=0.0, weights=[0.0, 0.0, 0.0, 0.0], adaptive=True, b_hat0=None)"
    )
    vcp = paper_vcp()
    qp = vf.ClfQpController(vcp, vf.InputLimits.authors_code())
    text = repr(qp)
    assert text.startswith(
        f"ClfQpController(decay_rate={qp.decay_rate!r}, max_decay_rate={qp.max_decay_rate!r}, "
    )
    assert (
        f"lower={qp.lower.tolist()!r}, upper={qp.upper.tolist()!r}, weights={qp.weights.tolist()!r}" in text
    )
    assert text.endswith(f"adaptive=True, b_hat0={vcp.params.b_w!r}, vcp={vcp!r})")
    s = vf.solve_box_halfspace_qp(
        np.zeros(4), np.ones(4), np.array([1.0, 0, 0, 0]), -1.0, -np.ones(4), np.ones(4)
    )
    assert repr(s) == "BoxQpSolution(u=[-1.0, 0.0, 0.0, 0.0], lambda_=1.0, feasible=True)"
    assert (s.lambda_, s.feasible) == (1.0, True)


def test_clf_qp_closes_the_loop_on_the_shaped_reference_within_the_authors_limits():
    sc = vf.PaperScenario.make(3.0)
    limits = vf.InputLimits.authors_code()
    slow = vf.Lissajous(period=4.0)
    start = vf.VcpTransform(sc.plant, sc.gains.alpha).eta(sc.x0)[:3]
    shaped = vf.BlendedReference(start, 1.0, slow).sampled(4.0, 1e-3)
    qp = vf.ClfQpController(vf.VcpController(sc.plant, sc.gains), limits, vf.ClfQpOptions(b_hat0=sc.b_hat0))
    opts = vf.SimulationOptions(t_final=4.0, output_dt=1e-2, limits=limits)
    sim = vf.Simulator(sc.plant, qp, shaped, opts)
    assert sim.controller_name == "clf_qp"
    traj = sim.run(sc.x0)
    assert traj.success
    assert traj.b_hat[0] == sc.b_hat0
    assert np.linalg.norm(traj.xi[-1, :3]) < 5e-3
    assert np.degrees(traj.tilt).max() < 90.0


def test_batch_runner_with_an_unbounded_known_b_clf_qp_reproduces_the_pfl_study_exactly():
    # unbounded box and known b_w: the CLF-QP is (15)/(33) bit for bit, so the Monte Carlo tables match
    gains = vf.Gains.paper(k_c=3.0)
    opts = vf.SimulationOptions(t_final=1.0, output_dt=0.01, rtol=1e-6, atol=1e-9)
    common = dict(set_point=np.array([0.1, -0.2, 0.3]), v_max=0.5, omega_max=5.0, seed=7, options=opts)
    pfl = vf.BatchRunner(gains=gains, kind="pfl", **common)
    qp = vf.ClfQpController(
        vf.VcpController(vf.VehicleParams.robobee(), gains), vf.InputLimits(), vf.ClfQpOptions(adaptive=False)
    )
    plug = vf.BatchRunner(gains=gains, controller=qp, **common)
    assert plug.controller_name == "clf_qp"
    a, b = pfl.run_range(0, 3, threads=1), plug.run_range(0, 3, threads=1)
    for name in ("outcome", "steps", "rhs_evaluations", "xi_final", "tilt_final", "max_tilt", "settle_time"):
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
