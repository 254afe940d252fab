"""Section 7.2: the CVODE closed-loop simulator, through the bindings."""

import threading

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline
from scipy.signal import find_peaks

import vcpflight as vf

P = vf.VehicleParams()


def tilted(deg=45.0):
    return vf.State(r=[0, 0, 0.05], R=vf.axis_angle([1, 0, 0], np.radians(deg)))


def test_set_point_from_45_degrees_ends_upright_at_the_predicted_decay_rate():
    # docs/errata.md, E1: under (15) the attitude oscillation decays at b_w alpha / (2 m gamma)
    # (0.926 1/s for the RoboBee); with the printed (19) (no m) it would be 7.5e-5 1/s.
    c = vf.VcpController(P, vf.Gains.paper(0.0))
    sim = vf.Simulator(P, c, "pfl", vf.SetPoint([0, 0, 0.3]), vf.SimulationOptions(t_final=20.0))
    tr = sim.run(tilted())
    assert tr.success, tr.message
    tilt = np.degrees(tr.tilt)
    assert tilt[-1] < 0.01
    peaks, _ = find_peaks(tilt)
    sel = (tr.t[peaks] > 2.0) & (tr.t[peaks] < 12.0)
    rate = -np.polyfit(tr.t[peaks][sel], np.log(tilt[peaks][sel]), 1)[0]
    predicted = P.b_w * 3.0 / (2 * P.m * 4.0)
    assert rate == pytest.approx(predicted, rel=0.10)
    # the adaptive controller ends upright too
    sim_a = vf.Simulator(P, c, "adaptive", vf.SetPoint([0, 0, 0.3]), vf.SimulationOptions(t_final=20.0))
    tr_a = sim_a.run(tilted())
    assert tr_a.success and np.degrees(tr_a.tilt[-1]) < 0.01


def test_cvode_agrees_with_solve_ivp_on_the_lissajous_run():
    # The swinging body amplifies integration errors ~1e5-fold over 2 s (at rtol 1e-8 the
    # attitude is good to ~1e-3 only), so both integrators run at rtol 1e-12 here.
    s = vf.PaperScenario.make(3.0)
    opts = vf.SimulationOptions(t_final=2.0, output_dt=0.01, rtol=1e-12, atol=1e-14)
    sim = vf.Simulator(s.plant, vf.VcpController(s.plant, s.gains), "adaptive", s.reference, opts)
    res = sim.run(s.x0, s.b_hat0)
    assert res.success, res.message
    y0 = vf.Simulator.pack(s.x0, s.b_hat0)
    sol = solve_ivp(sim.rhs, (0.0, 2.0), y0, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=res.t)
    assert sol.success
    R_ivp = np.array([vf.quat_to_rot(q / np.linalg.norm(q)) for q in sol.y[3:7].T])
    assert np.abs(sol.y[0:3].T - res.r).max() < 1e-9  # [m]
    assert np.abs(sol.y[7:10].T - res.v).max() < 1e-7  # [m/s]
    assert np.abs(sol.y[10:13].T - res.omega).max() < 1e-4  # [rad/s], |omega| up to ~40
    assert np.abs(R_ivp - res.R).max() < 2e-6
    assert np.abs(sol.y[13] - res.b_hat).max() < 1e-11  # [N s/m], b_w = 2e-4


@pytest.mark.parametrize("k_c", [0.0, 3.0])
def test_outputs_stay_on_so3_and_b_hat_in_Ib(k_c):
    s = vf.PaperScenario.make(k_c)
    res = s.run()
    assert res.success, res.message
    R = res.R
    err = np.linalg.norm(np.einsum("nji,njk->nik", R, R) - np.eye(3), axis=(1, 2))
    assert err.max() < 1e-12
    assert np.abs(np.linalg.det(R) - 1).max() < 1e-12
    assert np.abs(res.quaternion_norm - 1).max() < 1e-6  # the integrated quaternion, before normalisation
    lo, hi = s.gains.I_b
    assert res.b_hat.min() >= lo and res.b_hat.max() <= hi
    assert len(res) == 10001 and res.t[-1] == 10.0


def test_sampled_10khz_stays_close_to_continuous():
    s = vf.PaperScenario.make(3.0)
    cont = s.run()
    sim = vf.Simulator(
        s.plant,
        vf.VcpController(s.plant, s.gains),
        "adaptive",
        s.reference,
        vf.SimulationOptions(mode="sampled", sample_rate=1e4),
    )
    samp = sim.run(s.x0, s.b_hat0)
    assert samp.success, samp.message
    assert samp.stats["reinitialisations"] == 99999
    gap = np.linalg.norm(samp.eta1 - cont.eta1, axis=1)
    assert gap.max() < 1e-3  # [m], over the whole 10 s
    assert samp.tracking_error[-1] < 1e-3
    lo, hi = s.gains.I_b
    assert samp.b_hat.min() >= lo and samp.b_hat.max() <= hi


