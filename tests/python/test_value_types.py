"""The value types generated from their C++ field lists (python/bindings/fields_binding.hpp):
keyword construction with typed defaults, replace, pickling by keywords, an evaluable repr,
equality, and the enums that also take (and equal) their names."""

from __future__ import annotations

import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import vcpflight as vf

STUB = Path(__file__).resolve().parents[2] / "python" / "vcpflight" / "_core" / "__init__.pyi"

# (type, an example differing from the default in fields of several kinds): a new value type
# joins every test below by one line here.
EXAMPLES = [
    (vf.VehicleParams, vf.VehicleParams(m=90e-6, l=8e-3, torque_bias=[1e-8, -2e-8, 0.0])),
    (vf.Gains, vf.Gains(alpha=2.5, k_c=3.0, Q_c=np.diag([50.0, 50, 50, 5, 5, 5]), k_p=2e6, k_p_grid=11)),
    (vf.InputLimits, vf.InputLimits.authors_code()),
    (vf.Reference, vf.Reference(phi=[0.1, -0.2, 0.3], phi_dot=[1.0, 0.0, 0.0], phi_ddot=[0.0, 0.0, -9.81])),
    (vf.SetPoint, vf.SetPoint(phi0=[0.0, 0.1, 0.3])),
    (
        vf.Lissajous,
        vf.Lissajous(amplitude=[0.1, 0.05, 0.02], multiple=[3, 2, 0.5], phase=[0, -1.5, 1], period=3.0),
    ),
    (vf.ClfQpOptions, vf.ClfQpOptions(decay_rate=5.0, weights=[1, 2, 3, 4], adaptive=False, b_hat0=2e-4)),
    (
        vf.FeasibilityOptions,
        vf.FeasibilityOptions(t_final=2.0, dt=1e-3, R0=[[0, -1, 0], [1, 0, 0], [0, 0, 1]], keep_history=True),
    ),
    (vf.MocapParams, vf.MocapParams(rate=250.0, latency=0.0)),
    (vf.GyroParams, vf.GyroParams(bias0=[0.01, 0.0, -0.02])),
    (vf.AttitudeFilterParams, vf.AttitudeFilterParams(initial_bias_std=0.05)),
    (vf.PositionFilterParams, vf.PositionFilterParams(accel_psd=2.0)),
    (vf.Gust, vf.Gust(shape="one_minus_cos", amplitude=[0.5, 0, 0], t_start=1.0, hold=True)),
    (vf.TurbulenceParams, vf.TurbulenceParams(sigma=[0.1, 0.1, 0.05], length_scale=2.0)),
    (vf.WindField, vf.WindField(mean=[0.2, 0, 0], gust=vf.Gust(shape="step", amplitude=[0, 0.1, 0]))),
    (vf.WindOptions, vf.WindOptions(field=vf.WindField(mean=[0.1, 0, 0]), seed=7)),
    (vf.SensingOptions, vf.SensingOptions(enabled=True, estimator=False, seed=2**63 + 5)),
    (vf.RobustAdaptation, vf.RobustAdaptation(kind="sigma", sigma=0.25)),
    (
        vf.SimulationOptions,
        vf.SimulationOptions(
            t_final=2.0,
            output_times=[0.0, 0.5, 2.0],
            method="bdf",
            mode="sampled",
            limits=vf.InputLimits.authors_code(),
            wind=vf.WindOptions(turbulence=vf.TurbulenceParams(sigma=[0.1, 0, 0]), seed=3),
            adaptation=vf.RobustAdaptation(kind="dead_zone"),
        ),
    ),
    (vf.OutcomeCriteria, vf.OutcomeCriteria(xi_tol=2e-3, settle_tilt=0.05)),
    (
        vf.RegulationStudy,
        vf.RegulationStudy(kind="pfl", set_point=[0, 0, 0.1], v_max=0.5, b_hat0=3e-4, seed=11),
    ),
    (vf.Drive, vf.Drive(amplitude=2.0, differential=0.2, split=-0.2)),
    (vf.GeometricGains, vf.GeometricGains(k_x=25.0, k_v=10.0, heading=-0.25, drag_feedforward=False)),
    (vf.CascadeGains, vf.CascadeGains(max_tilt=0.2, k_yaw_rate=0.0, drag_feedforward=True)),
    (
        vf.AdaptiveCascadeGains,
        vf.AdaptiveCascadeGains(cascade=vf.CascadeGains(k_z=50.0), gamma_z=5.0),
    ),
]
IDS = [t.__name__ for t, _ in EXAMPLES]

