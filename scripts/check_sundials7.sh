#!/usr/bin/env bash
# Builds the C++ library and runs its GoogleTest suite (and the installed-package example) against
# Debian 13's SUNDIALS 7 on a Debian 12 machine, without installing it: the packages
# libsundials-dev and the runtime libraries the library links are downloaded from Debian's archive
# (trixie) into build/sundials7, unpacked there, and the build points SUNDIALS_DIR at them.
# SUNDIALSConfig.cmake of that package references every SUNDIALS library (MPI, PETSc, hypre
# flavours...); the ones not unpacked get empty placeholder files so that CMake's existence check
# passes; vcpflight links none of them. On a machine whose SUNDIALS is already 7.x this only says
# so: scripts/test.sh tests that build. Not part of scripts/test.sh (it downloads ~12 MB and
# builds the suite once more, ~3 min here). Run after scripts/setup.sh, as root or not.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$PWD/.venv/bin:$PATH"
jobs=${VCPFLIGHT_JOBS:-2}
out=$PWD/build/sundials7

system_major=$(sed -n 's/^#define SUNDIALS_VERSION_MAJOR \([0-9]*\).*/\1/p' /usr/include/sundials/sundials_config.h 2>/dev/null || true)
if [[ ${system_major:-0} -ge 7 ]]; then
  echo "[sundials7] the system SUNDIALS is already ${system_major}.x; scripts/test.sh builds against it"
  exit 0
fi

mkdir -p "$out/apt/lists/partial" "$out/apt/cache/archives/partial" "$out/debs"
cat >"$out/apt/sources.list" <<'EOF'
deb [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] http://deb.debian.org/debian trixie main
EOF
apt_opts=(-o Dir::Etc::SourceList="$out/apt/sources.list" -o Dir::Etc::SourceParts=/dev/null
  -o Dir::State::Lists="$out/apt/lists" -o Dir::Cache="$out/apt/cache" -o Debug::NoLocking=1)
echo "[sundials7] fetching Debian 13's package lists into $out/apt"
apt-get "${apt_opts[@]}" update >/dev/null
packages=(libsundials-dev libsundials-core7 libsundials-cvode7 libsundials-arkode6 libsundials-nvecserial7 libsundials-sunlinsol5
  libsundials-sunmatrix5)
(cd "$out/debs" && apt-get "${apt_opts[@]}" download "${packages[@]}" 2>&1 | grep -v -e '^W: Download is performed unsandboxed' -e '^Get:' || true)
rm -rf "$out/root"
mkdir -p "$out/root"
for deb in "$out"/debs/*.deb; do dpkg-deb -x "$deb" "$out/root"; done
config_dir=$out/root/usr/lib/x86_64-linux-gnu/cmake/sundials
version=$(sed -n 's/^#define SUNDIALS_VERSION "\(.*\)"/\1/p' "$out/root/usr/include/sundials/sundials_config.h")
echo "[sundials7] unpacked SUNDIALS $version into $out/root"
placeholders=0
while read -r f; do
  if [[ ! -e "$out/root/usr/$f" ]]; then
    : >"$out/root/usr/$f"
    placeholders=$((placeholders + 1))
  fi
done < <(grep -oh '\${_IMPORT_PREFIX}/lib/x86_64-linux-gnu/[A-Za-z0-9_.]*' "$config_dir"/SUNDIALSTargets-*.cmake |
  sed 's|${_IMPORT_PREFIX}/||' | sort -u)
echo "[sundials7] $placeholders placeholder files for the SUNDIALS libraries vcpflight does not link"

cmake -S . -B "$out/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVCPFLIGHT_BUILD_TESTS=ON \
  -DSUNDIALS_DIR="$config_dir" | grep 'vcpflight: SUNDIALS'
cmake --build "$out/build" -j "$jobs"
export LD_LIBRARY_PATH="$out/root/usr/lib/x86_64-linux-gnu${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
# the suite must load the unpacked SUNDIALS 7, not the system's 6.x
if ! ldd "$out/build/tests/cpp/vcpflight_tests" | grep -q "libsundials_cvode.so.7 => $out/root"; then
  echo "[sundials7] the test program does not load $out/root's libsundials_cvode.so.7:" >&2
  ldd "$out/build/tests/cpp/vcpflight_tests" | grep sundials >&2
  exit 1
fi
ctest --test-dir "$out/build" --output-on-failure -j "$jobs"
echo "[sundials7] the C++ suite passes against SUNDIALS $version"