def test_coarse_sampling_degrades_gracefully():
    s = vf.PaperScenario.make(3.0)
    errors = {}
    for rate in [1e4, 1e3, 100.0]:
        sim = vf.Simulator(
            s.plant,
            vf.VcpController(s.plant, s.gains),
            "adaptive",
            s.reference,
            vf.SimulationOptions(t_final=3.0, mode="sampled", sample_rate=rate),
        )
        res = sim.run(s.x0, s.b_hat0)
        errors[rate] = res
    assert errors[1e4].success and errors[1e3].success
    e4 = np.linalg.norm(errors[1e4].xi[-1, :3])
    e3 = np.linalg.norm(errors[1e3].xi[-1, :3])
    assert e4 < e3 < 0.05  # slower sampling tracks worse, but still tracks
    coarse = errors[100.0]
    assert not coarse.success  # 100 Hz is too slow for this reference: it diverges ...
    assert coarse.flag_name == "CV_ROOT_RETURN" and "diverged" in coarse.message
    assert len(coarse) > 10 and coarse.t_end < 3.0  # ... and returns what it computed


def test_a_failed_run_keeps_its_trajectory():
    # PFL with a drag model 0.4x the plant's diverges on the Lissajous run.
    s = vf.PaperScenario.make(3.0)
    wrong = vf.VcpController(P.replace(b_w=0.4 * P.b_w), s.gains)
    res = vf.Simulator(P, wrong, "pfl", s.reference).run(s.x0)
    assert not res.success
    assert res.message.startswith("the vehicle diverged at t = ")
    assert res.t[-1] == res.t_end < 10.0
    assert np.all(np.isfinite(res.r))
    # too much work: SUNDIALS' flag name
    res2 = vf.Simulator(
        P, wrong, "pfl", s.reference, vf.SimulationOptions(output_times=[0, 10], max_steps=50)
    ).run(s.x0)
    assert res2.flag_name == "CV_TOO_MUCH_WORK" and "CVODE stopped at t = " in res2.message


def test_bdf_and_adams_agree():
    s = vf.PaperScenario.make(3.0)
    kw = dict(t_final=1.0, rtol=1e-10, atol=1e-12, output_dt=0.01)
    runs = []
    for method in ["adams", "bdf"]:
        sim = vf.Simulator(
            s.plant,
            vf.VcpController(s.plant, s.gains),
            "adaptive",
            s.reference,
            vf.SimulationOptions(method=method, **kw),
        )
        runs.append(sim.run(s.x0, s.b_hat0))
    assert all(r.success for r in runs)
    assert np.abs(runs[0].r - runs[1].r).max() < 1e-7
    assert runs[1].stats["jacobian_evaluations"] > 0


def test_sampled_reference_matches_scipy_cubic_spline(rng):
    t = np.cumsum(rng.uniform(0.05, 0.2, 15))
    phi = rng.normal(size=(15, 3))
    ref = vf.SampledReference(t, phi)
    cs = CubicSpline(t, phi)  # not-a-knot
    for tt in rng.uniform(t[0], t[-1], 50):
        r = ref.at(tt)
        np.testing.assert_allclose(r.phi, cs(tt), atol=1e-12)
        np.testing.assert_allclose(r.phi_dot, cs(tt, 1), atol=1e-10)
        np.testing.assert_allclose(r.phi_ddot, cs(tt, 2), atol=1e-8)
    with pytest.raises(ValueError, match="strictly increasing"):
        vf.SampledReference([0, 1, 1], np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"phi must be a real array of shape \(n, 3\), got shape \(3, 2\)"):
        vf.SampledReference([0, 1, 2], np.zeros((3, 2)))


def test_a_sampled_reference_drives_the_simulator():
    t = np.linspace(0, 2, 41)
    phi = np.column_stack([0.05 * np.sin(t), 0.05 * np.cos(t) - 0.05, 0.2 + 0.0 * t])
    c = vf.VcpController(P, vf.Gains.paper(3.0))
    res = vf.Simulator(P, c, "pfl", vf.SampledReference(t, phi), vf.SimulationOptions(t_final=2.0)).run(
        tilted(10)
    )
    assert res.success
    np.testing.assert_allclose(res.phi[-1], phi[-1], atol=1e-12)


