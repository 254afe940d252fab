"""The references as value types (their field lists, trajectory.hpp): the two keyword forms of
Lissajous, SetPoint and Reference also by position, keyword errors, validation on every path in,
and the __repr__ of SampledReference (which has no field list)."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import vcpflight as vf


def test_lissajous_eq35_37_keywords_and_field_keywords_build_the_same_curve():
    paper = vf.Lissajous(r_d=0.05, a=1.0, b=-2.0, period=2.0, delta=0.1, x0=1.0, y0=2.0, z=3.0)
    fields = vf.Lissajous(
        amplitude=[0.05, 0.05, 0.0],
        multiple=[1.0, -2.0, 0.0],
        phase=[0.1, 0.0, 0.0],
        centre=[1, 2, 3],
        period=2.0,
    )
    assert paper == fields and paper.is_paper_form
    # the defaults of both forms are the paper's curve
    assert vf.Lissajous() == vf.Lissajous(r_d=0.1, a=2.0, b=3.0, period=1.0, delta=math.pi / 2, z=0.3)
    assert vf.Lissajous(period=4.0).period == 4.0 and vf.Lissajous(period=4.0).r_d == 0.1
    # general() keeps its own defaults: zero phase and centre
    assert vf.Lissajous.general(amplitude=[0.1, 0.1, 0], multiple=[1, 1, 0]) == vf.Lissajous(
        amplitude=[0.1, 0.1, 0], multiple=[1, 1, 0], phase=[0, 0, 0], centre=[0, 0, 0]
    )


def test_lissajous_repr_is_its_field_list_and_evaluates_back():
    assert repr(vf.Lissajous()) == (
        "Lissajous(amplitude=[0.1, 0.1, 0.0], multiple=[2.0, 3.0, 0.0], phase=[1.5707963267948966, 0.0, 0.0], "
        "centre=[0.0, 0.0, 0.3], period=1.0)"
    )
    curve = vf.Lissajous(r_d=0.07, a=1.0, b=2.0, period=1.7, delta=0.3, x0=0.01, y0=-0.02, z=0.25)
    assert eval(repr(curve), {"Lissajous": vf.Lissajous}) == curve  # noqa: S307 (the test's own repr)


def test_set_point_and_reference_take_their_fields_by_position_too():
    assert vf.SetPoint([0, 0, 0.3]) == vf.SetPoint(phi0=[0, 0, 0.3])
    np.testing.assert_array_equal(vf.SetPoint().phi0, np.zeros(3))
    r = vf.Reference([1.0, 2, 3], [4.0, 5, 6])
    assert r == vf.Reference(phi=[1, 2, 3], phi_dot=[4, 5, 6], phi_ddot=[0, 0, 0])
    assert r != vf.Reference(phi=[1, 2, 3]) and r.replace(phi_dot=[0, 0, 0]) == vf.Reference(phi=[1, 2, 3])
    np.testing.assert_array_equal(vf.SetPoint([0.1, 0.2, 0.3]).at(5.0).phi, [0.1, 0.2, 0.3])


@pytest.mark.parametrize(
    "make",
    [
        lambda: vf.Lissajous(r_d=0.1, amplitude=[0.1, 0.1, 0.0]),  # the two forms do not mix
        lambda: vf.Lissajous(0.1),  # keyword only
        lambda: vf.SetPoint(phi=[0, 0, 0]),
        lambda: vf.Reference(phi=[0, 0, 0], psi=[0, 0, 0]),
        lambda: vf.ClfQpOptions(b_hat=1e-4),
        lambda: vf.FeasibilityOptions(t_end=1.0),
    ],
)
def test_an_unknown_keyword_is_a_type_error(make):
    with pytest.raises(TypeError):
        make()


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: vf.SetPoint(phi0=[math.nan, 0, 0]), r"set_point.phi0 must be finite"),
        (lambda: vf.SetPoint(phi0=[0, 0]), r"phi0 must be a real array of shape \(3,\)"),
        (lambda: vf.Lissajous().replace(period=0.0), r"lissajous.period must be finite and > 0, got 0"),
        (lambda: vf.Lissajous(amplitude=[-0.1, 0, 0]), r"lissajous.amplitude must be >= 0 on every axis"),
        (lambda: vf.Reference().replace(phi_ddot=[0, math.inf, 0]), r"ref.phi_ddot must be finite"),
        (lambda: vf.FeasibilityOptions(R0=2 * np.eye(3)), r"options.R0"),
        (lambda: vf.FeasibilityOptions().replace(dt=0.0), r"options.dt must be finite and > 0, got 0"),
    ],
)
def test_constructor_and_replace_validate_naming_the_field(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_a_pickled_reference_is_its_fields_by_keyword_and_is_validated_on_loading():
    s = vf.SetPoint([0.0, 0.1, 0.3])
    state = s.__getstate__()
    assert list(state) == ["phi0"] and np.array_equal(state["phi0"], [0.0, 0.1, 0.3])
    assert pickle.loads(pickle.dumps(s)) == s
    bad = vf.SetPoint.__new__(vf.SetPoint)
    with pytest.raises(ValueError, match="set_point.phi0 must be finite"):
        bad.__setstate__({"phi0": [0.0, math.nan, 0.0]})


def test_sampled_reference_repr_names_its_sample_count_and_time_span():
    s = vf.SampledReference([0.0, 0.5, 1.5], np.zeros((3, 3)))
    assert repr(s) == "SampledReference(n=3, t=[0.0, 1.5])"
