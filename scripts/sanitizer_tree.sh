#!/usr/bin/env bash
# Configures and builds build/sanitize, the one sanitizer build tree of scripts/sanitize.sh and
# scripts/fuzz.sh, so that the library is compiled under the sanitizers once for both:
# clang, Debug (Eigen's assertions on) at -O1 -g1 (line tables for the reports; at -O0 Eigen's
# uninlined code made the long closed-loop tests take 2-3 min each), every project target with
# -fsanitize=address,undefined -fno-sanitize-recover=all (CMakeLists.txt), the library also with
# -fsanitize=fuzzer-no-link (libFuzzer's coverage feedback), the GoogleTest suite, and the
# libFuzzer targets of tests/fuzz (-fsanitize=fuzzer). The GoogleTest programs link without
# libFuzzer: the coverage hooks of fuzzer-no-link are defined by the sanitizer runtime.
# Arguments: the targets to build (default: all); the build is incremental, a no-op when up to date.
#   VCPFLIGHT_JOBS  parallel compilations (default 2)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$PWD/.venv/bin:$PATH"
jobs=${VCPFLIGHT_JOBS:-2}
tree=build/sanitize

echo "[sanitizer tree] clang -fsanitize=address,undefined, GoogleTest suite and libFuzzer targets ($tree)"
cmake -S . -B "$tree" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" -DVCPFLIGHT_BUILD_TESTS=ON -DVCPFLIGHT_BUILD_FUZZERS=ON \
  -DVCPFLIGHT_SANITIZERS=address,undefined >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$tree" -j "$jobs" "${targets[@]}"