def test_lissajous_reference_is_eq35_to_37():
    L = vf.Lissajous()
    assert (L.r_d, L.a, L.b, L.period, L.z) == (0.1, 2.0, 3.0, 1.0, 0.3)
    assert L.delta == pytest.approx(np.pi / 2)
    for tt in [0.0, 0.123, 1.7]:
        r = L.at(tt)
        w = 2 * np.pi
        np.testing.assert_allclose(
            r.phi, [0.1 * np.cos(2 * w * tt + np.pi / 2), 0.1 * np.cos(3 * w * tt), 0.3], atol=1e-15
        )
    with pytest.raises(ValueError, match="lissajous.period must be finite and > 0"):
        vf.Lissajous(period=0.0)


def test_options_validation_messages():
    with pytest.raises(ValueError, match="options.t_final must be finite and > 0, got -1"):
        vf.SimulationOptions(t_final=-1)
    with pytest.raises(ValueError, match="options.output_times must be strictly increasing"):
        vf.SimulationOptions(output_times=[0.0, 0.2, 0.1])
    with pytest.raises(ValueError, match="mode must be one of 'continuous', 'sampled', got 'zoh'"):
        vf.SimulationOptions(mode="zoh")
    with pytest.raises(ValueError, match="options.sample_rate must be finite and > 0"):
        vf.SimulationOptions(sample_rate=0)
    for bad in (-1.0, 1e-310, float("inf")):  # CVODE inverts max_step; 1e-310 would overflow
        with pytest.raises(
            ValueError, match=r"options.max_step must be 0 \(no limit\) or finite and >= 1e-12 s"
        ):
            vf.SimulationOptions(max_step=bad)
    assert vf.SimulationOptions(max_step=1e-12).max_step == 1e-12
    with pytest.raises(
        ValueError, match=r"options.output_dt must give at most 10000000 outputs over t_final = 1e\+300 s"
    ):
        vf.SimulationOptions(t_final=1e300)
    assert len(vf.SimulationOptions(t_final=1e300, output_times=[0.0, 1.0]).output_times) == 2
    s = vf.PaperScenario.make(0.0)
    with pytest.raises(ValueError, match=r"b_hat0 must lie in I_b = \[8e-05, 0.0008\], got 0.001"):
        s.simulator().run(s.x0, 1e-3)
    with pytest.raises(TypeError, match="reference must be a SetPoint, Lissajous or SampledReference"):
        vf.Simulator(P, vf.VcpController(), "pfl", reference=[0, 0, 1])
    with pytest.raises(ValueError, match="kind must be one of 'pfl', 'adaptive', got 'lqr'"):
        vf.Simulator(P, vf.VcpController(), "lqr")


def test_runs_release_the_gil_and_are_thread_safe():
    s = vf.PaperScenario.make(3.0)
    sim = s.simulator()
    serial = sim.run(s.x0, s.b_hat0)
    out = [None, None]

    def work(i):
        out[i] = sim.run(s.x0, s.b_hat0)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for r in out:
        np.testing.assert_array_equal(r.r, serial.r)  # bit-identical


def test_trajectory_npz_round_trip(tmp_path):
    s = vf.PaperScenario.make(0.0)
    tr = s.run().with_meta({"k_c": 0.0, "note": "test"})
    path = tr.save_npz(tmp_path / "run.npz")
    back = vf.SimulationResult.load_npz(path)
    np.testing.assert_array_equal(back.R, tr.R)
    np.testing.assert_array_equal(back.b_hat, tr.b_hat)
    assert back.meta == tr.meta and back.success and back.stats["steps"] == tr.stats["steps"]
    assert tr.at(0.5, "b_hat") == pytest.approx(tr.b_hat[500])


def test_input_limits_clip_what_reaches_the_plant():
    lim = vf.InputLimits.authors_code()
    assert (lim.thrust_min, lim.thrust_max, lim.torque_max) == (0.0, 40.0, 2e-6) and lim.active
    assert not vf.InputLimits().active
    np.testing.assert_array_equal(lim.apply([50.0, 3e-6, -3e-6, 1.0]), [40.0, 2e-6, -2e-6, 1.0])
    s = vf.PaperScenario.make(3.0)
    sim = vf.Simulator(
        s.plant,
        vf.VcpController(s.plant, s.gains),
        "adaptive",
        s.reference,
        vf.SimulationOptions(t_final=2.0, limits=lim),
    )
    res = sim.run(s.x0, s.b_hat0)
    assert res.success
    assert res.u[:, 0].min() >= 0.0 and res.u[:, 0].max() <= 40.0
    assert np.abs(res.u[:, 1:3]).max() <= 2e-6
    # the limits bind on this reference (the unlimited run asks for up to ~200 m/s^2)
    assert np.isclose(res.u[:, 0].max(), 40.0) and np.isclose(res.u[:, 0].min(), 0.0)
    with pytest.raises(ValueError, match="thrust_min < thrust_max"):
        vf.InputLimits(thrust_min=5.0, thrust_max=1.0)
    with pytest.raises(ValueError, match="options.limits.torque_max must be > 0"):
        vf.InputLimits(torque_max=0.0)
    assert vf.SimulationOptions(limits=lim).replace(rtol=1e-6).limits.thrust_max == 40.0


