"""Issue 10, "Written once": each piece of maths that existed twice has one implementation; these
tests pin that the remaining one gives what the removed copy gave (the set distance (8), the escape
rate of (29) at M_inv, the settle rule, the paper scenario's numbers)."""

import math

import numpy as np
import pytest

import vcpflight as vf
from vcpflight.experiments.basin import BasinConfig, inverted_escape_rate
from vcpflight.experiments.lissajous import LissajousConfig, run_lissajous, summarize


@pytest.mark.parametrize("plant", ["robobee", "fuller2014"])
@pytest.mark.parametrize("alpha", [1.1, 3.0, 10.0])
def test_inverted_escape_rate_is_the_positive_root_of_corrected_eq29(plant, alpha):
    # the formula basin.py had: the positive root of lambda^2 + c lambda - g / (l gamma) = 0,
    # c = b_w alpha / (m gamma) (docs/errata.md, E1), for any k_w (the yaw row does not enter it)
    p = {"robobee": vf.VehicleParams.robobee, "fuller2014": vf.VehicleParams.fuller2014}[plant]()
    gamma = 1 + alpha
    c = p.b_w * alpha / (p.m * gamma)
    by_hand = (-c + math.sqrt(c * c + 4 * p.g / (p.l * gamma))) / 2
    for k_w in (0.0, 0.45e-9, 1e-6):
        rate = inverted_escape_rate(BasinConfig(plant=plant, alpha=alpha, k_w=k_w))
        assert rate == pytest.approx(by_hand, rel=1e-14, abs=0)
    # and it is the one unstable mode, twice (x_1 and x_2)
    ev = vf.analysis.linearisation_eq29(
        p, alpha, 0.45e-9, vf.analysis.EquilibriumSet.inverted, p.b_w
    ).eigenvalues
    assert np.sum(ev.real > 0) == 2 and np.all(np.abs(ev.imag) == 0)


def test_regulation_set_distance_is_equilibrium_set_distance(rng):
    p, alpha, phi0 = vf.VehicleParams(), 3.0, np.array([0.1, -0.2, 0.3])
    sets = {False: vf.analysis.EquilibriumSet.upright, True: vf.analysis.EquilibriumSet.inverted}
    for _ in range(20):
        q = rng.normal(size=4)
        x = vf.State(
            r=rng.uniform(-0.1, 0.1, 3), R=vf.quat_to_rot(q / np.linalg.norm(q)), v=rng.normal(size=3)
        )
        for inverted, set_ in sets.items():
            d = vf.analysis.equilibrium_set_distance(p, alpha, set_, x, phi0=phi0).distance
            assert vf.analysis.regulation_set_distance(p, alpha, phi0, x, inverted) == d


def settle_by_hand(t, values, threshold):
    """The rule lissajous.py and batch.cpp each had: the output after the last one not below."""
    above = np.nonzero(~(np.asarray(values) < threshold))[0]
    if len(above) == 0:
        return float(t[0]) if len(t) else math.nan
    return float(t[above[-1] + 1]) if above[-1] + 1 < len(t) else math.nan


def test_settle_time_is_the_rule_by_hand(rng):
    t = np.linspace(0.0, 1.0, 11)
    for _ in range(200):
        values = rng.uniform(0, 1, 11) ** rng.integers(1, 6)
        if rng.uniform() < 0.2:
            values[rng.integers(0, 11)] = np.nan
        got, expected = vf.settle_time(t, values, 0.3), settle_by_hand(t, values, 0.3)
        assert (math.isnan(got) and math.isnan(expected)) or got == expected
    assert vf.settle_time(t, np.zeros(11), 0.3) == 0.0
    assert math.isnan(vf.settle_time(t, np.r_[np.zeros(10), 1.0], 0.3))
    with pytest.raises(ValueError, match=r"values must have one entry per output time \(t has 11\), got 3"):
        vf.settle_time(t, np.zeros(3), 0.3)
    with pytest.raises(ValueError, match=r"threshold must not be NaN"):
        vf.settle_time(t, np.zeros(11), math.nan)


