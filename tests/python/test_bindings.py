"""Every binding's argument handling: wrong shapes, dtypes, None, NaN, layouts, clear messages."""

import numpy as np
import pytest

import vcpflight as vf

c = vf.VcpController()


@pytest.mark.parametrize(
    "call, exc, pattern",
    [
        (lambda: vf.State(r=[1, 2]), ValueError, r"r must be a real array of shape \(3,\), got shape \(2,\)"),
        (
            lambda: vf.State(R=np.eye(4)),
            ValueError,
            r"R must be a real array of shape \(3, 3\), got shape \(4, 4\)",
        ),
        (lambda: vf.State(R=[1, 0, 0]), ValueError, r"shape \(3, 3\), got shape \(3,\)"),
        (lambda: vf.State(v="abc"), TypeError, r"v must be a real array of shape \(3,\), got a str"),
        (lambda: vf.State(omega=[1j, 0, 0]), TypeError, r"omega must be a real array.*complex"),
        (lambda: vf.State(r=[np.nan, 0, 0]), ValueError, r"state.r must be finite, got \[nan, 0, 0\]"),
        (
            lambda: vf.State(R=1.1 * np.eye(3)),
            ValueError,
            r"state.R must be a rotation matrix .*\|\|R\^T R - I\|\|_F = 0.36",
        ),
        (lambda: vf.State(R=-np.eye(3)), ValueError, r"det R = -1"),
        (lambda: vf.hat(None), TypeError, r"w must be a real array of shape \(3,\), got None"),
        (lambda: vf.quat_to_rot([2, 0, 0, 0]), ValueError, r"q must be a unit quaternion"),
        (lambda: vf.quat_to_rot([1, 0, 0]), ValueError, r"q must be a real array of shape \(4,\)"),
        (lambda: vf.axis_angle([0, 0, 0], 1.0), ValueError, r"axis must be nonzero"),
        (
            lambda: vf.plant_derivative(vf.VehicleParams(), vf.State(), [1, 0, 0]),
            ValueError,
            r"u must be .* \(4,\)",
        ),
        (
            lambda: vf.plant_derivative(vf.VehicleParams(), vf.State(), [np.inf, 0, 0, 0]),
            ValueError,
            r"u must be finite",
        ),
        (lambda: vf.VehicleParams(m=-1.0), ValueError, r"params.m must be finite and > 0, got -1"),
        (
            lambda: vf.VehicleParams(b_w=float("nan")),
            ValueError,
            r"params.b_w must be finite and > 0, got nan",
        ),
        (lambda: vf.VehicleParams().replace(mass=1.0), TypeError, r"unexpected keyword argument 'mass'"),
        (lambda: vf.Gains(alpha=0.0), ValueError, r"gains.alpha must be finite and > 0, got 0"),
        (lambda: vf.Gains(Q_c=-np.eye(6)), ValueError, r"gains.Q_c must be symmetric positive definite"),
        (
            lambda: vf.Gains(R_c=np.eye(2)),
            ValueError,
            r"R_c must be a real array of shape \(3, 3\), got shape \(2, 2\)",
        ),
        (lambda: vf.Gains(b_lower=1e-3, b_upper=1e-4), ValueError, r"gains.b_lower must be < gains.b_upper"),
        (lambda: vf.Gains(Gamma=-1.0), ValueError, r"gains.Gamma must be finite and > 0, got -1"),
        (lambda: vf.Gains(k_p_factor=1.0), ValueError, r"gains.k_p_factor must be finite and > 1"),
        (lambda: c.adaptive(vf.State(), -1e-4), ValueError, r"b_hat must be finite and > 0, got -0.0001"),
        (lambda: c.adaptive(None, 1e-4), TypeError, r"incompatible function arguments"),
        (lambda: vf.Reference(phi=[0, 0]), ValueError, r"phi must be a real array of shape \(3,\)"),
        (lambda: vf.Reference(phi_ddot=[0, 0, np.nan]), ValueError, r"ref.phi_ddot must be finite"),
        (lambda: vf.VcpTransform(alpha=-1.0), ValueError, r"alpha must be finite and > 0, got -1"),
        (lambda: vf.log_so3(np.ones((3, 3))), ValueError, r"R must be a rotation matrix"),
    ],
)
def test_bad_input_gets_a_clear_error(call, exc, pattern):
    with pytest.raises(exc, match=pattern):
        call()


def test_layouts_and_dtypes_accepted():
    R = vf.axis_angle([1, 0, 0], 0.3)
    for arr in [R, np.asfortranarray(R), R.T.copy().T, R[::1, ::1]]:
        np.testing.assert_array_equal(vf.State(R=arr).R, R)
    big = np.zeros((3, 6))
    big[:, ::2] = R  # non-contiguous view
    np.testing.assert_array_equal(vf.State(R=big[:, ::2]).R, R)
    assert np.array_equal(vf.State(r=[1, 2, 3]).r, [1.0, 2.0, 3.0])  # ints and lists
    assert vf.State(r=np.arange(3, dtype=np.int32)).r.dtype == np.float64
    # a rotation rounded to float32 is off SO(3) by ~1e-8 > 1e-9: refused, with the distance, and
    # project_to_so3 repairs it
    R32 = R.astype(np.float32)
    with pytest.raises(ValueError, match=r"\|\|R\^T R - I\|\|_F = [0-9.]+e-0[78]"):
        vf.State(R=R32)
    assert vf.orthonormality_error(vf.State(R=vf.project_to_so3(R32)).R) < 1e-15


def test_state_setters_validate():
    x = vf.State()
    x.r = [1, 2, 3]
    assert x.r.tolist() == [1, 2, 3]
    with pytest.raises(ValueError, match="state.R must be a rotation"):
        x.R = np.ones((3, 3))
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        x.omega = [1, 2]
    assert np.array_equal(x.R, np.eye(3))  # unchanged after a refused assignment


def test_outputs_are_numpy_float64(paper_controller):
    x = vf.State(R=vf.axis_angle([1, 0, 0], 0.5))
    u = paper_controller.pfl(x)
    assert isinstance(u, np.ndarray) and u.shape == (4,) and u.dtype == np.float64
    out = paper_controller.adaptive(x, 1e-4)
    assert out.u.shape == (4,) and isinstance(out.b_hat_dot, float)
    assert paper_controller.K.shape == (3, 6) and paper_controller.P.shape == (6, 6)
    assert vf.VcpTransform().A_pinv(np.eye(3)).shape == (4, 3)


def test_every_core_name_is_exported_by_the_package():
    # the stub's agreement with the module is tests/python/test_stubs.py's (stubtest)
    import vcpflight._core as core

    public = {n for n in dir(core) if not n.startswith("_")} - {"analysis"}
    assert public <= set(vf.__all__), (
        f"names of vcpflight._core missing from vcpflight.__all__: {public - set(vf.__all__)}"
    )
    # and those of the submodule vcpflight._core.analysis by vcpflight.analysis
    analysis = {n for n in dir(core.analysis) if not n.startswith("_")}
    assert analysis <= set(vf.analysis.__all__), (
        f"names of vcpflight._core.analysis missing from vcpflight.analysis.__all__: "
        f"{analysis - set(vf.analysis.__all__)}"
    )
