"""The Monte Carlo batch runner with plug-in controllers: a baseline or a Python vcpflight.Controller
closing the loop in BatchRunner, against the same runs through the Simulator, on 1 and 2 threads."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

import vcpflight as vf

OUTCOMES = vf.outcome_names()
SET_POINT = np.array([0.1, -0.2, 0.3])


def options(t_final: float) -> vf.SimulationOptions:
    # BatchRunner.default_options() with another t_final
    return vf.SimulationOptions(t_final=t_final, output_dt=0.01, rtol=1e-6, atol=1e-9)


def runner(controller, t_final: float = 3.0) -> vf.BatchRunner:
    return vf.BatchRunner(
        gains=vf.Gains.paper(k_c=0.0),
        controller=controller,
        set_point=SET_POINT,
        v_max=0.5,
        omega_max=5.0,
        seed=99,
        options=options(t_final),
    )


def hand_outcome(res, r_d: np.ndarray, crit: vf.OutcomeCriteria) -> tuple[str, float]:
    """The outcome and settle time of batch.hpp, from a Simulator result, with the CoM error as xi."""
    if not res.success:
        return "FAILED", math.nan
    tilt = np.arccos(np.clip(np.asarray(res.R)[:, 2, 2], -1.0, 1.0))
    above = np.nonzero(~(tilt < crit.settle_tilt))[0]
    first = 0 if above.size == 0 else above[-1] + 1
    settle = res.t[first] if first < len(res.t) else math.nan
    e = np.concatenate([np.asarray(res.r)[-1] - r_d, np.asarray(res.v)[-1]])
    still = (
        np.linalg.norm(e) < crit.xi_tol and np.linalg.norm(np.asarray(res.omega)[-1, :2]) < crit.omega_xy_tol
    )
    if still and tilt[-1] < crit.upright_tilt:
        return "UPRIGHT", settle
    if still and tilt[-1] > crit.inverted_tilt:
        return "INVERTED", settle
    return "NOT_SETTLED", settle


@pytest.mark.parametrize("make", [vf.GeometricController, vf.CascadeController])
def test_a_baseline_gives_the_simulators_outcome_and_settle_time_per_sample(make):
    b = runner(make(), t_final=4.0)
    assert b.kind == "plugin" and b.controller_name in ("geometric", "cascade")
    r_d = SET_POINT - np.array([0.0, 0.0, 0.036])
    np.testing.assert_allclose(b.regulated_com, r_d, rtol=0, atol=1e-15)
    cols = b.run_range(0, 5, threads=2)
    sim = vf.Simulator(vf.VehicleParams.robobee(), make(), vf.SetPoint(SET_POINT), options(4.0))
    outcomes = []
    for k in range(5):
        x0, z0, _ = b.initial_condition(k)
        assert z0 == 0.0
        res = sim.run(x0)
        outcome, settle = hand_outcome(res, r_d, b.criteria)
        assert OUTCOMES[cols["outcome"][k]] == outcome
        assert (math.isnan(settle) and math.isnan(cols["settle_time"][k])) or cols["settle_time"][k] == settle
        assert cols["steps"][k] == res.stats["steps"]
        outcomes.append(outcome)
    assert "UPRIGHT" in outcomes  # a comparison of only failures would test little


class PyGeometric(vf.Controller):
    """The geometric baseline from Python; records the threads that call it."""

    def __init__(self) -> None:
        self._c = vf.GeometricController()
        self.threads: set[int] = set()

    def control(self, t, x, ref, z):
        self.threads.add(threading.get_ident())
        return np.asarray(self._c.input(x, ref))


def test_one_and_two_threads_give_identical_tables_for_a_baseline_and_a_python_controller():
    for controller in (vf.CascadeController(), PyGeometric()):
        b = runner(controller, t_final=1.0)
        one, two = b.run_range(0, 4, threads=1), b.run_range(0, 4, threads=2)
        for name, col in one.items():
            if name in ("wall_time", "cpu_time"):
                continue
            if isinstance(col, list):
                assert col == two[name], name
            else:
                np.testing.assert_array_equal(col, two[name], err_msg=name)


def test_a_python_controller_runs_as_the_builtin_law_and_its_calls_come_from_every_worker_under_the_gil():
    py = PyGeometric()
    b_py, b_cpp = runner(py, t_final=2.0), runner(vf.GeometricController(), t_final=2.0)
    assert b_py.controller_name == "PyGeometric" and b_py.regulated_com is None
    assert "controller='PyGeometric'" in repr(b_py)
    a, c = b_py.run_range(0, 4, threads=2), b_cpp.run_range(0, 4, threads=2)
    # the same law (to rounding: Python's input() validates and converts): the same outcomes
    np.testing.assert_array_equal(a["outcome"], c["outcome"])
    np.testing.assert_allclose(a["tilt_final"], c["tilt_final"], rtol=0, atol=1e-9)
    # both worker threads called the Python controller (each taking the GIL for the call)
    assert len(py.threads) == 2
    # a Python controller's xi is the VCP's of `gains`, as for the VCP controllers
    x0, _, _ = b_py.initial_condition(0)
    xi0 = np.asarray(b_py.controller.xi(x0, vf.SetPoint(SET_POINT).at(0.0)))
    assert a["xi0"][0] == np.linalg.norm(xi0)


class Raising(vf.Controller):
    def control(self, t, x, ref, z):
        raise RuntimeError("boom from the controller")


def test_an_exception_in_a_python_controller_is_reraised_after_the_batch():
    b = runner(Raising(), t_final=0.5)
    with pytest.raises(RuntimeError, match="boom from the controller"):
        b.run_range(0, 3, threads=2)
    # nothing pending afterwards: a good controller's batch on another runner is not affected
    assert len(runner(vf.CascadeController(), t_final=0.2).run_range(0, 1)["outcome"]) == 1


def test_the_vcp_study_is_unchanged_by_the_plugin_arguments():
    vcp = vf.BatchRunner(kind="pfl", seed=3, options=options(1.0))
    assert vcp.kind == "pfl" and vcp.controller_name == "pfl" and vcp.regulated_com is None
    assert "controller=" not in repr(vcp)
    assert vf.BatchRunner(seed=3).kind == "adaptive"
    with pytest.raises(ValueError, match="needs a controller"):
        vf.BatchRunner(kind="plugin")
    with pytest.raises(ValueError, match="kind must be 'plugin' or None"):
        vf.BatchRunner(kind="pfl", controller=vf.GeometricController())
    with pytest.raises(TypeError, match="controller must be"):
        vf.BatchRunner(controller=3.0)
