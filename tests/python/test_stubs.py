"""The type stubs python/vcpflight/_core/__init__.pyi and analysis.pyi (the submodule
vcpflight._core.analysis) are the ones scripts/gen_stubs.sh generates from the compiled module, and
mypy's stubtest finds them consistent with it."""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GEN = ROOT / "scripts" / "gen_stubs.py"
STUBS = ROOT / "python" / "vcpflight" / "_core"
STUB = STUBS / "__init__.pyi"
ANALYSIS_STUB = STUBS / "analysis.pyi"
ALLOWLIST = ROOT / "scripts" / "stubtest_allowlist.txt"


def _gen_stubs():
    spec = importlib.util.spec_from_file_location("gen_stubs", GEN)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _check(output: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(GEN), "--check", "--output", str(output)], capture_output=True, text=True
    )


def test_committed_stubs_equal_the_generated_ones():
    proc = _check(STUBS)
    assert proc.returncode == 0, proc.stderr


def test_stale_stub_is_reported_with_the_command_to_run(tmp_path):
    stale = tmp_path / "_core"
    shutil.copytree(STUBS, stale)
    (stale / "__init__.pyi").write_text(STUB.read_text().replace("def hat(", "def hat_renamed(", 1))
    proc = _check(stale)
    assert proc.returncode == 1
    assert "-def hat_renamed(" in proc.stderr and "+def hat(" in proc.stderr
    assert "run scripts/gen_stubs.sh" in proc.stderr


def test_the_analysis_submodule_has_its_own_stub_and_the_top_level_none_of_its_names():
    top, sub = STUB.read_text(), ANALYSIS_STUB.read_text()
    assert "from . import analysis" in top or "import analysis" in top
    for name in ["lemma2_bound", "equilibrium_point", "closed_loop_linearisation"]:
        assert f"def {name}(" in sub and f"def {name}(" not in top, name
    assert "class EquilibriumSet" in sub and "class EquilibriumSet" not in top


def test_postprocess_makes_none_defaults_optional_and_replace_return_its_class():
    post = _gen_stubs().postprocess
    text = post(
        "__all__: list[str] = ['Gains']\n"
        "class Gains:\n"
        "    def replace(self, **kwargs) -> typing.Any:\n"
        "        ...\n"
        "def f(a: Gains = None, b: numpy.typing.ArrayLike = None, c: int | None = None, d: float = 1.0) -> None:\n"
        "    ...\n"
    )
    body = text.splitlines()[2:]  # after the two header lines
    assert body == [
        "class Gains:",
        "    def replace(self, **kwargs) -> Gains:",
        "        ...",
        "def f(a: Gains | None = None, b: numpy.typing.ArrayLike | None = None, c: int | None = None, d: float = 1.0)"
        " -> None:",
        "    ...",
    ]


def test_stub_is_precise_about_arrays_and_references():
    stub = STUB.read_text() + ANALYSIS_STUB.read_text()
    assert (
        'def hat(w: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:'
        in stub
    )
    assert "reference: SetPoint | Lissajous | SampledReference | None = None" in stub
    assert "coordinates: TangentCoordinates = TangentCoordinates.vcp" in ANALYSIS_STUB.read_text()
    # the only Any left: a plug-in controller (any object with a control method), __eq__'s other,
    # the callable of the pickle protocol's __reduce__ (a functools.partial of the class) and the
    # values of a result's free-form meta dict
    untyped = [line.strip() for line in stub.splitlines() if "typing.Any" in line]
    assert untyped and all(
        re.search(r"\b(controller: typing\.Any( = None)?|other: typing\.Any)[,)]", line)
        or line == "def __reduce__(self) -> tuple[typing.Any, tuple]:"
        or line == "def meta(self) -> dict[str, typing.Any]:"
        for line in untyped
    ), (
        "arguments typed Any in the stub: take them as ArrayLike or ReferenceLike (python/bindings/convert.hpp) "
        f"instead of py::handle / py::object, then run scripts/gen_stubs.sh: {untyped}"
    )


def test_stubtest_finds_the_stub_consistent_with_the_module(tmp_path):
    # MYPYPATH: the committed stub, not the copy installed in site-packages; the runtime module is
    # the installed one
    env = {**os.environ, "MYPYPATH": str(ROOT / "python")}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy.stubtest",
            "vcpflight._core",  # and its submodule vcpflight._core.analysis (stubtest follows the package)
            "--allowlist",
            str(ALLOWLIST),
            "--concise",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
