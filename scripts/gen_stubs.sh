#!/usr/bin/env bash
# Regenerates the stubs python/vcpflight/_core/__init__.pyi and analysis.pyi (the submodule
# vcpflight._core.analysis) from the compiled module: rebuilds and reinstalls the
# package if the sources changed (scripts/setup.sh; quick when nothing did), then runs
# pybind11-stubgen with the rewrites of scripts/gen_stubs.py (about 2 s). The .venv's copy of the
# stubs is refreshed by the next scripts/setup.sh (the stubs are in its stamp).
# `scripts/gen_stubs.sh --check` only says whether the committed stubs are up to date (exit 1 if not).
# Run it after changing python/bindings and commit the stubs; tests/python/test_stubs.py checks them.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
.venv/bin/python scripts/gen_stubs.py "$@"
