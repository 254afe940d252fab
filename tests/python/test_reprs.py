"""The __repr__ of the types without a field list (controllers, the state, sensors, filters,
turbulence), composed in the bindings from Python's repr of each part (the C++ library
prints no Python): the evaluable ones evaluate to an equal object, the others show their parts."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vcpflight as vf

# what an evaluable repr needs besides the classes
NAMESPACE = {**{n: getattr(vf, n) for n in vf.__all__}, "inf": math.inf, "nan": math.nan}


def evaluated(obj):
    text = repr(obj)
    assert text.startswith(type(obj).__name__ + "(") and " at 0x" not in text
    return eval(text, NAMESPACE)  # noqa: S307 (the test's own repr)


def test_state_repr_is_python_lists_and_evaluates_to_the_same_state():
    x = vf.State(r=[1, 2, 3], R=vf.axis_angle([0, 0, 1], 0.3), v=[0.5, 0, -1e-9], omega=[0, 2.5, 0])
    back = evaluated(x)
    for name in ("r", "R", "v", "omega"):
        np.testing.assert_array_equal(getattr(back, name), getattr(x, name), err_msg=name)
    assert repr(vf.State()) == (
        "State(r=[0.0, 0.0, 0.0], R=[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], "
        "v=[0.0, 0.0, 0.0], omega=[0.0, 0.0, 0.0])"
    )


@pytest.mark.parametrize(
    "controller",
    [
        vf.GeometricController(vf.VehicleParams.fuller2014(), vf.GeometricGains(k_x=25.0, k_v=10.0)),
        vf.CascadeController(vf.VehicleParams(torque_bias=[1e-8, 0, 0]), vf.CascadeGains(max_tilt=0.3)),
        vf.AdaptiveCascadeController(z0=[1e-8, -2e-8, 0.1]),
    ],
    ids=lambda c: type(c).__name__,
)
def test_baseline_controller_repr_evaluates_to_the_same_controller(controller):
    back = evaluated(controller)
    assert back.params == controller.params and back.gains == controller.gains
    x = vf.State(r=[0.01, -0.02, 0.25], R=vf.axis_angle([1, 1, 0], 0.2), omega=[0.3, 0, 0.1])
    ref = vf.Reference(phi=[0.0, 0.0, 0.3])
    np.testing.assert_array_equal(back.input(x, ref), controller.input(x, ref))
    if isinstance(controller, vf.AdaptiveCascadeController):
        np.testing.assert_array_equal(back.initial_estimates, controller.initial_estimates)
    assert repr(controller) == (
        f"{type(controller).__name__}(model={controller.params!r}, gains={controller.gains!r}"
        + (
            f", z0={controller.initial_estimates.tolist()!r})"
            if hasattr(controller, "initial_estimates")
            else ")"
        )
    )


def test_vcp_transform_repr_evaluates_to_the_same_transform():
    t = vf.VcpTransform(vf.VehicleParams.fuller2014(), 1.1)
    back = evaluated(t)
    assert back.params == t.params and back.alpha == t.alpha == 1.1 and back.gamma == t.gamma
    x = vf.State(r=[0.1, 0, 0], R=vf.axis_angle([0, 1, 0], 0.4), omega=[1.0, 0, 0])
    np.testing.assert_array_equal(back.eta(x), t.eta(x))


def test_vcp_state_repr_shows_its_four_parts():
    z = vf.VcpTransform().forward(vf.State(r=[0.0, 0.0, 0.1], omega=[0.0, 1.0, 0.0]))
    assert repr(z) == (
        f"VcpState(eta1={z.eta1.tolist()!r}, eta2={z.eta2.tolist()!r}, R={z.R.tolist()!r}, omega={z.omega.tolist()!r})"
    )
    assert z.eta1.tolist() == pytest.approx([0.0, 0.0, 0.1 + 4 * vf.VehicleParams().l], rel=1e-15, abs=0)


def test_vcp_controller_repr_shows_k_p_its_bound_the_model_and_the_gains(paper_controller):
    c = paper_controller
    assert repr(c) == (
        f"VcpController(k_p={c.k_p!r}, k_p_bound={c.k_p_bound!r}, params={c.params!r}, gains={c.gains!r})"
    )
    assert "k_p=None" in repr(c) and c.gains.k_p is None  # the gains' k_p not given, the controller's in use
    given = vf.VcpController(vf.VehicleParams(), vf.Gains(k_p=2e6, allow_k_p_below_bound=True))
    assert repr(given).startswith(
        "VcpController(k_p=2000000.0, k_p_bound="
    ) and "k_p=2000000.0, k_p_factor" in repr(given)


def test_motion_capture_repr_evaluates_to_the_same_sensor():
    mc = vf.MotionCapture(vf.MocapParams(rate=250.0, position_std=1e-3), seed=2**63 + 1)
    back = evaluated(mc)
    assert back.params == mc.params and back.seed == mc.seed
    x = vf.State(r=[0.1, 0.2, 0.3])
    frame, again = mc.measure(5, x), back.measure(5, x)
    np.testing.assert_array_equal(again.r, frame.r)
    assert repr(frame) == (
        f"MocapMeasurement(index=5, t_sample=0.02, t_available={0.02 + mc.params.latency!r}, r={frame.r.tolist()!r})"
    )


def test_gyro_repr_shows_params_seed_and_where_the_stream_is():
    gyro = vf.Gyro(vf.GyroParams(bias0=[0.01, 0.0, -0.02]), seed=7)
    assert repr(gyro) == f"Gyro(params={gyro.params!r}, seed=7, index=0, bias=[0.01, 0.0, -0.02])"
    gyro.measure([0.0, 0.0, 0.0])
    assert gyro.index == 1 and repr(gyro).endswith(f", index=1, bias={gyro.bias.tolist()!r})")
    assert gyro.bias.tolist() != [0.01, 0.0, -0.02]  # the random walk took its step


def test_filter_reprs_show_their_estimates():
    att = vf.AttitudeFilter(vf.AttitudeFilterParams(), vf.axis_angle([1, 0, 0], 0.1), [0.0, 1e-3, 0.0])
    assert repr(att) == f"AttitudeFilter(R={att.R.tolist()!r}, bias=[0.0, 0.001, 0.0])"
    pos = vf.PositionFilter(vf.PositionFilterParams(), [0.1, 0.0, 0.3], [0.0, -0.5, 0.0])
    assert repr(pos) == "PositionFilter(r=[0.1, 0.0, 0.3], v=[0.0, -0.5, 0.0])"


def test_turbulence_repr_shows_params_dt_and_the_current_sample():
    w = vf.Turbulence(vf.TurbulenceParams(sigma=[0.1, 0.1, 0.05]), dt=0.001, seed=4)
    params = vf.TurbulenceParams(sigma=[0.1, 0.1, 0.05])
    assert repr(w) == f"Turbulence(params={params!r}, dt=0.001, value={w.value.tolist()!r})"
    w.step()
    assert repr(w).endswith(f"value={w.value.tolist()!r})")


def test_scenario_and_set_distance_reprs_show_their_parts():
    s = vf.Scenario.paper(3.0)
    assert (
        repr(s)
        == f"Scenario(name='paper', kind='adaptive', alpha=3, k_c=3, g=9.81, t_final=10, reference={s.reference!r})"
    )
    s.kind = "pfl"
    assert repr(s).startswith("Scenario(name='paper', kind='pfl', ")
    assert repr(vf.PaperScenario.make(0.0)).endswith(f", reference={vf.PaperScenario.make(0.0).reference!r})")
    x = vf.State(r=[0.0, 0.0, -0.01])
    d = vf.analysis.equilibrium_set_distance(vf.VehicleParams(), 3.0, vf.analysis.EquilibriumSet.upright, x)
    assert repr(d).endswith(f", nearest={d.nearest!r})")
