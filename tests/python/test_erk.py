"""SimulationOptions(method="erk"): ARKODE's explicit Runge-Kutta as the simulator's integrator."""

import numpy as np
import pytest

import vcpflight as vf


def paper_run(**kw):
    s = vf.PaperScenario.make(3.0)
    sim = vf.Simulator(
        s.plant, vf.VcpController(s.plant, s.gains), "adaptive", s.reference, vf.SimulationOptions(**kw)
    )
    return sim.run(s.x0, s.b_hat0)


def test_erk_is_a_method_by_name():
    assert vf.SimulationOptions(method="erk").method == vf.Method.erk
    assert vf.SimulationOptions(method="erk").method == "erk"
    assert vf.SimulationOptions().method == "adams"  # the default stays CVODE Adams


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_erk_run_counts_its_work_and_agrees_with_cvode(mode):
    kw = dict(t_final=0.5, rtol=1e-10, atol=1e-12, output_dt=0.01, mode=mode, sample_rate=1e4)
    cv = paper_run(method="adams", **kw)
    erk = paper_run(method="erk", **kw)
    assert cv.success and erk.success, erk.message
    assert erk.t.shape == cv.t.shape
    assert 0.0 < np.abs(erk.r - cv.r).max() < 1e-7  # [m]: another integration, the same trajectory
    assert np.abs(erk.b_hat - cv.b_hat).max() < 1e-10  # [N s/m]: 5e-7 of b_w = 2e-4 (seen 2e-11)
    st = erk.stats
    assert st["steps"] > 0
    assert st["rhs_evaluations"] > 6 * st["steps"]  # Dormand-Prince: 7 stages, first same as last
    assert st["nonlinear_iterations"] == 0 and st["jacobian_evaluations"] == 0  # explicit: no Newton
    if mode == "sampled":
        assert st["reinitialisations"] == cv.stats["reinitialisations"] == 4999
        assert st["steps"] >= 5000  # at least one step per sample


def test_erk_failure_names_arkodes_flag():
    res = paper_run(method="erk", t_final=0.5, output_dt=0.1, max_steps=5)
    assert not res.success
    assert res.flag_name == "ARK_TOO_MUCH_WORK"
    assert "ARKODE ERKStep stopped at t = " in res.message
