"""Theorems 7 and 8 by Monte Carlo: the batch bindings, the basin table, its files, the command
line and the Dask path (vcpflight.experiments.basin)."""

import csv
import json
import math
import subprocess
import sys
import time
from dataclasses import fields

import numpy as np
import pytest

import vcpflight as vf
from vcpflight import cli
from vcpflight.experiments.basin import (
    COLUMNS,
    OUTCOMES,
    TIMING_COLUMNS,
    BasinConfig,
    load_basin,
    replay,
    run_basin,
    slowest,
    summarize_basin,
    wilson_interval,
)

# rotation by pi about x, exactly (R e3 = -e3)
INVERTED = np.diag([1.0, -1.0, -1.0])


def same_results(a: np.ndarray, b: np.ndarray) -> None:
    """Every column but the timing measurements identical (NaN equal to NaN)."""
    assert a.dtype.names == b.dtype.names and len(a) == len(b)
    for name in a.dtype.names:
        if name not in TIMING_COLUMNS:
            np.testing.assert_array_equal(a[name], b[name], err_msg=name)


@pytest.fixture(scope="module")
def small_pfl():
    return run_basin(
        BasinConfig(
            samples=12, t_final=10.0, controller="pfl", v_max=0.2, omega_max=2.0, threads=2, chunk_size=5
        ),
        progress=False,
    )


# --- bindings ------------------------------------------------------------------------------


def test_batch_runner_columns_and_initial_conditions():
    runner = vf.BatchRunner(
        kind="adaptive",
        v_max=0.3,
        omega_max=4.0,
        random_b_hat=True,
        seed=7,
        set_point=[0, 0, 0.3],
        options=vf.BatchRunner.default_options().replace(t_final=2.0),
    )
    assert runner.options.rtol == 1e-6 and runner.options.output_dt == 0.01
    cols = runner.run_range(3, 4, threads=2)
    assert list(cols["index"]) == [3, 4, 5, 6]
    assert cols["thrust_axis0"].shape == (4, 3) and cols["outcome"].dtype == np.int8
    assert cols["seed"].dtype == np.uint64 and list(cols["seed"]) == [
        vf.sample_seed(7, i) for i in range(3, 7)
    ]
    for k, i in enumerate(range(3, 7)):
        x0, b_hat0, seed = runner.initial_condition(i)
        assert seed == vf.sample_seed(7, i)
        assert cols["tilt0"][k] == vf.tilt_angle(x0.R)
        np.testing.assert_array_equal(cols["thrust_axis0"][k], x0.R[:, 2])
        assert cols["b_hat0"][k] == b_hat0 and runner.gains.b_lower <= b_hat0 <= runner.gains.b_upper
        assert np.linalg.norm(x0.v) <= 0.3 and np.linalg.norm(x0.omega) <= 4.0
        # the VCP starts at the set point
        np.testing.assert_allclose(runner.controller.transform.forward(x0).eta1, [0, 0, 0.3], atol=1e-15)
    # the same indices by run_indices, in another order: the same rows
    again = runner.run_indices([6, 3], threads=1)
    assert again["steps"][0] == cols["steps"][3] and again["tilt_final"][1] == cols["tilt_final"][0]


def test_regulation_set_distance_is_the_infimum_of_eq8(rng):
    # brute force over the free yaw with vf.state_distance (Eq. (8)) against the closed form
    p, alpha, phi0 = vf.VehicleParams(), 3.0, np.array([0.1, -0.2, 0.3])
    for _ in range(10):
        q = rng.normal(size=4)
        x = vf.State(
            r=rng.uniform(-0.1, 0.1, 3),
            R=vf.quat_to_rot(q / np.linalg.norm(q)),
            v=rng.uniform(-1, 1, 3),
            omega=rng.uniform(-3, 3, 3),
        )
        for inverted in (False, True):
            base = INVERTED if inverted else np.eye(3)
            best = np.inf
            for psi in np.linspace(0, 2 * np.pi, 4001):
                R_e = vf.axis_angle([0, 0, 1], psi) @ base
                best = min(
                    best, vf.state_distance(x, vf.State(r=phi0 - (1 + alpha) * p.l * R_e[:, 2], R=R_e))
                )
            d = vf.analysis.regulation_set_distance(p, alpha, phi0, x, inverted)
            assert d <= best + 1e-12 and best - d < 1e-5 * best


