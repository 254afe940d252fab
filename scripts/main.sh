#!/usr/bin/env bash
# Sets up (scripts/setup.sh) and runs the main job, writing its results to results/.
# Extra arguments are passed to the job.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
exec .venv/bin/vcpflight lissajous --out results/lissajous "$@"