def test_1000_s_of_hover_stays_on_so3_with_b_hat_in_Ib():
    g = vf.Gains.paper(3.0)
    c = vf.VcpController(P, g)
    sim = vf.Simulator(
        P, c, "adaptive", vf.SetPoint([0.0, 0.0, 0.3]), vf.SimulationOptions(t_final=1000.0, output_dt=1.0)
    )
    x0 = vf.State(r=[0.01, -0.02, 0.3 - 4 * P.l], R=vf.axis_angle([0.3, 1, 0], 0.2), omega=[0.5, -0.3, 1.0])
    res = sim.run(x0, g.b_lower)
    assert res.success, res.message
    assert len(res) == 1001
    R = res.R
    err = np.linalg.norm(np.einsum("nji,njk->nik", R, R) - np.eye(3), axis=(1, 2))
    assert err.max() < 1e-12
    assert np.abs(res.quaternion_norm - 1).max() < 1e-8  # the integrated quaternion, before normalisation
    assert res.b_hat.min() >= g.b_lower and res.b_hat.max() <= g.b_upper
    assert np.linalg.norm(res.xi[-1, :3]) < 1e-9  # the VCP sits on the set point
    assert np.degrees(vf.tilt_angle(R[-1])) < 1e-6


@pytest.mark.parametrize("method", ["adams", "bdf"])
def test_a_non_finite_right_hand_side_is_reported_with_what_was_computed(method):
    # A finite but absurd spin overflows the gyroscopic term: the right-hand side refuses the
    # non-finite derivative, CVODE stops with its flag, and the result keeps the initial output.
    c = vf.VcpController(P, vf.Gains.paper(3.0))
    opts = vf.SimulationOptions(t_final=1.0, divergence_limit=float("inf"), method=method)
    res = vf.Simulator(P, c, "pfl", vf.SetPoint(), opts).run(vf.State(omega=[1e160, 1e160, 0.0]))
    assert not res.success
    assert res.flag_name == "CV_RHSFUNC_FAIL" and res.flag < 0
    assert (
        res.message
        == "CVODE stopped at t = 0 with CV_RHSFUNC_FAIL: the right-hand side became non-finite at t = 0"
    )
    assert len(res) == 1 and res.t[0] == 0.0


def test_too_much_work_keeps_the_trajectory_up_to_the_stop():
    # PFL with a wrong drag model and no divergence limit: the state grows until CVODE runs out
    # of steps; what it computed until then is returned.
    s = vf.PaperScenario.make(3.0)
    wrong = vf.VcpController(P.replace(b_w=0.4 * P.b_w), s.gains)
    opts = vf.SimulationOptions(t_final=3.0, divergence_limit=float("inf"), max_steps=20000)
    res = vf.Simulator(P, wrong, "pfl", s.reference, opts).run(s.x0)
    assert not res.success and res.flag_name == "CV_TOO_MUCH_WORK"
    assert len(res) > 500 and res.t_end < 3.0 and res.t[-1] == res.t_end
    assert np.all(np.isfinite(res.r)) and np.abs(res.omega[-1]).max() > 1e4


def test_recorded_V_and_xi_are_eq23_at_the_outputs():
    s = vf.PaperScenario.make(3.0)
    res = vf.Simulator(
        s.plant,
        vf.VcpController(s.plant, s.gains),
        "adaptive",
        s.reference,
        vf.SimulationOptions(t_final=1.0, output_dt=0.1),
    ).run(s.x0, s.b_hat0)
    c = vf.VcpController(s.plant, s.gains)
    for i in range(len(res)):
        x = vf.State(r=res.r[i], R=res.R[i], v=res.v[i], omega=res.omega[i])
        ref = vf.Reference(phi=res.phi[i], phi_dot=res.phi_dot[i], phi_ddot=res.phi_ddot[i])
        assert res.V[i] == pytest.approx(vf.analysis.lyapunov_V(c, x, ref), rel=1e-13)
        np.testing.assert_allclose(res.xi[i], c.xi(x, ref), rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(res.phi[i], s.reference.at(res.t[i]).phi, atol=1e-15)