def test_inverted_equilibrium_and_its_instability_from_python():
    runner = vf.BatchRunner(kind="pfl")
    states = [
        runner.make_initial_condition(INVERTED)[0],
        runner.make_initial_condition(vf.axis_angle([1, 0, 0], np.pi - 1e-6))[0],
    ]
    cols = runner.run_initial_conditions(states, threads=2)
    assert [OUTCOMES[c] for c in cols["outcome"]] == ["INVERTED", "UPRIGHT"]
    assert cols["tilt_final"][0] == np.pi and math.isnan(cols["settle_time"][0])


def test_study_b_hat0_none_is_the_lower_end_a_value_is_used_and_zero_is_refused():
    assert vf.RegulationStudy().b_hat0 is None and BasinConfig().b_hat0 is None
    lower = vf.BatchRunner(options=vf.BatchRunner.default_options().replace(t_final=0.3))
    assert lower.study.b_hat0 is None
    b_lower = 0.4 * vf.VehicleParams().b_w  # the paper's I_b = [0.4 b_w, 4 b_w] (errata C2)
    for i in range(3):
        assert lower.initial_condition(i)[1] == pytest.approx(b_lower, rel=1e-15)
    assert lower.make_initial_condition(np.eye(3))[1] == pytest.approx(b_lower, rel=1e-15)
    # the lower end given explicitly: the same rows
    given = vf.BatchRunner(study=lower.study.replace(b_hat0=lower.gains.b_lower))
    a, b = lower.run_range(0, 2, threads=1), given.run_range(0, 2, threads=1)
    for name in ("b_hat0", "b_hat_final", "tilt_final", "xi_final", "steps"):
        np.testing.assert_array_equal(a[name], b[name])
    # a value in I_b is used by every sample and run; make_initial_condition's own b_hat0 wins
    fixed = vf.BatchRunner(b_hat0=5e-4, options=lower.options)
    assert fixed.study == vf.RegulationStudy(b_hat0=5e-4, options=lower.options)
    assert [fixed.initial_condition(i)[1] for i in range(3)] == [5e-4] * 3
    assert fixed.make_initial_condition(np.eye(3))[1] == 5e-4
    assert fixed.make_initial_condition(np.eye(3), b_hat0=3e-4)[1] == 3e-4
    assert list(fixed.run_range(0, 2, threads=1)["b_hat0"]) == [5e-4, 5e-4]
    # 0 (the old "not given") is refused, naming the field, by every way in
    message = (
        r"study.b_hat0 must be finite and > 0 when given, got 0; leave it not given \(None in Python, "
        r"std::nullopt in C\+\+\) for the lower end of I_b"
    )
    for make in (
        lambda: vf.RegulationStudy(b_hat0=0.0),
        lambda: vf.RegulationStudy().replace(b_hat0=0.0),
        lambda: vf.BatchRunner(b_hat0=0.0),
        lambda: vf.BatchRunner(kind="pfl", b_hat0=0.0),
        lambda: BasinConfig(b_hat0=0.0).study(),
    ):
        with pytest.raises(ValueError, match=message):
            make()


