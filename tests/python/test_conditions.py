"""Real flight conditions from Python: feasibility and shaping, sensors, estimator, wind, robust
adaptation. Each check is against something independent (a hand computation, NumPy statistics,
a simulation) and small (the C++ suite holds the long statistical runs)."""

import numpy as np
import pytest

import vcpflight as vf

P = vf.VehicleParams()
G3 = vf.Gains.paper(k_c=3.0)
LIMITS = vf.InputLimits.authors_code()


def test_hover_demands_g_and_the_papers_lissajous_is_infeasible_within_the_authors_limits():
    opts = vf.FeasibilityOptions(t_final=1.0, dt=1e-3)
    hover = vf.check_feasibility(P, G3, vf.SetPoint([0, 0, 0.3]), LIMITS, opts)
    assert hover.feasible and hover.thrust_min == pytest.approx(P.g, abs=1e-12)
    rep = vf.check_feasibility(P, G3, vf.Lissajous(), LIMITS, vf.FeasibilityOptions(t_final=10.0, dt=2e-4))
    assert not rep.feasible
    assert rep.thrust_min < 0.0 and rep.thrust_max > 40.0  # negative thrust: no flapping wing gives it
    assert rep.torque_peak[0] > 2e-6 and 0.0 < rep.infeasible_fraction < 1.0


def test_demanded_input_is_what_the_pfl_closed_loop_applies_on_the_reference():
    # the exact tracking inverse (RK4 zero dynamics) against CVODE's closed loop (33) started with xi(0) = 0
    opts = vf.FeasibilityOptions(t_final=0.3, dt=1e-4, keep_history=True)
    rep = vf.check_feasibility(P, G3, vf.Lissajous(), vf.InputLimits(), opts)
    ref0 = vf.Lissajous().at(0.0)
    # upright and not rotating: r = phi - gamma l e3, v = phi_dot (Eq. (9) inverted by hand)
    x0 = vf.State(r=ref0.phi - (1 + G3.alpha) * P.l * np.array([0, 0, 1.0]), v=ref0.phi_dot)
    sim = vf.Simulator(
        P,
        vf.VcpController(P, G3),
        "pfl",
        vf.Lissajous(),
        vf.SimulationOptions(t_final=0.3, output_dt=1e-3, rtol=1e-10, atol=1e-12),
    )
    run = sim.run(x0, b_hat0=P.b_w)
    np.testing.assert_allclose(rep.t[::10], run.t, atol=1e-12)
    np.testing.assert_allclose(rep.u[::10, 0], run.u[:, 0], rtol=0, atol=1e-3 * np.abs(rep.u[:, 0]).max())


def test_shaped_lissajous_is_feasible_by_the_check_and_the_blend_starts_at_rest():
    opts = vf.FeasibilityOptions(t_final=3.0, dt=5e-4)
    s = vf.feasible_lissajous_period(
        P, G3, vf.Lissajous(), LIMITS, period_max=20.0, options=opts, rel_tol=2e-2
    )
    assert s.infeasible_value < s.value and s.report.feasible
    assert vf.check_feasibility(P, G3, s.reference, LIMITS, opts).feasible
    start = np.array([0.0, 0.0, 0.05])
    blend = vf.BlendedReference(start, 1.0, s.reference)
    r0 = blend.at(0.0)
    np.testing.assert_array_equal(r0.phi, start)
    np.testing.assert_array_equal(r0.phi_dot, np.zeros(3))
    np.testing.assert_array_equal(r0.phi_ddot, np.zeros(3))
    sampled = blend.sampled(3.0, 1e-2)
    assert isinstance(sampled, vf.SampledReference) and sampled.t.shape == (301,)
    assert repr(blend) == f"BlendedReference(start=[0.0, 0.0, 0.05], duration=1.0, target={s.reference!r})"
    assert repr(s) == (
        f"ScalingResult(value={s.value!r}, infeasible_value={s.infeasible_value!r}, "
        f"evaluations={s.evaluations}, reference={s.reference!r})"
    )


def test_feasibility_report_repr_names_the_demand_against_the_limits():
    r = vf.check_feasibility(
        P, G3, vf.SetPoint([0, 0, 0.3]), LIMITS, vf.FeasibilityOptions(t_final=0.1, dt=1e-2)
    )
    assert repr(r) == (
        f"FeasibilityReport(feasible=True, thrust_min={r.thrust_min!r}, thrust_max={r.thrust_max!r}, "
        f"torque_peak={r.torque_peak.tolist()!r}, max_tilt={r.max_tilt!r}, infeasible_fraction=0.0, "
        "first_infeasible_time=-1.0, samples=11)"
    )


