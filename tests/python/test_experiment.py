"""The main job: the Lissajous experiment, its outputs and its command line."""

import json
import subprocess
import sys

import numpy as np
import pytest

import vcpflight as vf
from vcpflight import cli
from vcpflight.experiments.lissajous import LissajousConfig, run_lissajous, summarize, write_lissajous_outputs


@pytest.fixture(scope="module")
def short_runs():
    config = LissajousConfig(t_final=1.0)
    return config, run_lissajous(config)


def test_run_and_summary(short_runs):
    config, results = short_runs
    assert sorted(results) == [0.0, 3.0]
    for k_c, tr in results.items():
        assert tr.success
        s = summarize(tr)
        assert s["k_c"] == k_c
        assert s["final_tracking_error_m"] == pytest.approx(tr.tracking_error[-1])
        assert s["max_tilt_deg"] > 45.0  # the body swings (docs/errata.md, F3)
        assert s["b_hat_rel_error_0p5s"] < 0.05
        assert np.isnan(s["b_hat_rel_error_2s"])  # the run is 1 s long
        assert s["steps"] > 0 and s["wall_time_s"] > 0


def test_outputs_written_in_open_formats(short_runs, tmp_path):
    config, results = short_runs
    paths = write_lissajous_outputs(results, config, tmp_path, plots=True)
    for name in ["fig2a_3d", "fig2b_xy", "fig2c_b_hat", "tracking_error", "tilt", "inputs", "lyapunov"]:
        for ext in ["png", "pdf"]:
            assert (tmp_path / f"{name}.{ext}").stat().st_size > 1000
    rows = json.loads((tmp_path / "summary.json").read_text())
    assert [r["k_c"] for r in rows] == [0.0, 3.0]
    assert (tmp_path / "summary.csv").read_text().startswith("k_c,success,")
    back = vf.SimulationResult.load_npz(tmp_path / "trajectory_kc3.npz")
    np.testing.assert_array_equal(back.r, results[3.0].r)
    assert json.loads((tmp_path / "config.json").read_text())["Gamma"] == 0.3e-12
    assert "summary.json" in paths
    assert paths["replay.html"] == tmp_path / "replay.html" and "k_c = 3" in paths["replay.html"].read_text()


def test_cli_lissajous_runs_and_writes(tmp_path, capsys):
    status = cli.main(["lissajous", "--t-final", "0.3", "--k-c", "3", "--out", str(tmp_path), "--no-plots"])
    assert status == 0
    out = capsys.readouterr().out
    assert "final_tracking_error_m" in out and "k_c = 3" in out
    assert (tmp_path / "trajectory_kc3.npz").exists() and not (tmp_path / "fig2b_xy.png").exists()


def test_cli_reports_a_diverged_run(tmp_path, capsys):
    # a 50 Hz controller is far too slow for this reference: the run diverges and the exit status says so
    status = cli.main(
        [
            "lissajous",
            "--t-final",
            "2",
            "--k-c",
            "3",
            "--mode",
            "sampled",
            "--sample-rate",
            "50",
            "--out",
            str(tmp_path),
            "--no-plots",
        ]
    )
    assert status == 1
    assert "diverged" in capsys.readouterr().out


def test_cli_help_explains_units():
    out = subprocess.run(
        [sys.executable, "-m", "vcpflight", "lissajous", "--help"], capture_output=True, text=True, check=True
    ).stdout
    for text in ["[m]", "[s]", "[kg^2]", "[rad]", "[Hz]", "--no-plots", "--out"]:
        assert text in out
    bad = subprocess.run(
        [sys.executable, "-m", "vcpflight", "lissajous", "--t-final", "-1"], capture_output=True, text=True
    )
    assert bad.returncode == 2 and "must be > 0, got -1" in bad.stderr


def test_every_scenario_parameter_has_an_option():
    from dataclasses import fields

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices["lissajous"]
    dests = {a.dest for a in sub._actions}
    missing = [f.name for f in fields(LissajousConfig) if f.name != "extra" and f.name not in dests]
    assert not missing, f"LissajousConfig fields without a command-line option: {missing}"
    args = parser.parse_args(["lissajous", "--k-c", "1", "2", "--Gamma", "1e-12", "--r0", "0", "0", "0.1"])
    assert args.k_c_values == [1.0, 2.0] and args.Gamma == 1e-12 and args.r0 == [0.0, 0.0, 0.1]
