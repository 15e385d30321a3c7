#!/usr/bin/env bash
# Builds (installing what is missing) and runs the whole test suite with ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TONUS_BUILD_DIR:-$root/build}"
"$root/tools/setup.sh"
ctest --test-dir "$build" --output-on-failure -j "${TONUS_JOBS:-$(nproc)}" --timeout 300 "$@"