def test_batch_runner_rejects_bad_arguments_naming_them():
    with pytest.raises(ValueError, match=r"study.v_max must be finite and >= 0, got -1"):
        vf.BatchRunner(v_max=-1.0)
    with pytest.raises(ValueError, match=r"kind must be one of 'pfl', 'adaptive', 'plugin', got 'lqr'"):
        vf.BatchRunner(kind="lqr")
    with pytest.raises(
        ValueError, match=r"criteria.upright_tilt must be finite and in \(0, pi/2\) \[rad\], got 2"
    ):
        vf.BatchRunner(upright_tilt=2.0)
    with pytest.raises(ValueError, match=r"study.b_hat0 must lie in I_b"):
        vf.BatchRunner(b_hat0=1.0)
    runner = vf.BatchRunner()
    with pytest.raises(ValueError, match=r"start must be >= 0, got -1"):
        runner.run_range(-1, 3)
    with pytest.raises(ValueError, match=r"threads must be >= 0"):
        runner.run_range(0, 3, threads=-2)
    with pytest.raises(ValueError, match=r"b_hat0 must have one entry per state \(1\), got 2"):
        runner.run_initial_conditions([vf.State()], b_hat0=[1e-4, 2e-4])
    with pytest.raises(ValueError, match=r"R must be a rotation matrix"):
        runner.make_initial_condition(2 * np.eye(3))
    with pytest.raises(ValueError, match=r"samples must be an integer >= 1, got 0"):
        run_basin(BasinConfig(samples=0), progress=False)
    with pytest.raises(ValueError, match=r"chunk_size must be an integer >= 1, got 2.5"):
        run_basin(BasinConfig(chunk_size=2.5), progress=False)
    with pytest.raises(
        ValueError,
        match=r"must be one of 'adaptive', 'pfl', 'geometric', 'cascade', 'cascade_adaptive', got 'x'",
    ):
        BasinConfig(controller="x").runner()
    with pytest.raises(ValueError, match=r"inverted_tilt_deg must lie in \(90, 180\) \[deg\], got 45"):
        BasinConfig(inverted_tilt_deg=45).runner()
    with pytest.raises(ValueError, match=r"options.t_final must be finite and > 0, got -1"):
        BasinConfig(t_final=-1).runner()
    with pytest.raises(ValueError, match=r"set_point must be a real array of shape \(3,\), got shape \(2,\)"):
        BasinConfig(set_point=(0, 0)).runner()
    with pytest.raises(ValueError, match=r"index must be an integer >= 0, got -1"):
        replay(BasinConfig(), -1)
    with pytest.raises(TypeError, match=r"client must be a distributed.Client or a scheduler address"):
        run_basin(BasinConfig(samples=1), client=42, progress=False)


# --- the table -----------------------------------------------------------------------------


def test_table_contents(small_pfl):
    t, config = small_pfl.table, small_pfl.config
    assert t.dtype.names == tuple(name for name, _, _ in COLUMNS)
    assert list(t["index"]) == list(range(12))
    assert set(t["outcome"]) <= set(OUTCOMES)
    runner = config.runner()
    for row in t:
        x0, b_hat0, seed = runner.initial_condition(int(row["index"]))
        assert row["seed"] == seed
        assert row["tilt0_deg"] == pytest.approx(np.degrees(vf.tilt_angle(x0.R)), rel=1e-15)
        assert np.hypot(np.hypot(row["axis0_x"], row["axis0_y"]), row["axis0_z"]) == pytest.approx(
            1.0, abs=1e-15
        )
        assert row["b_hat0_N_s_m"] == vf.VehicleParams().b_w  # PFL knows b_w
        assert row["v0_m_s"] <= 0.2 and row["omega0_rad_s"] <= 2.0
        assert row["max_tilt_deg"] >= max(row["tilt0_deg"], row["tilt_final_deg"]) - 1e-12
        assert row["t_end_s"] == 10.0 and row["steps"] > 0 and row["cpu_time_s"] > 0
        if row["outcome"] == "UPRIGHT":
            assert 0.0 <= row["settle_time_s"] <= 10.0 and row["tilt_final_deg"] < 1.0
            assert row["dist_up_final"] < row["dist_up0"] and row["dist_inv_final"] > 2.8
    # the rows are exactly what the C++ runner gives for those indices, and chunking does not matter
    cols = runner.run_range(0, 12, 1)
    np.testing.assert_array_equal(t["steps"], cols["steps"])
    np.testing.assert_array_equal(t["settle_time_s"], cols["settle_time"])
    one_chunk = run_basin(
        BasinConfig(**{**config.to_dict(), "chunk_size": 100, "threads": 1}), progress=False
    )
    same_results(t, one_chunk.table)


def test_frame_matches_table(small_pfl):
    frame = small_pfl.frame
    assert list(frame.columns) == list(small_pfl.table.dtype.names)
    np.testing.assert_array_equal(frame["settle_time_s"].to_numpy(), small_pfl.table["settle_time_s"])
    assert (frame["outcome"] == small_pfl.table["outcome"]).all()


