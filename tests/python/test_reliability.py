"""Reliability of the command line and of long studies (vcpflight.cli, vcpflight.experiments.checkpoint):
errors before work, one line per expected error, atomic files, resumable chunked studies (basin,
compare, flapping) that survive SIGINT / SIGTERM and a lost Dask worker with tables identical to an
uninterrupted run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from vcpflight import cli
from vcpflight.experiments import checkpoint as ck
from vcpflight.experiments.basin import (
    TIMING_COLUMNS,
    BasinConfig,
    _chunks,
    _run_chunk_index,
    _table,
    load_basin,
    run_basin,
)


def same_results(a: np.ndarray, b: np.ndarray) -> None:
    """Every column but the timing measurements identical, bit for bit (NaN equal to NaN)."""
    assert a.dtype == b.dtype and len(a) == len(b)
    for name in a.dtype.names:
        if name not in TIMING_COLUMNS:
            np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def vcpflight(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vcpflight", *args], capture_output=True, text=True, **kw)


def one_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


# --- errors before work ------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["basin", "lissajous", "design"])
def test_out_under_a_file_is_refused_before_any_work_in_one_line(tmp_path, command):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    # 10^6 basin runs would take hours: if any ran, the run outlives the subprocess timeout (a hang
    # guard, not a timing assertion) and the test fails with TimeoutExpired
    extra = ["--samples", "1000000"] if command == "basin" else []
    res = vcpflight(command, "--out", str(blocker / "sub"), *extra, timeout=300)
    assert res.returncode == 1
    line = one_line(res.stderr)
    assert line.startswith(f"vcpflight {command}: error: cannot create the output folder {blocker / 'sub'}")
    assert "Not a directory" in line


def test_an_unwritable_output_folder_is_refused_naming_it(tmp_path, monkeypatch):
    # (as root a chmod does not stop writes, so the probe's failure is injected)
    def deny(*args, **kw):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(ck.tempfile, "mkstemp", deny)
    with pytest.raises(OSError, match=r"cannot write to the output folder .*locked: Permission denied"):
        ck.check_output_dir(tmp_path / "locked")


def test_debug_shows_the_traceback(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    res = vcpflight("--debug", "design", "--out", str(blocker / "sub"))
    assert (
        res.returncode != 0 and "Traceback" in res.stderr and "cannot create the output folder" in res.stderr
    )


def test_bad_parameter_values_are_one_line_with_status_2(tmp_path):
    res = vcpflight("basin", "--samples", "2", "--b-hat0", "1", "--out", str(tmp_path), "--no-progress")
    assert res.returncode == 2
    line = one_line(res.stderr)
    assert line.startswith("vcpflight basin: error: ") and "b_hat0 must lie in I_b" in line
    res = vcpflight("design", "--alpha", "nan")
    assert res.returncode == 2 and "must be > 0, got nan" in res.stderr and "Traceback" not in res.stderr


def test_a_failed_write_names_the_file_and_keeps_the_files_already_written(tmp_path):
    result = run_basin(BasinConfig(samples=3, t_final=1.0, threads=1), progress=False)
    (tmp_path / "basin.csv").mkdir()  # basin.csv cannot be replaced: a folder is in the way
    with pytest.raises(OSError, match=r"cannot write .*basin\.csv"):
        result.save(tmp_path)
    same_results(load_basin(tmp_path).table, result.table)  # basin.npz, written before, is complete
    assert not [p.name for p in tmp_path.iterdir() if ".tmp" in p.name]  # no temporary file left


def test_atomic_output_leaves_the_old_file_when_the_writer_fails(tmp_path):
    path = tmp_path / "table.json"
    ck.atomic_write_text(path, "old")
    with pytest.raises(RuntimeError), ck.atomic_output(path) as tmp:
        tmp.write_text("half")
        raise RuntimeError("writer failed")
    assert path.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["table.json"]


def test_atomic_output_gives_the_mode_a_plain_write_gives(tmp_path):
    # mkstemp makes owner-only files; results must be as readable as files written by open()
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    atomic = ck.atomic_write_text(tmp_path / "atomic.txt", "x")
    assert oct(atomic.stat().st_mode & 0o777) == oct(plain.stat().st_mode & 0o777)


def test_lissajous_writes_each_run_as_it_finishes(tmp_path, monkeypatch):
    from vcpflight.experiments import lissajous

    def full_disk(*args, **kw):
        raise OSError(28, "cannot write summary.json: No space left on device")

    monkeypatch.setattr(lissajous, "write_lissajous_outputs", full_disk)
    status = cli.main(
        ["lissajous", "--out", str(tmp_path), "--t-final", "0.2", "--k-c", "0", "3", "--no-plots"]
    )
    assert status == 1
    for k_c in (0, 3):  # both runs were saved before the tables failed
        traj = lissajous.SimulationResult.load_npz(tmp_path / f"trajectory_kc{k_c}.npz")
        assert traj.meta["k_c"] == k_c and traj.t[-1] == pytest.approx(0.2)


# --- the chunk store ------------------------------------------------------------------------------


def squares(index: int) -> dict[str, np.ndarray]:
    """A toy study: chunk i holds samples 4i .. 4i + 3, their squares and a label."""
    x = np.arange(4 * index, 4 * index + 4)
    return {"x": x, "x2": x.astype(float) ** 2, "label": np.array([f"s{v}" for v in x])}


def test_an_interrupted_chunked_study_resumes_to_the_uninterrupted_result(tmp_path):
    config = {"seed": 1, "what": "squares"}
    calls: list[int] = []

    def compute(i):
        calls.append(i)
        if i == 2:  # SIGTERM arrives while chunk 2 runs: it is finished and saved, no more start
            os.kill(os.getpid(), signal.SIGTERM)
        return squares(i)

    with pytest.raises(ck.StudyInterrupted) as info:
        ck.run_chunked(tmp_path, "squares", config, [4] * 6, compute)
    assert (info.value.saved, info.value.total, info.value.exit_status) == (12, 24, 143)
    assert calls == [0, 1, 2]
    assert sorted(p.name for p in (tmp_path / ck.CHUNK_DIR).glob("chunk_*")) == [
        f"chunk_{i:06d}.npz" for i in range(3)
    ]
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # the handlers are put back
    calls.clear()
    done = []

    def compute_ok(i):
        calls.append(i)
        return squares(i)

    resumed = ck.run_chunked(
        tmp_path, "squares", config, [4] * 6, compute_ok, resume=True, progress=done.append
    )
    assert calls == [3, 4, 5] and done == [4] * 6
    fresh = ck.run_chunked(None, "squares", config, [4] * 6, squares)
    assert len(resumed) == len(fresh) == 6
    for a, b in zip(resumed, fresh):
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])
            assert a[k].dtype == b[k].dtype
    # a complete folder resumes without computing anything
    calls.clear()
    ck.run_chunked(tmp_path, "squares", config, [4] * 6, compute_ok, resume=True)
    assert calls == []


def test_resume_refuses_another_config_and_a_fresh_run_clears_old_chunks(tmp_path):
    ck.run_chunked(tmp_path, "squares", {"seed": 1}, [4] * 2, squares)
    with pytest.raises(ValueError, match=r"different config \(differs in: seed = 1 there, 2 now\)"):
        ck.run_chunked(tmp_path, "squares", {"seed": 2}, [4] * 2, squares, resume=True)
    with pytest.raises(ValueError, match=r"not a 'other' study"):
        ck.run_chunked(tmp_path, "other", {"seed": 1}, [4] * 2, squares, resume=True)
    calls = []
    ck.run_chunked(tmp_path, "squares", {"seed": 1}, [4] * 2, lambda i: calls.append(i) or squares(i))
    assert calls == [0, 1]  # without resume nothing old is reused
    manifest = json.loads((tmp_path / ck.CHUNK_DIR / ck.MANIFEST).read_text())
    assert manifest["config_hash"] == ck.config_hash({"seed": 1}) and manifest["samples"] == 8


def test_object_columns_are_refused(tmp_path):
    with pytest.raises(TypeError, match="chunk column 'a' has dtype object"):
        ck.run_chunked(tmp_path, "s", {}, [1], lambda i: {"a": np.array([{}])})


# --- the basin study: SIGTERM / SIGINT, resume, Dask ---------------------------------------------

BASIN_ARGS = ["--samples", "1000", "--chunk-size", "20", "--tf", "4", "--controller", "pfl", "--omega-max", "3",
              "--threads", "1", "--no-plots", "--no-progress", "--seed", "5"]  # fmt: skip


def basin_config() -> BasinConfig:
    return BasinConfig(
        samples=1000, chunk_size=20, t_final=4.0, controller="pfl", omega_max=3.0, threads=2, seed=5
    )


@pytest.fixture(scope="module")
def uninterrupted():
    return run_basin(basin_config(), progress=False)


@pytest.mark.parametrize("sig, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_basin_stopped_by_a_signal_saves_its_chunks_and_resumes_to_the_same_table(
    tmp_path, uninterrupted, sig, status
):
    proc = subprocess.Popen([sys.executable, "-m", "vcpflight", "basin", "--out", str(tmp_path), *BASIN_ARGS],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    chunks = tmp_path / ck.CHUNK_DIR
    deadline = time.monotonic() + 60
    while len(list(chunks.glob("chunk_*.npz"))) < 2 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    line = one_line(err)
    saved = len(list(chunks.glob("chunk_*.npz"))) * 20
    assert 0 < saved < 1000
    assert (
        f"saved {saved} of 1000 samples in {tmp_path}; resume with: vcpflight basin --out {tmp_path}" in line
    )
    assert line.endswith("--seed 5 --resume") and not (tmp_path / "basin.npz").exists()
    res = vcpflight("basin", "--out", str(tmp_path), *BASIN_ARGS, "--resume")
    assert res.returncode == 0, res.stderr
    same_results(load_basin(tmp_path).table, uninterrupted.table)


def test_run_basin_resumes_in_python_and_refuses_a_changed_config(tmp_path, uninterrupted):
    config = basin_config()
    small = BasinConfig(**{**config.to_dict(), "samples": 90})  # chunks of 20: the last one holds 10
    run_basin(small, progress=False, out_dir=tmp_path)
    (tmp_path / ck.CHUNK_DIR / "chunk_000001.npz").unlink()  # as if stopped before chunk 1 was saved
    again = run_basin(BasinConfig(**{**small.to_dict(), "threads": 1}), progress=False, out_dir=tmp_path,
                      resume=True)  # fmt: skip
    same_results(again.table, uninterrupted.table[:90])
    with pytest.raises(ValueError, match=r"differs in: t_final = 4.0 there, 5.0 now"):
        run_basin(
            BasinConfig(**{**small.to_dict(), "t_final": 5.0}), progress=False, out_dir=tmp_path, resume=True
        )
    with pytest.raises(ValueError, match="resume=True needs out_dir"):
        run_basin(small, progress=False, resume=True)


def test_a_dask_worker_lost_mid_study_costs_only_its_chunk(tmp_path, uninterrupted):
    import distributed

    config = BasinConfig(**{**basin_config().to_dict(), "samples": 100})
    cfg = config.to_dict()
    marker = str(tmp_path / "killed")

    def flaky(index):  # a closure: Dask ships it by value
        import os

        if index == 1 and not os.path.exists(marker):
            open(marker, "w").close()
            os._exit(1)  # the worker process dies mid-chunk
        return _run_chunk_index(cfg, index)

    sizes = [c for _, c in _chunks(100, 20)]
    with (
        distributed.LocalCluster(
            n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None, host="127.0.0.1"
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        parts = ck.run_chunked(tmp_path / "study", "basin", cfg, sizes, flaky, client=client)
    assert os.path.exists(marker)  # a worker did die
    same_results(_table(parts), uninterrupted.table[:100])


# --- compare and flapping: every run a chunk, interrupted, resumed --------------------------------


def stop_at_call(monkeypatch, module, name: str, at: int, sig: int) -> list[int]:
    """Wrap ``module.name`` so that its call number ``at`` (from 1) sends ``sig`` to this process while
    it runs (the unit it belongs to finishes and is saved; 0: never); returns the list of call numbers."""
    real, calls = getattr(module, name), []

    def wrapped(*args, **kw):
        calls.append(len(calls) + 1)
        if len(calls) == at:
            os.kill(os.getpid(), sig)
        return real(*args, **kw)

    monkeypatch.setattr(module, name, wrapped)
    return calls


def interrupted_line(capsys, command: str, out, unit: str) -> tuple[int, int]:
    line = one_line(capsys.readouterr().err)
    prefix = f"vcpflight {command}: interrupted by "
    assert line.startswith(prefix)
    assert f" {unit} in {out}; resume with: vcpflight {command} --out {out}" in line
    assert line.endswith(" --resume")
    saved, total = line.split(": saved ")[1].split(f" {unit}")[0].split(" of ")
    return int(saved), int(total)


def stop_then_resume(tmp_path, monkeypatch, capsys, command, args, target, at, sig, status):
    """``vcpflight command --out tmp_path/fresh args`` uninterrupted; then in tmp_path/stopped the same,
    stopped by ``sig`` at call ``at`` of ``target`` = (module, name) (exit ``status``), and resumed.
    Returns the two folders, the calls before the stop, (saved, total) of its message, the calls of
    the resumed run."""
    fresh, out = tmp_path / "fresh", tmp_path / "stopped"
    assert cli.main([command, "--out", str(fresh), *args]) == 0
    capsys.readouterr()
    before = stop_at_call(monkeypatch, *target, at, sig)
    assert cli.main([command, "--out", str(out), *args]) == status
    before = list(before)  # (the wrapper stays in place below the next one and counts on)
    counts = interrupted_line(capsys, command, out, "runs")
    assert not (out / "summary.json").exists()
    after = stop_at_call(monkeypatch, *target, 0, sig)
    assert cli.main([command, "--out", str(out), *args, "--resume"]) == 0
    return fresh, out, before, counts, after


def same_csv(a, b, skip: tuple[str, ...] = ()) -> None:
    import csv

    rows_a, rows_b = list(csv.DictReader(a.open())), list(csv.DictReader(b.open()))
    assert len(rows_a) == len(rows_b) > 0
    for ra, rb in zip(rows_a, rows_b):
        assert list(ra) == list(rb)
        for k in ra:
            assert k in skip or ra[k] == rb[k], k


def same_npz(a, b) -> None:
    with np.load(a) as za, np.load(b) as zb:
        assert za.files == zb.files
        for k in za.files:
            assert za[k].dtype == zb[k].dtype, k
            np.testing.assert_array_equal(za[k], zb[k], err_msg=k)


COMPARE_ARGS = ["--controllers", "vcp-adaptive", "cascade", "--tf", "2.5", "--basin-samples", "23",
                "--basin-t-final", "1", "--b-w-factors", "2", "--mass-factors", "1.25",
                "--no-plots"]  # fmt: skip


def test_compare_stopped_by_sigterm_saves_its_runs_and_resumes_to_the_same_tables(
    tmp_path, monkeypatch, capsys
):
    from vcpflight.experiments import compare

    # per controller: 2 Lissajous + 2 basin chunks (20 + 3) + 6 robustness (b_w, m, the default torque offset;
    # each on 2 curves) + 2 limits runs + 2 basin chunks;
    # the third Lissajous run is the first robustness case
    fresh, out, before, counts, after = stop_then_resume(
        tmp_path,
        monkeypatch,
        capsys,
        "compare",
        COMPARE_ARGS,
        (compare, "_lissajous_run"),
        3,
        signal.SIGTERM,
        143,
    )
    assert before == [1, 2, 3]  # nothing started after the stop; the robustness run it hit was saved
    assert counts == (2 + 23 + 1, 2 * (2 + 23 + 6 + 2 + 23))
    assert len(after) == 2 * 10 - 3  # only the Lissajous runs not saved ran again
    for name in ("lissajous", "lissajous_slow", "basin", "robustness", "limits"):
        assert (out / f"{name}.csv").read_bytes() == (fresh / f"{name}.csv").read_bytes(), name
    same_npz(out / "compare.npz", fresh / "compare.npz")
    a, b = (json.loads((d / "summary.json").read_text()) for d in (out, fresh))
    assert a.pop("wall_time") > 0 and b.pop("wall_time") > 0 and a == b
    assert not [p.name for p in out.rglob("*") if ".tmp" in p.name]


def test_run_compare_resumes_in_python_and_refuses_a_changed_config(tmp_path):
    from vcpflight.experiments.compare import CompareConfig, run_compare

    config = CompareConfig(controllers=("geometric",), t_final=2.5, basin_samples=3, basin_t_final=1.0,
                           b_w_factors=(2.0,), mass_factors=(1.25,))  # fmt: skip
    first = run_compare(config, out_dir=tmp_path)
    (tmp_path / ck.CHUNK_DIR / "chunk_000002.npz").unlink()  # the basin chunk, as if never saved
    again = run_compare(config, out_dir=tmp_path, resume=True)
    for key in ("lissajous", "basin", "robustness", "limits"):
        assert json.dumps(again[key]) == json.dumps(first[key])
    for k, v in first["arrays"].items():
        np.testing.assert_array_equal(again["arrays"][k], v)
    with pytest.raises(ValueError, match=r"differs in: seed = 20261215 there, 7 now"):
        run_compare(CompareConfig(**{**config.__dict__, "seed": 7}), out_dir=tmp_path, resume=True)
    with pytest.raises(ValueError, match="resume=True needs out_dir"):
        run_compare(config, resume=True)


FLAPPING_ARGS = ["--frequencies", "300", "--hover-tilts-deg", "45", "--controllers", "pfl",
                 "--t-final", "0.2", "--tracking-periods", "4", "--tracking-t-final", "0.2",
                 "--no-plots"]  # fmt: skip


def test_flapping_stopped_by_sigint_saves_its_runs_and_resumes_to_the_same_tables(
    tmp_path, monkeypatch, capsys
):
    from vcpflight.experiments import flapping

    fresh, out, before, counts, after = stop_then_resume(  # stopped in the tracking run
        tmp_path, monkeypatch, capsys, "flapping", FLAPPING_ARGS, (flapping, "fly"), 2, signal.SIGINT, 130
    )
    assert before == [1, 2] and counts == (2, 3)  # hover, tracking saved; not the sweep
    assert after == [1]  # the sweep only
    for part in ("hover", "tracking", "sweep"):
        same_csv(out / f"{part}.csv", fresh / f"{part}.csv", skip=("wall_time_s",))
        same_npz(out / f"trajectories_{part}.npz", fresh / f"trajectories_{part}.npz")
    a, b = (json.loads((d / "summary.json").read_text()) for d in (out, fresh))
    for study in (a, b):
        for part in ("hover", "tracking", "sweep"):
            for row in study[part]:
                assert row.pop("wall_time_s") > 0
    assert a == b
    with pytest.raises(ValueError, match=r"differs in: t_final = 0.2 there, 0.3 now"):
        flapping.run_flapping_study(flapping.FlappingConfig(
            frequencies=(300.0,), hover_tilts_deg=(45.0,), controllers=("pfl",), t_final=0.3,
            tracking_periods=(4.0,), tracking_t_final=0.2), out_dir=out, resume=True)  # fmt: skip
