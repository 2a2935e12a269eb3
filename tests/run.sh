#!/usr/bin/env bash
# The test command: installs missing Debian packages, builds (release preset) and runs ctest.
# Usage: tests/run.sh [ctest args...]   e.g. tests/run.sh -L unit   or   tests/run.sh -LE slow
# Environment: SRMT_BUILD_DIR (default build/release), SRMT_JOBS (default nproc).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

SRMT_WITH_REFERENCE=1 deploy/install-deps.sh

build_dir=${SRMT_BUILD_DIR:-build/release}
jobs=${SRMT_JOBS:-$(nproc)}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j "$jobs"

# By default everything except the `slow` label runs (CI budget); pass ctest args to change it.
if [[ $# -eq 0 ]]; then
  set -- -LE slow
fi
cd "$build_dir"
ctest --output-on-failure --timeout 1500 -j "$jobs" "$@"
