#!/usr/bin/env bash
# Installs what is missing (Debian 12 packages only, as root) and builds Tonus into build/.
# Idempotent: a second run installs nothing and rebuilds only what changed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TONUS_BUILD_DIR:-$root/build}"
jobs="${TONUS_JOBS:-$(nproc)}"

packages=(build-essential cmake pkg-config libeigen3-dev libceres-dev libspdlog-dev
  libyaml-cpp-dev libcli11-dev libfastrtps-dev fastddsgen libgtest-dev libgmock-dev
  libbenchmark-dev libsqlite3-dev liborocos-kdl-dev cyclonedds-dev cyclonedds-tools gnuplot-nox
  python3 git dpkg-dev util-linux fastdds-tools iproute2 libboost1.74-dev nlohmann-json3-dev)
# Test-only packages (tools/test.sh passes the dashboard test's browser, and Node where none is
# installed) in TONUS_EXTRA_PACKAGES, space-separated.
read -r -a extra <<<"${TONUS_EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup: need root to apt-get install: ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >"$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
cmake --build "$build" -j "$jobs"