def test_save_and_load(small_pfl, tmp_path):
    paths = small_pfl.save(tmp_path)
    assert {"basin.npz", "basin.csv", "basin.parquet", "summary.json", "config.json"} <= set(paths)
    back = load_basin(tmp_path)
    np.testing.assert_array_equal(back.table, small_pfl.table)
    assert back.config == small_pfl.config and back.backend == small_pfl.backend
    with (tmp_path / "basin.csv").open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == small_pfl.table.dtype.names and len(rows) == 13
    col = rows[0].index("settle_time_s")
    assert [float(r[col]) for r in rows[1:]] == small_pfl.table["settle_time_s"].tolist()  # exact round trip
    import pandas as pd

    parquet = pd.read_parquet(tmp_path / "basin.parquet")
    np.testing.assert_array_equal(parquet["dist_up_final"].to_numpy(), small_pfl.table["dist_up_final"])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["runs"] == 12 and sum(summary["counts"].values()) == 12
    assert json.loads((tmp_path / "config.json").read_text())["controller"] == "pfl"


def test_wilson_interval_known_values():
    lo, hi = wilson_interval(5, 10)
    assert lo == pytest.approx(0.23659309, abs=1e-7) and hi == pytest.approx(0.76340691, abs=1e-7)
    # at the ends the interval has the closed forms [0, z^2 / (n + z^2)] and [n / (n + z^2), 1]
    z2 = 1.959963984540054**2
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(z2 / (10 + z2), rel=1e-12)
    lo, hi = wilson_interval(1000, 1000)
    assert hi == 1.0 and lo == pytest.approx(1000 / (1000 + z2), rel=1e-12)
    with pytest.raises(ValueError, match="successes must lie in"):
        wilson_interval(11, 10)
    with pytest.raises(ValueError, match="n must be >= 0"):
        wilson_interval(0, -1)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_summary_and_slowest(small_pfl):
    s = summarize_basin(small_pfl.table, wall_time=2.0)
    assert s["runs"] == 12 and s["runs_per_s"] == 6.0
    up = small_pfl.table["outcome"] == "UPRIGHT"
    assert s["counts"]["UPRIGHT"] == int(up.sum())
    assert s["settle_time_max_s"] == np.max(small_pfl.table["settle_time_s"][up])
    slow = slowest(small_pfl.table, 3)
    assert list(slow["settle_time_s"]) == sorted(small_pfl.table["settle_time_s"][up], reverse=True)[:3]
    assert s["slowest"]["index"] == int(slow[0]["index"])
    text = small_pfl.format_summary()
    assert "fraction upright" in text and "95% Wilson interval" in text and "runs/s" in text


def test_a_failed_run_is_a_row_and_the_study_goes_on():
    r = run_basin(BasinConfig(samples=3, t_final=1.0, max_steps=3, chunk_size=2), progress=False)
    assert list(r.table["outcome"]) == ["FAILED"] * 3
    assert all("CV_TOO_MUCH_WORK" in m for m in r.table["message"])
    assert r.summary()["failures"][0]["flag_name"] == "CV_TOO_MUCH_WORK"
    assert "FAILED index 0" in r.format_summary()


def test_replay_is_the_summarised_run(small_pfl):
    row = small_pfl.table[4]
    tr = replay(small_pfl.config, 4)
    assert tr.success and tr.t[-1] == 10.0 and len(tr.t) == 1001
    assert tr.stats["steps"] == row["steps"]  # the same run, step for step
    assert np.degrees(tr.tilt[-1]) == row["tilt_final_deg"]
    assert np.degrees(tr.tilt.max()) == row["max_tilt_deg"]
    assert tr.t[np.nonzero(np.degrees(tr.tilt) >= 1.0)[0][-1] + 1] == row["settle_time_s"]
    # a denser output: another first step, an equally accurate run with the same settle time
    dense = replay(small_pfl.config, 4, output_dt=1e-3)
    settle = dense.t[np.nonzero(np.degrees(dense.tilt) >= 1.0)[0][-1] + 1]
    assert abs(settle - row["settle_time_s"]) <= 0.01 + 1e-12


