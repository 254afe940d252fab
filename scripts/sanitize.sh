#!/usr/bin/env bash
# The C++ GoogleTest suite and the fuzz targets' committed corpora under AddressSanitizer +
# UndefinedBehaviorSanitizer: builds build/sanitize (scripts/sanitizer_tree.sh: clang, Debug at
# -O1 -g1, the tree scripts/fuzz.sh then fuzzes with, so the library is compiled under the
# sanitizers once) and runs its ctest: every GoogleTest test and each libFuzzer target's replay of
# tests/fuzz/corpus/<target> (-runs=0). Any sanitizer report fails the run: the project targets are
# compiled with -fno-sanitize-recover=all (CMakeLists.txt), and halt_on_error / abort_on_error make
# ASan and UBSan exit non-zero at the first report; LeakSanitizer reports leaks at exit.
# Called by scripts/test.sh after scripts/setup.sh; run it alone the same way.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$PWD/.venv/bin:$PATH"
jobs=${VCPFLIGHT_JOBS:-2}

export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1}

scripts/sanitizer_tree.sh
echo "[sanitize] C++ suite and corpus replays under -fsanitize=address,undefined (build/sanitize)"
ctest --test-dir build/sanitize --output-on-failure -j "$jobs"