# what an evaluable repr needs besides the classes
EVAL_NAMESPACE = {**{n: getattr(vf, n) for n in vf.__all__}, "inf": math.inf, "nan": math.nan}


def fields_of(obj) -> dict:
    return obj.__getstate__()


@pytest.mark.parametrize(("cls", "example"), EXAMPLES, ids=IDS)
def test_pickle_round_trip_gives_an_equal_value(cls, example):
    back = pickle.loads(pickle.dumps(example))
    assert type(back) is cls and back == example
    assert cls() == pickle.loads(pickle.dumps(cls()))


@pytest.mark.parametrize(("cls", "example"), EXAMPLES, ids=IDS)
def test_repr_evaluates_to_an_equal_value(cls, example):
    text = repr(example)
    assert text.startswith(cls.__name__ + "(")
    assert eval(text, EVAL_NAMESPACE) == example  # noqa: S307 (the test's own repr)
    assert eval(repr(cls()), EVAL_NAMESPACE) == cls()  # noqa: S307


@pytest.mark.parametrize(("cls", "example"), EXAMPLES, ids=IDS)
def test_getstate_names_every_field_and_replace_of_all_of_them_rebuilds_the_value(cls, example):
    state = fields_of(example)
    assert state and cls().replace(**state) == example
    assert cls(**state) == example
    assert example != cls() and example.replace() == example


@pytest.mark.parametrize(("cls", "example"), EXAMPLES, ids=IDS)
def test_replace_refuses_an_unknown_field(cls, example):
    with pytest.raises(TypeError, match="replace\\(\\) got an unexpected keyword argument 'no_such_field'"):
        example.replace(no_such_field=1)


def test_replace_validates_like_the_constructor():
    with pytest.raises(ValueError, match="alpha"):
        vf.Gains().replace(alpha=-1.0)
    with pytest.raises(
        ValueError, match="Q_c must be a real array of shape \\(6, 6\\), got shape \\(3, 3\\)"
    ):
        vf.Gains().replace(Q_c=np.eye(3))
    with pytest.raises(ValueError, match="t_final"):
        vf.SimulationOptions().replace(t_final=0.0)
    with pytest.raises(ValueError, match="method must be one of 'adams', 'bdf', 'erk', got 'rk4'"):
        vf.SimulationOptions().replace(method="rk4")
    with pytest.raises(TypeError, match="limits must be"):
        vf.SimulationOptions().replace(limits=3.0)
    # a valid change takes effect and leaves the rest
    g = vf.Gains().replace(k_c=3.0)
    assert g.k_c == 3.0 and g.alpha == vf.Gains().alpha


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: vf.Gains().replace(alpha="x"), r"^alpha must be float, got an object of type str$"),
        (lambda: vf.Gains().replace(k_p_grid="x"), r"^k_p_grid must be int, got an object of type str$"),
        (lambda: vf.Gains().replace(k_p="x"), r"^k_p must be float \| None, got an object of type str$"),
        (
            lambda: vf.SimulationOptions().replace(wind=3),
            r"^wind must be WindOptions, got an object of type int$",
        ),
    ],
    ids=["float", "int", "optional", "value-type"],
)
def test_a_field_of_the_wrong_type_is_refused_naming_the_python_type(make, message):
    # pybind11's signature text ("@typing.SupportsFloat | ...@float@", "%" for a bound class) is
    # resolved to the names a user writes
    with pytest.raises(TypeError, match=message):
        make()


def test_defaults_are_a_default_constructed_value():
    g = vf.Gains()
    assert g.alpha == 3.0 and g.k_p_grid == 1001 and g.allow_k_p_below_bound is False
    np.testing.assert_array_equal(g.Q_c, vf.paper_Q_c())
    # None stands for the default of an array or nested field, as before
    assert vf.Gains(Q_c=None) == g and vf.SimulationOptions(limits=None) == vf.SimulationOptions()
    assert vf.RegulationStudy().options == vf.RegulationStudy.default_options()


