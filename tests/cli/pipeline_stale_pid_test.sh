#!/usr/bin/env bash
# tonus-pipeline stop/status with a stale pid file: the pid now belongs to an unrelated process
# (pids are reused: pid_max is 32768 on Debian's default kernel), which must not be signalled.
#   pipeline_stale_pid_test.sh PIPELINE BIN_DIR
set -euo pipefail
pipeline=$1 bin=$2
dir=$(mktemp -d "${TMPDIR:-/tmp}/tonus_stale_pid_XXXXXX")
sleep 60 &
stranger=$!
trap 'kill $stranger 2>/dev/null || true; rm -rf "$dir"' EXIT
mkdir -p "$dir/pids"
echo "$stranger" >"$dir/pids/posture.pid"
echo "$stranger" >"$dir/pids/retuner.pid"
status_out=$("$pipeline" status --run-dir "$dir" --bin "$bin" 2>&1 || true)
stop_out=$("$pipeline" stop --run-dir "$dir" --bin "$bin" --grace 1 2>&1)
if ! kill -0 "$stranger" 2>/dev/null; then
  echo "FAIL: tonus-pipeline stop killed an unrelated process (pid $stranger) named by a stale pid file"
  echo "$stop_out"
  exit 1
fi
if [[ -e "$dir/pids/posture.pid" || -e "$dir/pids/retuner.pid" ]]; then
  echo "FAIL: stale pid files not removed"; exit 1
fi
if ! grep -q "stopped 0 services" <<<"$stop_out"; then
  echo "FAIL: stop should have stopped 0 services:"; echo "$stop_out"; exit 1
fi
echo "ok: stale pid $stranger untouched; status said:"
echo "$status_out"
