#!/usr/bin/env bash
# Builds (installing what is missing) and runs the whole test suite with ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TONUS_BUILD_DIR:-$root/build}"
# The tonus-viz tests (tests/viz) drive a real browser and a Node Foxglove client: Debian's
# chromium, and Debian's nodejs unless a node is already installed.
test_packages=(chromium)
command -v node >/dev/null 2>&1 || test_packages+=(nodejs)
TONUS_EXTRA_PACKAGES="${test_packages[*]}" "$root/tools/setup.sh"
ctest --test-dir "$build" --output-on-failure -j "${TONUS_JOBS:-$(nproc)}" --timeout 300 "$@"