def test_lissajous_settling_time_is_the_shared_rule():
    traj = run_lissajous(LissajousConfig(k_c_values=(3.0,), t_final=2.0))[3.0]
    s = summarize(traj)["settling_time_1mm_s"]
    assert 0.5 < s < 1.5  # the paper's k_c = 3 run: below 1 mm after 0.86 s
    assert s == settle_by_hand(traj.t, traj.tracking_error, 1e-3)


@pytest.mark.parametrize("k_c", [0.0, 3.0])
def test_lissajous_config_defaults_are_the_paper_scenario(k_c):
    config, paper = LissajousConfig(), vf.Scenario.paper(k_c)
    assert config.controller == paper.kind
    assert repr(config.plant_params()) == repr(paper.plant)
    g, h = config.gains(k_c), paper.gains
    for name in ("alpha", "k_c", "k_w", "Gamma", "b_lower", "b_upper"):
        assert getattr(g, name) == getattr(h, name), name
    np.testing.assert_array_equal(g.Q_c, h.Q_c)
    np.testing.assert_array_equal(g.R_c, h.R_c)
    ref = config.reference()
    for name in ("amplitude", "multiple", "phase", "centre"):
        np.testing.assert_array_equal(getattr(ref, name), getattr(paper.reference, name), err_msg=name)
    assert ref.period == paper.reference.period
    o, q = config.options(), paper.options
    for name in ("t_final", "output_dt", "rtol", "atol", "method", "mode", "sample_rate"):
        assert getattr(o, name) == getattr(q, name), name
    for name in ("thrust_min", "thrust_max", "torque_max", "yaw_torque_max"):
        assert getattr(o.limits, name) == getattr(q.limits, name), name
    x0 = config.initial_state()
    np.testing.assert_array_equal(x0.r, paper.x0.r)
    np.testing.assert_array_equal(x0.R, paper.x0.R)  # bit for bit: the main job's start
    assert g.b_lower == paper.b_hat0  # b_hat0 = None: the lower end of I_b


def _suffix_rule(name):
    """The rule basin.py used to find a column's C++ source: strip the unit suffix; _deg converts."""
    for suffix in ("_deg", "_rad_s", "_N_s_m", "_m_s", "_s"):
        if name.endswith(suffix):
            return name[: -len(suffix)], suffix == "_deg"
    return name, False


def test_basin_column_table_gives_what_the_suffix_rule_gave():
    from vcpflight.experiments.basin import COLUMNS, TABLE_COLUMNS

    assert COLUMNS == tuple((c.name, c.dtype, c.description) for c in TABLE_COLUMNS)
    special = {"outcome", "flag_name", "message", "axis0_x", "axis0_y", "axis0_z"}
    for c in TABLE_COLUMNS:
        if c.name in special:
            continue
        source, degrees = _suffix_rule(c.name)
        assert (c.source, c.convert) == (source, "degrees" if degrees else "copy"), c.name
        # the unit in the table is the one the name and the description carry
        if c.unit:
            assert f"[{c.unit}]" in c.description, c.name
    assert [c.convert for c in TABLE_COLUMNS if c.name.startswith("axis0_")] == ["x", "y", "z"]


def test_basin_frame_carries_the_units():
    from vcpflight.experiments.basin import TABLE_COLUMNS, BasinConfig, run_basin

    r = run_basin(BasinConfig(samples=2, t_final=0.5, chunk_size=1), progress=False)
    frame = r.frame
    assert list(frame.columns) == [c.name for c in TABLE_COLUMNS]
    assert frame.attrs["units"]["tilt0_deg"] == "deg" and frame.attrs["units"]["v0_m_s"] == "m/s"
    for c in TABLE_COLUMNS:
        np.testing.assert_array_equal(frame[c.name].to_numpy(), r.table[c.name])