def test_mocap_noise_matches_its_parameters_and_zero_noise_is_the_truth():
    mc = vf.MotionCapture(vf.MocapParams(position_std=5e-4, attitude_std=0.0), seed=3)
    x = vf.State(r=[0.1, 0.2, 0.3], R=vf.axis_angle([0, 1, 0], 0.4))
    err = np.array([mc.measure(k, x).r - x.r for k in range(4000)])
    assert np.abs(err.mean(axis=0)).max() < 5 * 5e-4 / np.sqrt(4000)
    np.testing.assert_allclose(err.std(axis=0), 5e-4, rtol=5 / np.sqrt(2 * 4000))
    np.testing.assert_allclose(mc.measure(0, x).R, x.R, atol=1e-15)
    exact = vf.MotionCapture(vf.MocapParams(position_std=0.0, attitude_std=0.0, latency=0.01), seed=0)
    assert exact.latest_index(0.0099) == -1 and exact.latest_index(0.0120) == 1  # 500 Hz frames, 10 ms late
    np.testing.assert_array_equal(exact.measure(5, x).r, x.r)
    assert mc.measure(7, x).r.tolist() == vf.MotionCapture(mc.params, 3).measure(7, x).r.tolist()


def test_gyro_and_attitude_filter_track_a_spinning_body():
    gp = vf.GyroParams(bias0=[0.01, -0.02, 0.005])
    mp = vf.MocapParams(latency=0.0)
    gyro, mocap = vf.Gyro(gp, 1), vf.MotionCapture(mp, 2)
    f = vf.AttitudeFilter(vf.AttitudeFilterParams.matching(gp, mp), np.eye(3))
    R, w, dt = np.eye(3), np.array([1.0, -0.5, 2.0]), 1e-3
    for k in range(3000):
        f.propagate(gyro.measure(w), dt)
        R = R @ vf.exp_so3(w * dt)
        if k % 2 == 1:
            f.update(mocap.measure((k + 1) // 2, vf.State(R=R)).R)
    assert np.linalg.norm(vf.log_so3(f.R.T @ R)) < 5e-3  # [rad]
    np.testing.assert_allclose(f.bias, gyro.bias, atol=5e-3)  # the bias is learnt [rad/s]
    assert f.nees(R, gyro.bias) < 30.0  # chi-square(6) 99.9999% point is ~35


def test_turbulence_variance_matches_sigma_and_drag_moves_with_the_air():
    tp = vf.TurbulenceParams(sigma=[0.3, 0.2, 0.1], length_scale=0.5, airspeed=1.0)
    s = vf.Turbulence(tp, dt=0.05, seed=9).series(40000)
    n_eff = 40000 * 0.05 / (2 * tp.correlation_time)
    np.testing.assert_allclose(s.std(axis=0), [0.3, 0.2, 0.1], rtol=5 / np.sqrt(2 * n_eff))
    c = s[:, 0] - s[:, 0].mean()
    lag = int(round(tp.correlation_time / 0.05))
    assert np.dot(c[:-lag], c[lag:]) / np.dot(c, c) == pytest.approx(np.exp(-1.0), abs=5 / np.sqrt(n_eff))
    x = vf.State(v=[0.5, 0, 0])
    np.testing.assert_array_equal(vf.aero_force(P, x, [0, 0, 0]), vf.drag_force(P, x))
    np.testing.assert_allclose(vf.aero_force(P, x, [0.5, 0, 0]), 0.0, atol=1e-20)
    g = vf.Gust(shape="one_minus_cos", amplitude=[1, 0, 0], t_start=0.1, duration=0.2)
    assert g.at(0.3)[0] == pytest.approx(1.0) and g.at(0.2)[0] == pytest.approx(0.5)
    np.testing.assert_allclose(vf.WindField(mean=[0, 1, 0], gust=g).at(0.3), [1, 1, 0])


def test_robust_adaptation_dead_zone_and_sigma_leakage():
    ctrl = vf.VcpController(P, G3)
    xi_in, xi_out = np.r_[5e-4, 0, 0, 0, 0, 0], np.r_[2e-3, 0, 0, 0, 0, 0]
    dz = vf.RobustAdaptation(kind="dead_zone", dead_zone=1e-3)
    assert dz.b_hat_dot(ctrl, 2e-4, 1e6, xi_in) == 0.0
    assert dz.b_hat_dot(ctrl, 2e-4, 1e6, xi_out) == ctrl.b_hat_dot(2e-4, 1e6)
    sg = vf.RobustAdaptation(kind="sigma", sigma=0.5, b_0=2e-4)
    assert sg.b_hat_dot(ctrl, 3e-4, 0.0, xi_out) == pytest.approx(-0.5e-4, rel=1e-12)
    assert repr(sg).startswith("RobustAdaptation(kind=AdaptationModification.sigma")


@pytest.mark.parametrize(
    "call, pattern",
    [
        (lambda: vf.FeasibilityOptions(dt=0.0), r"options.dt must be finite and > 0, got 0"),
        (lambda: vf.MocapParams(latency=-1.0), r"mocap.latency must be finite and >= 0, got -1"),
        (lambda: vf.GyroParams(rate=float("nan")), r"gyro.rate must be finite and > 0, got nan"),
        (lambda: vf.TurbulenceParams(length_scale=0.0), r"turbulence.length_scale must be finite and > 0"),
        (lambda: vf.Gust(shape="ramp"), r"shape must be one of 'none', 'step', 'one_minus_cos', got 'ramp'"),
        (lambda: vf.RobustAdaptation(kind="x"), r"kind must be one of 'none', 'dead_zone', 'sigma', 'e_mod'"),
        (
            lambda: vf.BlendedReference([0, 0, 0], -1.0, vf.SetPoint()),
            r"duration must be finite and > 0, got -1",
        ),
        (lambda: vf.feasible_lissajous_period(P, G3, vf.Lissajous(), LIMITS, 0.5), r"period_max must be"),
    ],
)
def test_bad_input_names_the_argument_and_the_rule(call, pattern):
    with pytest.raises(ValueError, match=pattern):
        call()


def test_feasibility_study_the_shaped_reference_is_flown_within_the_limits_and_clipping_is_not():
    from vcpflight.conditions import feasibility_study

    s = feasibility_study(3.0, t_final=4.0, check_dt=5e-4, rel_tol=5e-2)
    assert not s["paper_check"]["feasible"] and s["paper_check"]["thrust_min"] < 0.0
    assert s["period"]["check"]["feasible"] and s["period"]["value"] > 1.0
    assert s["shaped_check"]["feasible"]  # the blend from the initial VCP position, from the initial attitude
    shaped, clipped = s["runs"]["shaped"], s["runs"]["clipping"]
    assert shaped["success"] and shaped["upright"] and shaped["saturated_fraction"] < 0.02
    assert shaped["final_error"] < 1e-3 < clipped["final_error"]  # [m]
    assert clipped["saturated_fraction"] > 0.5
    # the CLF-QP (10 kHz) flies the shaped reference as clipping does, and on the paper's runs through
    qp_shaped, qp = s["runs"]["clf_qp_shaped"], s["runs"]["clf_qp"]
    assert qp_shaped["success"] and qp_shaped["upright"] and qp_shaped["final_error"] < 1e-3
    assert qp["success"] and qp["qp_infeasible_fraction"] > 0.1 and s["runs"]["clipping_sampled"]["success"]


def test_feasibility_command_writes_json_and_reports_bad_limits_in_one_line(tmp_path, capsys):
    from vcpflight.cli import main

    argv = ["feasibility", "--t-final", "2", "--check-dt", "1e-3", "--rel-tol", "0.1", "--out", str(tmp_path)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "paper's Lissajous: feasible=False" in out and (tmp_path / "feasibility.json").exists()
    assert main(["feasibility", "--thrust-min", "50", "--thrust-max", "40"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "thrust_min < thrust_max" in err[0]


def test_clipping_33_is_the_exact_box_constrained_least_squares_allocation_scipy():
    # A(R) u = R M u with M u = (gamma l tau_2 / I_yy, -gamma l tau_1 / I_xx, T): each body-frame
    # component of the demanded VCP acceleration w is made by one input alone, so
    # min ||A(R) u - w|| over the box separates by channel and its minimiser is the clip of
    # A^dagger(R) w. Checked against scipy.optimize.lsq_linear on random attitudes and demands.
    from scipy.optimize import lsq_linear

    tf = vf.VcpTransform(P, 3.0)
    rng = np.random.default_rng(14)
    for _ in range(50):
        q = rng.normal(size=4)
        R = vf.quat_to_rot(q / np.linalg.norm(q))
        w = rng.normal(scale=60.0, size=3)  # [m/s^2], often beyond the limits
        A = tf.A(R)[:, :3]  # tau_3 does not enter A (hat(r_w) e3 = 0)
        lo = [LIMITS.thrust_min, -LIMITS.torque_max, -LIMITS.torque_max]
        hi = [LIMITS.thrust_max, LIMITS.torque_max, LIMITS.torque_max]
        scale = np.array([1.0, 1e-6, 1e-6])  # columns in units of the bounds, for the solver's conditioning
        sol = lsq_linear(A * scale, w, bounds=(np.divide(lo, scale), np.divide(hi, scale)), tol=1e-12)
        clipped = LIMITS.apply(tf.A_pinv(R) @ w)[:3]
        np.testing.assert_allclose(clipped / scale, sol.x, rtol=1e-6, atol=1e-6)
        assert np.linalg.norm(A @ clipped - w) <= np.linalg.norm(A @ (sol.x * scale) - w) + 1e-9
