"""Flight conditions inside the simulation loop from Python (issue 14): WindOptions and
SensingOptions in SimulationOptions, Simulator.run(seed=...), the recorded estimate and wind in
SimulationResult. Short runs; the C++ suite (test_flight_conditions.cpp) holds the
statistics and the bit-for-bit pins."""

import pickle

import numpy as np
import pytest

import vcpflight as vf

P = vf.VehicleParams()
GAINS = vf.Gains.paper(k_c=0.0)
CTRL = vf.VcpController(P, GAINS)


def hover_x0():
    """At rest, upright, with the VCP at the origin set point."""
    return vf.State(r=-np.asarray(CTRL.xi(vf.State()))[:3])


def sampled(**kw):
    base = dict(t_final=0.2, output_dt=1e-3, mode="sampled", sample_rate=1000.0, rtol=1e-9, atol=1e-12)
    base.update(kw)
    return vf.SimulationOptions(**base)


def test_options_are_keyword_built_printed_and_pickled_whole():
    wind = vf.WindOptions(
        field=vf.WindField(mean=[0.5, 0, 0], gust=vf.Gust(shape="step", amplitude=[0, 0.2, 0], t_start=0.1)),
        turbulence=vf.TurbulenceParams(sigma=[0.1, 0.1, 0.05], length_scale=0.2),
        seed=4,
    )
    sensing = vf.SensingOptions(enabled=True, mocap=vf.MocapParams(latency=2e-3), estimator=False, seed=9)
    adapt = vf.RobustAdaptation(kind="dead_zone", dead_zone=2e-3)
    opts = sampled(wind=wind, sensing=sensing, adaptation=adapt)
    assert wind.active() and wind.turbulent() and "WindOptions(" in repr(wind)
    assert "SensingOptions(enabled=True" in repr(sensing)
    assert "wind=WindOptions(" in repr(opts) and "sensing=SensingOptions(enabled=True" in repr(opts)
    back = pickle.loads(pickle.dumps(opts))
    assert back.wind.seed == 4 and back.wind.field.gust.shape == "step"
    np.testing.assert_array_equal(back.wind.turbulence.sigma, [0.1, 0.1, 0.05])
    assert back.sensing.mocap.latency == 2e-3 and back.sensing.estimator is False and back.sensing.seed == 9
    assert back.adaptation.kind == "dead_zone" and back.adaptation.dead_zone == 2e-3
    assert repr(back) == repr(opts)
    assert not vf.WindOptions().active() and not vf.SensingOptions().enabled
    assert opts.replace(sensing=vf.SensingOptions()).sensing.enabled is False


def test_sensing_and_turbulence_in_continuous_mode_are_refused_with_the_option_named():
    with pytest.raises(ValueError, match="options.sensing.enabled needs options.mode = sampled"):
        vf.SimulationOptions(sensing=vf.SensingOptions(enabled=True))
    with pytest.raises(ValueError, match="options.wind.turbulence.sigma > 0 needs options.mode = sampled"):
        vf.SimulationOptions(wind=vf.WindOptions(turbulence=vf.TurbulenceParams(sigma=[0.1, 0, 0])))
    with pytest.raises(
        ValueError,
        match="options.adaptation.kind other than none needs .* got options.adaptation.kind = sigma with mode = continuous",
    ):
        vf.SimulationOptions(adaptation=vf.RobustAdaptation(kind="sigma"))


def test_seed_makes_noisy_windy_runs_reproducible_and_the_trajectory_carries_estimate_and_wind(tmp_path):
    opts = sampled(
        sensing=vf.SensingOptions(enabled=True),
        wind=vf.WindOptions(
            field=vf.WindField(mean=[0.3, 0, 0]), turbulence=vf.TurbulenceParams(sigma=[0.2, 0.2, 0.1])
        ),
    )
    sim = vf.Simulator(P, CTRL, "pfl", None, opts)
    x0 = hover_x0()
    a, b, c = sim.run(x0, seed=1), sim.run(x0, seed=1), sim.run(x0, seed=2)
    assert a.success and c.success
    np.testing.assert_array_equal(a.r, b.r)
    np.testing.assert_array_equal(a.r_est, b.r_est)
    assert not np.array_equal(a.r, c.r)
    n = len(a.t)
    traj = a
    assert traj.r_est.shape == (n, 3) and traj.R_est.shape == (n, 3, 3)
    assert traj.v_est.shape == (n, 3) and traj.omega_est.shape == (n, 3) and traj.wind.shape == (n, 3)
    # the wind is the mean plus the turbulence seeded by sample_seed(seed, 2), sampled at the
    # controller rate; output i holds sample i - 1 (recorded before the sample's update)
    turb = vf.Turbulence(opts.wind.turbulence, 1e-3, vf.sample_seed(1, 2)).series(n)
    expected = np.array([0.3, 0, 0]) + turb[np.maximum(np.arange(n) - 1, 0)]
    np.testing.assert_allclose(traj.wind, expected, rtol=0, atol=1e-15)
    # the estimate is near the truth (sub-millimetre mocap, a converged filter)
    assert np.abs(traj.r_est[n // 2 :] - traj.r[n // 2 :]).max() < 2e-3
    back = vf.SimulationResult.load_npz(traj.save_npz(tmp_path / "run.npz"))
    np.testing.assert_array_equal(back.R_est, traj.R_est)
    np.testing.assert_array_equal(back.wind, traj.wind)


def test_without_conditions_the_new_arrays_are_empty():
    res = vf.Simulator(P, CTRL, "pfl", None, sampled(t_final=0.01)).run(hover_x0())
    traj = res
    assert traj.r_est.shape == (0, 3) and traj.R_est.shape == (0, 3, 3) and traj.wind.shape == (0, 3)
    assert res.omega_est.shape == (0, 3) and res.v_est.shape == (0, 3)


def test_constant_wind_hover_tilt_matches_the_force_balance():
    # at rest in wind w the drag b_w w is balanced by the thrust: R e3 || g e3 - b_w w / m
    w = np.array([0.0, 0.1, 0.0])
    opts = vf.SimulationOptions(
        t_final=14.0, output_dt=0.5, rtol=1e-9, atol=1e-12, wind=vf.WindOptions(field=vf.WindField(mean=w))
    )
    res = vf.Simulator(P, CTRL, "pfl", None, opts).run(hover_x0())
    assert res.success
    axis = np.array([0, 0, P.g]) - P.b_w * w / P.m
    np.testing.assert_allclose(res.R[-1][:, 2], axis / np.linalg.norm(axis), atol=1e-5)
    assert np.linalg.norm(res.v[-1]) < 1e-5
    np.testing.assert_allclose(res.wind[-1], w)
