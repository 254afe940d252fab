"""Named scenarios, the general Lissajous curve and the authors' logged runs (alpha sweep).

The logged values below are read from the files the paper's authors published with their
simulation code (github.com/pathyun/robobee, commit 5b4b6b6, written by
IEEETAC_robobee_drag_control_FL_tracking.py with Drake's fixed-step RK3, h = 0.01 s; the
files hold one sample per step, the first sample repeated): CoM x, y [m] from
x/yalpha{1,3_..._modified,5,10}_2to3.out, roll/pitch/yaw [rad] from roll3/pitch3/yaw3_2to3.out,
u1 [m/s^2] and u2..u4 [mg m^2/s^2 = uN m] from u1..u4_alpha3_2to3.out, at t = 1, 2, 5, 10, 13 s.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import vcpflight as vf
from vcpflight.cli import main
from vcpflight.experiments.alpha_sweep import (
    rk3_fixed_step,
    roll_pitch_yaw,
    run_alpha_sweep,
    sweep_scenario,
)

LOG_TIMES = (1.0, 2.0, 5.0, 10.0, 13.0)
# CoM (x, y) of the authors' logs per alpha (r_d = 0.1 m; 0.1 m - 1.2 l for alpha = 3)
LOGGED_COM = {
    1.1: (
        [0.096472216, 0.1064222648, 0.1079686534, 0.1074514028, 0.1074754467],
        [-0.1015224137, 0.08695430985, 0.08981396414, -0.08843382763, -0.08843461706],
    ),
    3.0: (
        [0.09636075519, 0.1019981011, 0.1032782637, 0.1035143925, 0.1035140136],
        [-0.09573609906, 0.07959234555, 0.08384396057, -0.08100427917, -0.08100642857],
    ),
    5.0: (
        [0.0965689192, 0.1237896253, 0.1241457018, 0.1240454312, 0.1240466521],
        [-0.1022831839, 0.09030666258, 0.09797129117, -0.09181690789, -0.09181701604],
    ),
    10.0: (
        [0.1544095676, 0.14082307, 0.1497033902, 0.1498187539, 0.1498194722],
        [-0.1281813467, 0.1031193523, 0.1074291303, -0.09631472096, -0.096313584],
    ),
}
# alpha = 3 with r_d = 0.1 m: roll, pitch, yaw [rad] and u1 [m/s^2], u2..u4 [uN m]
LOGGED_RPY = [
    [-0.7536673389, -0.2053215696, -0.3619010138, -0.4421473656, -0.4455110252],
    [-0.08070474431, -0.4619048024, -0.355073369, 0.1832229033, 0.1745708686],
    [1.209583449, 0.6648347961, 1.261193565, 1.674450232, 1.655842109],
]
LOGGED_U = [
    [10.95008126, 11.25348389, 10.8161989, 10.68214717, 10.68216662],
    [0.1557841339, 0.5464297306, 0.2592225051, 0.03867885169, 0.04754834051],
    [-0.1291126956, -0.0681850213, -0.3077605613, -0.4329479024, -0.4320913197],
    [0.000418197644, 1.776493608e-05, -0.0001166832355, 8.62301246e-05, 7.864312284e-05],
]
# u1_alpha1_2to3.out and u1_alpha10_2to3.out are the same file: the alpha = 10 thrust
LOGGED_U1_ALPHA10 = [10.34343184, 11.51617343, 11.18097276, 11.13919531, 11.13921127]


def _idx(t: np.ndarray, times=LOG_TIMES) -> list[int]:
    return [int(np.argmin(np.abs(t - s))) for s in times]


# --- the general Lissajous curve --------------------------------------------------------
def test_general_lissajous_reduces_to_eq35_37_exactly():
    L = vf.Lissajous()
    G = vf.Lissajous.general(
        amplitude=[0.1, 0.1, 0.0], multiple=[2.0, 3.0, 0.0], phase=[math.pi / 2, 0.0, 0.0], centre=[0, 0, 0.3]
    )
    assert L.is_paper_form and G.is_paper_form and repr(G) == repr(L)
    assert (L.r_d, L.a, L.b, L.period, L.delta, L.x0, L.y0, L.z) == (
        0.1,
        2.0,
        3.0,
        1.0,
        math.pi / 2,
        0.0,
        0.0,
        0.3,
    )
    w = 2 * math.pi
    for t in np.linspace(-1.0, 10.0, 97):
        r = L.at(t)
        assert np.array_equal(G.at(t).phi, r.phi) and np.array_equal(G.at(t).phi_ddot, r.phi_ddot)
        # (35)-(37) written out
        assert r.phi[0] == 0.1 * math.cos(2 * w * t + math.pi / 2)
        assert r.phi[1] == 0.1 * math.cos(3 * w * t)
        assert r.phi[2] == 0.3
        assert r.phi_dot[1] == -0.1 * 3 * w * math.sin(3 * w * t)
    P = vf.Lissajous(r_d=0.05, a=1.0, b=-2.0, period=2.0, delta=0.1, x0=1.0, y0=2.0, z=3.0)
    assert list(P.amplitude) == [0.05, 0.05, 0.0] and list(P.centre) == [1.0, 2.0, 3.0]
    assert repr(pickle.loads(pickle.dumps(P))) == repr(P)


def test_general_lissajous_derivatives_match_finite_differences():
    L = vf.Lissajous.general(
        amplitude=[0.1, 0.05, 0.02],
        multiple=[3.0, 2.0, 0.5],
        phase=[0.0, -math.pi / 2, 1.0],
        centre=[0.01, -0.02, 0.309],
        period=3.0,
    )
    assert not L.is_paper_form
    h = 1e-4
    for t in np.linspace(0.0, 13.0, 23):
        d1 = (8 * (L.at(t + h).phi - L.at(t - h).phi) - (L.at(t + 2 * h).phi - L.at(t - 2 * h).phi)) / (
            12 * h
        )
        d2 = (
            8 * (L.at(t + h).phi_dot - L.at(t - h).phi_dot)
            - (L.at(t + 2 * h).phi_dot - L.at(t - 2 * h).phi_dot)
        ) / (12 * h)
        np.testing.assert_allclose(d1, L.at(t).phi_dot, rtol=0, atol=1e-10)
        np.testing.assert_allclose(d2, L.at(t).phi_ddot, rtol=0, atol=1e-8)
    with pytest.raises(ValueError, match="not of the form \\(35\\)-\\(37\\)"):
        _ = L.r_d
    assert repr(pickle.loads(pickle.dumps(L))) == repr(L)


def test_general_lissajous_rejects_bad_input_naming_it():
    with pytest.raises(
        ValueError, match="lissajous.amplitude must be >= 0 on every axis, got \\[0.1, -1, 0\\]"
    ):
        vf.Lissajous.general(amplitude=[0.1, -1.0, 0.0], multiple=[1, 1, 0])
    with pytest.raises(ValueError, match="lissajous.period"):
        vf.Lissajous.general(amplitude=[0.1, 0.1, 0.0], multiple=[1, 1, 0], period=0.0)
    with pytest.raises(ValueError, match="lissajous.phase"):
        vf.Lissajous.general(amplitude=[0.1, 0.1, 0.0], multiple=[1, 1, 0], phase=[0, math.nan, 0])


# --- named scenarios ----------------------------------------------------------------------
def test_scenario_paper_is_the_printed_section_7_2():
    s = vf.Scenario.named("paper", k_c=3.0)
    p = vf.PaperScenario.make(3.0)
    assert s.name == "paper" and s.kind == "adaptive" and s.plant.g == 9.81
    assert repr(s.gains) == repr(p.gains) and repr(s.reference) == repr(p.reference) and s.b_hat0 == p.b_hat0
    assert repr(s).startswith("Scenario(name='paper', kind='adaptive', alpha=3, k_c=3, g=9.81, t_final=10")
    assert vf.Scenario.names() == ["paper", "authors-logged"]


@pytest.mark.parametrize("alpha", [1.1, 3.0, 5.0, 10.0])
def test_authors_logged_gains_and_reference_pinned_to_their_code(alpha):
    # IEEETAC_robobee_drag_control_FL_tracking.py: Q = diag(4e2 I, 1e2 I), Rout = I, k_yaw = Izz,
    # g = 9.80, ratio_rw = alpha, duration 13, r0 = (0, 0, 0.05), 45 deg about x, at rest;
    # x_f = radius sin(w t + pi/2), y_f = radius sin((2/3) w t), w = 2 pi, z = 0.30 + rw_l
    s = vf.Scenario.authors_logged(alpha)
    assert s.name == "authors-logged" and s.kind == "pfl"
    assert s.gains.alpha == alpha and s.gains.k_c == 0.0 and s.gains.k_w == 0.45e-9
    np.testing.assert_array_equal(s.gains.Q_c, np.diag([400.0] * 3 + [100.0] * 3))
    np.testing.assert_array_equal(s.gains.R_c, np.eye(3))
    assert s.plant.g == s.model.g == vf.Scenario.authors_gravity == 9.80
    assert s.simulator().plant.g == s.simulator().controller.params.g == 9.80
    assert s.options.t_final == 13.0 and s.options.output_dt == 0.01
    np.testing.assert_array_equal(s.x0.r, [0.0, 0.0, 0.05])
    np.testing.assert_allclose(s.x0.R, vf.axis_angle([1, 0, 0], math.pi / 4), atol=1e-15)
    radius = 0.1 - 1.2 * 9e-3 if alpha == 3.0 else 0.1
    assert vf.Scenario.authors_com_log_r_d(alpha) == pytest.approx(radius, abs=1e-17)
    for t in np.linspace(0.0, 13.0, 41):
        ref = s.reference.at(t)
        assert ref.phi[0] == pytest.approx(radius * math.sin(2 * math.pi * t + math.pi / 2), abs=1e-15)
        assert ref.phi[1] == pytest.approx(radius * math.sin(2 * math.pi * (2 / 3) * t), abs=1e-15)
        assert ref.phi[2] == 0.30 + 9e-3
    assert vf.Scenario.authors_logged(alpha, r_d=0.1).reference.amplitude[0] == 0.1


def test_scenario_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="scenario must be one of 'paper', 'authors-logged', got 'printed'"):
        vf.Scenario.named("printed")
    with pytest.raises(ValueError, match="alpha must be finite and > 0, got -1"):
        vf.Scenario.authors_logged(-1.0)
    with pytest.raises(ValueError, match="r_d must be finite and >= 0"):
        vf.Scenario.authors_logged(3.0, r_d=-0.1)
    s = vf.Scenario.authors_logged(3.0)
    with pytest.raises(ValueError, match="scenario.kind must be one of 'pfl', 'adaptive', got 'lqr'"):
        s.kind = "lqr"


# --- the authors' logged runs ---------------------------------------------------------
def test_roll_pitch_yaw_is_drakes_xyz_convention():
    rng = np.random.default_rng(3)
    for _ in range(20):
        roll, yaw = rng.uniform(-math.pi, math.pi, 2)
        pitch = rng.uniform(-1.5, 1.5)
        R = vf.axis_angle([0, 0, 1], yaw) @ vf.axis_angle([0, 1, 0], pitch) @ vf.axis_angle([1, 0, 0], roll)
        np.testing.assert_allclose(roll_pitch_yaw(R), [roll, pitch, yaw], atol=1e-12)
    # the authors' roll3 log starts at pi/4 (45 degrees about x)
    assert roll_pitch_yaw(vf.axis_angle([1, 0, 0], math.pi / 4))[0] == pytest.approx(
        0.7853981633974483900, abs=1e-15
    )


def test_authors_logged_fixed_step_rk3_reproduces_their_logs():
    # Drake's RK3 with h = 0.01 s on the same model and controller gives the authors' logged
    # CoM to 1e-6 m over 13 s for every alpha (measured: <= 3.6e-7 m), and for alpha = 3 with
    # r_d = 0.1 m their attitude to 1e-5 rad (4.2e-6) and inputs to 1e-4 m/s^2 and 1e-5 uN m.
    runs = run_alpha_sweep(integrator="rk3")
    for alpha, (x, y) in LOGGED_COM.items():
        traj = runs[alpha]
        i = _idx(traj.t)
        np.testing.assert_allclose(traj.r[i, 0], x, rtol=0, atol=1e-6, err_msg=f"alpha = {alpha}")
        np.testing.assert_allclose(traj.r[i, 1], y, rtol=0, atol=1e-6, err_msg=f"alpha = {alpha}")
    np.testing.assert_allclose(runs[10.0].u[_idx(runs[10.0].t), 0], LOGGED_U1_ALPHA10, rtol=0, atol=1e-4)
    s = sweep_scenario(3.0, "authors", r_d=0.1)
    traj = rk3_fixed_step(s.simulator(), s.x0, s.b_hat0, 0.01, 13.0)
    i = _idx(traj.t)
    np.testing.assert_allclose(roll_pitch_yaw(traj.R)[i].T, LOGGED_RPY, rtol=0, atol=1e-5)
    np.testing.assert_allclose(traj.u[i, 0], LOGGED_U[0], rtol=0, atol=1e-4)
    np.testing.assert_allclose(traj.u[i, 1:].T * 1e6, LOGGED_U[1:], rtol=0, atol=1e-5)


def test_authors_logged_cvode_run_stays_upright_and_tracks():
    # CVODE (rtol 1e-8) on the same runs: from 2 s on the body stays within 45 degrees of
    # upright (measured 32-41 degrees), the thrust stays in [4, 30] m/s^2 throughout (measured
    # 5.1 ... 26.9; the printed run needs -37 ... 182), the VCP is on the curve to 1e-6 m over
    # the last 2 s (measured 1e-9; the fixed 0.01 s RK3 step: 1.8e-6), and the CoM, what the
    # authors plotted, is within 0.5 mm of their logs (measured 0.26 mm, the fixed step's own
    # error: their plots cannot tell the two apart).
    runs = run_alpha_sweep(integrator="cvode")
    for alpha, (x, y) in LOGGED_COM.items():
        traj = runs[alpha]
        assert traj.success, traj.message
        assert np.degrees(traj.tilt[traj.t >= 2.0]).max() < 45.0
        assert 4.0 < traj.u[:, 0].min() and traj.u[:, 0].max() < 30.0
        assert traj.tracking_error[traj.t >= 11.0].max() < 1e-6
        i = _idx(traj.t)
        assert np.abs(traj.r[i, 0] - x).max() < 5e-4 and np.abs(traj.r[i, 1] - y).max() < 5e-4


def test_printed_reference_with_the_authors_controller_swings_the_body():
    # the same controller on the printed curve (T_period = 1 s): its 2 and 3 Hz components sit
    # near the virtual pendulum's natural frequency and the body tilts far more than on the
    # authors' curve (3 s of simulated time are enough to see it)
    printed = run_alpha_sweep([3.0], "paper", t_final=3.0)[3.0]
    authors = run_alpha_sweep([3.0], "authors", t_final=3.0)[3.0]
    late = printed.t >= 2.0
    assert np.degrees(printed.tilt[late]).max() > 2 * np.degrees(authors.tilt[late]).max()


def test_alpha_sweep_command_writes_figures_and_summary(tmp_path, capsys):
    import json

    out = tmp_path / "sweep"
    assert (
        main(
            [
                "alpha-sweep",
                "--out",
                str(out),
                "--alpha",
                "3",
                "10",
                "--t-final",
                "1",
                "--reference",
                "authors",
            ]
        )
        == 0
    )
    assert "authors" in capsys.readouterr().out
    for fig in ("com", "attitude", "inputs"):
        assert (out / f"alpha_sweep_{fig}_authors.png").stat().st_size > 0
        assert (out / f"alpha_sweep_{fig}_authors.pdf").stat().st_size > 0
    rows = json.loads((out / "summary.json").read_text())
    assert {(r["reference"], r["alpha"]) for r in rows} == {
        ("authors", 3.0),
        ("authors", 10.0),
        ("authors (attitude and input figures)", 3.0),
    }
    assert (
        main(
            [
                "alpha-sweep",
                "--out",
                str(tmp_path / "p"),
                "--alpha",
                "1.1",
                "--t-final",
                "0.5",
                "--reference",
                "paper",
                "--no-plots",
                "--no-rk3",
            ]
        )
        == 0
    )
    assert [r["alpha"] for r in json.loads((tmp_path / "p" / "summary.json").read_text())] == [1.1]
    assert all("rk3_max_com_difference_m" in r for r in rows if "figures" not in r["reference"])
    assert (out / "trajectory_authors_focus.npz").exists()
    assert vf.SimulationResult.load_npz(out / "trajectory_authors_alpha3.npz").t[-1] == pytest.approx(1.0)
    out2 = tmp_path / "one"
    assert (
        main(["lissajous", "--scenario", "authors-logged", "--alpha", "5", "--out", str(out2), "--no-plots"])
        == 0
    )
    assert [r["alpha"] for r in json.loads((out2 / "summary.json").read_text())] == [5.0]


def test_alpha_sweep_command_rejects_bad_input_in_one_line(capsys):
    with pytest.raises(SystemExit):
        main(["alpha-sweep", "--alpha", "-1"])
    assert "must be > 0, got -1" in capsys.readouterr().err
    with pytest.raises(ValueError, match="integrator must be one of"):
        run_alpha_sweep([3.0], integrator="euler")
    with pytest.raises(ValueError, match="reference must be one of"):
        sweep_scenario(3.0, "printed")
    s = vf.Scenario.authors_logged(3.0)
    with pytest.raises(ValueError, match="t_final / h must be a whole number"):
        rk3_fixed_step(s.simulator(), s.x0, s.b_hat0, 0.03, 1.0)
