#!/usr/bin/env bash
# Install test (README "Install"): cmake --install into a temporary prefix; run the build tree's
# pipeline on the bundled recording, then the installed tonus-pipeline + installed tonus-replay of
# the installed recording with the source and build trees hidden (tmpfs mounted over both in a
# private mount namespace: we may be root, so permissions would hide nothing); the estimates an
# independent tonus-monitor records must be the same.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR DOMAIN_BUILD DOMAIN_INSTALLED
# Exit 77 (ctest: skipped) only when unshare cannot make a mount namespace.
set -euo pipefail
build=$(cd "$1" && pwd) src=$(cd "$2" && pwd) domain_build=$3 domain_installed=$4
unset TONUS_DDS_PROFILES TONUS_CONFIG_DIR TONUS_BIN_DIR TONUS_RUN_DIR TONUS_DOMAIN_ID

if ! unshare --mount --propagation private true 2>/dev/null; then
  echo "SKIP: unshare --mount is not available here, so the source and build trees cannot be" \
       "hidden from the installed run"
  exit 77
fi

work=$(mktemp -d /tmp/tonus-install-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" >"$work/install.log" 2>&1 ||
  { cat "$work/install.log"; exit 1; }

# One run: pipeline (lossless), monitor, replay at maximum speed; then drain and stop.
#   run_session BIN_DIR PIPELINE RECORDING DOMAIN OUT [pipeline args...]
run_session() {
  local bin=$1 pipeline=$2 recording=$3 domain=$4 out=$5
  shift 5
  mkdir -p "$out"
  "$pipeline" start --domain "$domain" --run-dir "$out/run" --lossless --log-level warn "$@"
  "$bin/tonus-monitor" --domain "$domain" --lossless --output "$out/monitor" --log-level warn \
    --ready-file "$out/monitor.ready" >"$out/monitor.out" 2>"$out/monitor.err" &
  local monitor=$!
  # Start the replay once every reader of the monitor has matched a writer (nothing is missed).
  local waited=0
  until [[ -e "$out/monitor.ready" ]]; do
    ((waited++ < 600)) || { echo "FAIL: the monitor never matched the pipeline's writers"; return 1; }
    sleep 0.1
  done
  "$bin/tonus-replay" --domain "$domain" --lossless --max-speed --wait-subscribers 1 \
    --myo-upper "$recording/upper_arm" --myo-forearm "$recording/forearm" \
    --robot "$recording/robot_state.csv" --log-level warn >"$out/replay.out" 2>&1 ||
    { cat "$out/replay.out"; "$pipeline" stop --run-dir "$out/run" "$@"; kill "$monitor"; return 1; }
  # The chain drains into the monitor: wait until the replay-driven CSVs stop growing for 3 s
  # (the monitor flushes after each batch; admittance never stops, so it is not counted).
  local last="" now stable=0 polls=0
  while ((stable < 30)); do
    now=$(cat "$out"/monitor/{posture,coactivation,stiffness,impedance}.csv 2>/dev/null | wc -l)
    if [[ $now == "$last" ]]; then ((++stable)); else stable=0 last=$now; fi
    ((polls++ < 1200)) || { echo "FAIL: the monitor's files kept growing for 120 s"; return 1; }
    sleep 0.1
  done
  kill -INT "$monitor"
  wait "$monitor" || true
  "$pipeline" stop --run-dir "$out/run" "$@" >/dev/null
}

echo "== build tree: $build/bin"
run_session "$build/bin" "$src/deploy/scripts/tonus-pipeline" "$src/replay/data/session-p5p7" \
  "$domain_build" "$work/build-run" --bin "$build/bin"

echo "== installed: $prefix (source and build trees hidden)"
cat >"$work/installed.sh" <<INNER
set -euo pipefail
# Hide the trees: the build tree first (it may be inside the source tree).
mount -t tmpfs -o size=1m tonus-hidden-build "$build"
mount -t tmpfs -o size=1m tonus-hidden-source "$src"
if [[ -e "$src/CMakeLists.txt" || -e "$build/CMakeCache.txt" ]]; then
  echo "FAIL: the source or build tree is still visible"; exit 1
fi
$(declare -f run_session)
export PATH="$prefix/bin:/usr/bin:/bin"
run_session "$prefix/bin" "$prefix/bin/tonus-pipeline" "$prefix/share/tonus/recordings/session-p5p7" \
  "$domain_installed" "$work/installed-run"
INNER
unshare --mount --propagation private bash "$work/installed.sh"

# Same estimates: every message's stamps and values, without the arrival time (column 3).
failed=0
for topic in posture coactivation stiffness impedance; do
  a="$work/build-run/monitor/$topic.csv" b="$work/installed-run/monitor/$topic.csv"
  rows_a=$(($(wc -l <"$a") - 1)) rows_b=$(($(wc -l <"$b") - 1))
  cut -d, -f1,2,4- "$a" | sort >"$work/$topic.build"
  cut -d, -f1,2,4- "$b" | sort >"$work/$topic.installed"
  if [[ $rows_a -lt 100 ]]; then
    echo "FAIL $topic: the build-tree run recorded only $rows_a rows"
    failed=1
  elif ! cmp -s "$work/$topic.build" "$work/$topic.installed"; then
    echo "FAIL $topic: build tree $rows_a rows, installed $rows_b rows, contents differ:"
    diff "$work/$topic.build" "$work/$topic.installed" | head -5
    failed=1
  else
    echo "ok   $topic: $rows_a rows, identical"
  fi
done
if ((failed)); then
  for f in "$work"/installed-run/run/logs/*.log "$work/installed-run/monitor.err"; do
    echo "---- $f"; tail -5 "$f"
  done
fi
exit $failed