def test_figures(small_pfl, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from vcpflight import basin_plots

    paths = basin_plots.basin_figures({"pfl": small_pfl}, tmp_path, n_slow=2)
    for name in ["settle_time_vs_tilt", "escape_time", "outcome_sphere_pfl", "slow_cases_pfl"]:
        assert (tmp_path / f"{name}.png").stat().st_size > 5000 and f"{name}.pdf" in paths
    # Lambert's azimuthal equal-area projection: radius 2 sin(theta / 2) at the angle theta from the
    # centre, so the hemisphere fills the disc of radius sqrt(2) and uniform axes fill it uniformly
    rng = np.random.default_rng(5)
    axes = rng.normal(size=(20000, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    lower = axes[axes[:, 2] < 0]
    radius = np.hypot(*basin_plots.lambert_disc(lower, lower=True).T)
    np.testing.assert_allclose(radius, 2 * np.sin(np.arccos(-lower[:, 2]) / 2), rtol=1e-12)
    assert radius.max() <= np.sqrt(2) + 1e-12
    # equal areas: the fraction inside radius rho is (rho / sqrt(2))^2
    for rho in (0.5, 1.0, 1.3):
        assert np.mean(radius < rho) == pytest.approx(rho**2 / 2, abs=0.02)


# --- command line --------------------------------------------------------------------------


def test_cli_basin_runs_prints_and_writes(tmp_path, capsys):
    status = cli.main(
        [
            "basin",
            "--samples",
            "6",
            "--tf",
            "3",
            "--controller",
            "pfl",
            "--out",
            str(tmp_path),
            "--no-plots",
            "--no-progress",
            "--threads",
            "2",
            "--chunk-size",
            "4",
            "--omega-max",
            "1",
        ]
    )
    assert status == 0
    out = capsys.readouterr().out
    for text in ["UPRIGHT", "NOT_SETTLED", "fraction upright", "Wilson", "median", "max", "runs/s"]:
        assert text in out
    back = load_basin(tmp_path / "basin.npz")
    assert len(back.table) == 6 and back.config.omega_max == 1.0 and back.config.t_final == 3.0
    assert not (tmp_path / "settle_time_vs_tilt.png").exists()


def test_cli_basin_help_and_options():
    out = subprocess.run(
        [sys.executable, "-m", "vcpflight", "basin", "--help"], capture_output=True, text=True, check=True
    ).stdout
    for text in [
        "[s]",
        "[m/s]",
        "[rad/s]",
        "[N s/m]",
        "[deg]",
        "--scheduler",
        "--chunk-size",
        "--random-b-hat",
        "--no-plots",
        "--tf",
    ]:
        assert text in out
    bad = subprocess.run(
        [sys.executable, "-m", "vcpflight", "basin", "--samples", "0"], capture_output=True, text=True
    )
    assert bad.returncode == 2 and "must be an integer >= 1, got 0" in bad.stderr
    sub = next(a for a in cli.build_parser()._actions if a.dest == "command").choices["basin"]
    dests = {a.dest for a in sub._actions}
    missing = [f.name for f in fields(BasinConfig) if f.name != "extra" and f.name not in dests]
    assert not missing, f"BasinConfig fields without a command-line option: {missing}"


def test_cli_basin_reports_bad_values(tmp_path, capsys):
    assert (
        cli.main(["basin", "--samples", "2", "--b-hat0", "1", "--out", str(tmp_path), "--no-progress"]) == 2
    )
    assert "b_hat0 must lie in I_b" in capsys.readouterr().err


# --- Dask --------------------------------------------------------------------------------------


def test_dask_cluster_gives_the_local_table():
    import distributed

    config = BasinConfig(
        samples=40, t_final=5.0, controller="adaptive", random_b_hat=True, omega_max=2.0, chunk_size=7, seed=3
    )
    local = run_basin(config, progress=False)
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None, host="127.0.0.1"
    ) as cluster:
        with distributed.Client(cluster) as client:
            remote = run_basin(config, client=client, progress=False)
            assert remote.backend.startswith("dask scheduler")
            pids = set(client.run(lambda: __import__("os").getpid()).values())
            assert len(pids) == 2
        by_address = run_basin(
            BasinConfig(**{**config.to_dict(), "samples": 9, "chunk_size": 4}),
            client=cluster.scheduler_address,
            progress=False,
        )
    same_results(local.table, remote.table)
    same_results(local.table[:9], by_address.table)


# --- near the inverted set ---------------------------------------------------------------------


def test_escape_from_the_inverted_set_follows_the_linearisation():
    # Theorems 7, 8: M_inv is unstable with the eigenvalue lambda of (29) (corrected); from rest at
    # pi - delta the run lingers ~ln(1/delta)/lambda longer, so each decade adds ln(10)/lambda
    from vcpflight.experiments.basin import escape_fit, inverted_escape_rate, near_inverted

    lam = inverted_escape_rate(BasinConfig())
    p = vf.VehicleParams()
    c = p.b_w * 3 / (p.m * 4)
    assert lam**2 + c * lam - p.g / (p.l * 4) == pytest.approx(0.0, abs=1e-9) and 15 < lam < 16
    for controller, tolerance in (("pfl", 0.05), ("adaptive", 0.25)):
        t = near_inverted(BasinConfig(controller=controller, threads=2))
        assert list(t["outcome"]) == ["UPRIGHT"] * 8, controller
        np.testing.assert_allclose(np.radians(180 - t["tilt0_deg"]), 10.0 ** -np.arange(8, 0, -1), rtol=1e-6)
        assert np.all(np.diff(t["settle_time_s"]) < 0), controller  # nearer M_inv: slower
        fit = escape_fit(t)
        assert fit["seconds_per_decade"] == pytest.approx(math.log(10) / lam, rel=tolerance), (
            controller,
            fit,
        )


def test_the_batch_releases_the_gil():
    # while the C++ pool runs, another Python thread keeps running (it would stall if the GIL were held)
    import threading

    runner = vf.BatchRunner(kind="pfl", options=vf.BatchRunner.default_options().replace(t_final=5.0))
    done = threading.Event()
    worker = threading.Thread(target=lambda: (runner.run_range(0, 150, 1), done.set()))
    ticks = 0
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert ticks > 20, f"the main thread ran only {ticks} times during the batch"


@pytest.mark.parametrize(
    "name, make", [("geometric", vf.GeometricController), ("cascade", vf.CascadeController)]
)
def test_a_baseline_study_is_the_batch_runners_plug_in_run_and_replays(name, make, tmp_path):
    config = BasinConfig(samples=6, controller=name, t_final=4.0, threads=1, chunk_size=4)
    result = run_basin(config, progress=False, out_dir=tmp_path)
    # the same runs as BatchRunner(controller=...) with the baseline's RoboBee gains
    direct = vf.BatchRunner(
        vf.VehicleParams.robobee(),
        config.runner().gains,
        controller=make(),
        options=config.runner().options,
        seed=0,
    ).run_range(0, 6, threads=2)
    assert list(result.table["outcome"]) == [OUTCOMES[k] for k in direct["outcome"]]
    np.testing.assert_array_equal(result.table["settle_time_s"], direct["settle_time"])
    assert "UPRIGHT" in set(result.table["outcome"])
    assert f"controller {name}" in result.format_summary()
    row = result.table[0]
    tr = replay(config, 0)  # the plug-in run again through the Simulator, step for step
    assert tr.stats["steps"] == row["steps"] and np.degrees(tr.tilt[-1]) == row["tilt_final_deg"]
    result.save(tmp_path)
    assert load_basin(tmp_path).config.controller == name


def test_cli_basin_with_a_baseline_prints_the_outcome_table(tmp_path, capsys):
    assert (
        cli.main(
            [
                "basin",
                "--controller",
                "geometric",
                "--samples",
                "4",
                "--tf",
                "3",
                "--out",
                str(tmp_path),
                "--no-progress",
                "--no-plots",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    for text in ["controller geometric", "UPRIGHT", "fraction upright", "Wilson", "runs/s"]:
        assert text in out
    assert json.loads((tmp_path / "config.json").read_text())["controller"] == "geometric"
    with pytest.raises(SystemExit):
        cli.main(["basin", "--controller", "lqr", "--out", str(tmp_path)])
    assert "invalid choice: 'lqr'" in capsys.readouterr().err
    assert cli.main(["basin", "--controller", "cascade", "--random-b-hat", "--out", str(tmp_path)]) == 2
    assert "the cascade baseline has no adaptation" in capsys.readouterr().err
