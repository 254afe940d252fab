"""The py::enum_ types are also accepted by name, as the string options (method, kind, ...) are."""

import numpy as np
import pytest

import vcpflight as vf


def test_enum_from_its_name_is_the_member():
    assert vf.analysis.EquilibriumSet("upright") == vf.analysis.EquilibriumSet.upright
    assert vf.analysis.EquilibriumSet("inverted") == vf.analysis.EquilibriumSet.inverted
    assert vf.analysis.TangentCoordinates("original") == vf.analysis.TangentCoordinates.original
    assert vf.analysis.EquilibriumSet(1) == vf.analysis.EquilibriumSet.inverted  # the value still works


def test_unknown_name_is_refused_with_the_choices():
    with pytest.raises(
        ValueError, match=r"EquilibriumSet must be one of 'upright', 'inverted', got 'sideways'"
    ):
        vf.analysis.EquilibriumSet("sideways")
    with pytest.raises(TypeError, match="incompatible function arguments"):
        vf.analysis.equilibrium_point(vf.VehicleParams(), 3.0, "sideways")


def test_a_name_where_an_enum_is_taken_gives_the_same_result():
    p = vf.VehicleParams()
    by_member = vf.analysis.equilibrium_point(p, 3.0, vf.analysis.EquilibriumSet.inverted, psi=0.4)
    by_name = vf.analysis.equilibrium_point(p, 3.0, "inverted", psi=0.4)
    np.testing.assert_array_equal(by_name.R, by_member.R)
    np.testing.assert_array_equal(by_name.r, by_member.r)
    c = vf.VcpController(p, vf.Gains.paper())
    x_e = vf.analysis.equilibrium_point(p, c.gains.alpha, "upright")
    a = vf.analysis.closed_loop_linearisation_analytic(c, x_e, coordinates="original")
    b = vf.analysis.closed_loop_linearisation_analytic(
        c, x_e, coordinates=vf.analysis.TangentCoordinates.original
    )
    np.testing.assert_array_equal(a.A, b.A)