@pytest.mark.parametrize(
    ("cls", "robobee"),
    [
        (vf.GeometricGains, vf.GeometricGains.robobee),
        (vf.CascadeGains, vf.CascadeGains.robobee),
        (vf.AdaptiveCascadeGains, vf.AdaptiveCascadeGains.robobee),
    ],
    ids=lambda c: getattr(c, "__name__", ""),
)
def test_default_baseline_gains_are_the_robobee_design_and_robobee_still_follows_the_model(cls, robobee):
    # the C++ defaults are robobee()'s values to the last bit, so the generated init's defaults
    # (a default-constructed value) are the RoboBee design as before
    assert cls() == robobee() == robobee(vf.VehicleParams.robobee())
    assert repr(cls()) == repr(robobee())
    other = robobee(vf.VehicleParams.fuller2014())
    assert other != cls() and cls(**other.__getstate__()) == other


def test_equality_is_by_value_and_exact():
    assert vf.Gains() == vf.Gains() and vf.Gains() != vf.Gains(alpha=3.0 + 1e-15)
    assert vf.SimulationOptions() != vf.SimulationOptions(wind=vf.WindOptions(seed=1))
    assert vf.Gains() != "Gains()"


def test_stub_signature_of_a_generated_init_is_typed_with_the_defaults():
    stub = STUB.read_text()
    init = next(
        line for line in stub.splitlines() if "def __init__(self, *, alpha: " in line and "Q_c" in line
    )
    assert "alpha: typing.SupportsFloat | typing.SupportsIndex = 3.0" in init
    assert "Q_c: numpy.typing.ArrayLike | None = None" in init
    assert "k_p_grid: typing.SupportsInt | typing.SupportsIndex = 1001" in init
    assert "allow_k_p_below_bound: bool = False" in init
    sim = next(line for line in stub.splitlines() if "def __init__(self, *, t_final: " in line)
    # an enum or nested default is written as ... by pybind11-stubgen; the annotation is exact
    assert "method: Method | str = ..." in sim and "mode: ControlMode | str = ..." in sim
    assert "limits: InputLimits = ..." in sim


def test_enums_take_and_equal_their_names():
    o = vf.SimulationOptions(method="bdf", mode=vf.ControlMode.sampled)
    assert isinstance(o.method, vf.Method) and o.method == vf.Method.bdf and o.mode == vf.ControlMode.sampled
    assert o.method == "bdf" and o.method != "adams" and o.method.name == "bdf"
    assert {o.method: 1}["bdf"] == 1  # hashes as its name
    assert vf.Method("adams") == vf.Method.adams and vf.GustShape("step") == vf.GustShape.step
    assert vf.RegulationStudy(kind="pfl").kind == vf.ControllerKind.pfl
    assert vf.RobustAdaptation(kind=vf.AdaptationModification.e_mod).kind == "e_mod"
    assert vf.FlappingOptions(sampling="instant").sampling == vf.StateSampling.instant


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            lambda: vf.SimulationOptions(method="rk4"),
            r"method must be one of 'adams', 'bdf', 'erk', got 'rk4'",
        ),
        (lambda: vf.SimulationOptions(mode="zoh"), r"mode must be one of 'continuous', 'sampled', got 'zoh'"),
        (lambda: vf.Method("rk4"), r"Method must be one of 'adams', 'bdf', 'erk', got 'rk4'"),
        (
            lambda: vf.RegulationStudy(kind="lqr"),
            r"kind must be one of 'pfl', 'adaptive', 'plugin', got 'lqr'",
        ),
        (
            lambda: vf.FlappingOptions(sampling="x"),
            r"sampling must be one of 'instant', 'stroke_mean', got 'x'",
        ),
    ],
)
def test_a_bad_enum_name_is_refused_naming_the_argument_and_the_choices(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_an_enum_argument_of_another_type_is_a_type_error_naming_it():
    with pytest.raises(
        TypeError, match="method must be a Method or one of 'adams', 'bdf', 'erk', got an object of type int"
    ):
        vf.SimulationOptions(method=1)


def test_batch_runner_takes_the_study_as_one_value():
    study = vf.RegulationStudy(
        kind="pfl", v_max=0.2, seed=5, options=vf.RegulationStudy.default_options().replace(t_final=0.5)
    )
    by_study = vf.BatchRunner(study=study)
    by_keywords = vf.BatchRunner(kind="pfl", v_max=0.2, seed=5, options=study.options)
    assert by_study.study == study == by_keywords.study
    assert by_study.criteria == vf.OutcomeCriteria()
    a = by_study.run_range(0, 2, threads=1)
    b = by_keywords.run_range(0, 2, threads=1)
    np.testing.assert_array_equal(a["tilt_final"], b["tilt_final"])
    with pytest.raises(ValueError, match="study.kind 'plugin' needs a controller"):
        vf.BatchRunner(study=study.replace(kind="plugin"))
