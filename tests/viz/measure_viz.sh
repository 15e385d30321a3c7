#!/usr/bin/env bash
# The figures of docs/viz.md "Added latency and cost": the pipeline at live QoS, tonus-viz with
# ONE Foxglove client (foxglove_client.js), the bundled recording replayed in real time. Prints
# tonus-viz's CPU (user + system time over the replay's wall time) and peak RSS from /proc, and
# its own latency line (DDS arrival -> WebSocket write, p50/p99).
#   build/tests/dds_with_domain 1 bash tests/viz/measure_viz.sh build @DOMAIN@
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="$(cd "${1:?usage: measure_viz.sh BUILD_DIR DOMAIN}" && pwd)"
domain="${2:?usage: measure_viz.sh BUILD_DIR DOMAIN}"
bin="$build/bin"
work="$(mktemp -d "${TMPDIR:-/tmp}/tonus_viz_measure_XXXXXX")"
rec="$root/replay/data/session-p5p7"
pipeline=("$root/deploy/scripts/tonus-pipeline")
common=(--domain "$domain" --run-dir "$work/run" --bin "$bin")
cleanup() {
  [[ -n "${client_pid:-}" ]] && kill "$client_pid" 2>/dev/null || true
  [[ -n "${viz_pid:-}" ]] && kill "$viz_pid" 2>/dev/null || true
  "${pipeline[@]}" stop "${common[@]}" >/dev/null 2>&1 || true
}
trap cleanup EXIT
"${pipeline[@]}" start "${common[@]}" --log-level warn >/dev/null
"$bin/tonus-viz" --domain "$domain" --port 0 --http-port 0 --ports-file "$work/viz.ports" \
  --log-level info 2>"$work/viz.log" &
viz_pid=$!
for _ in $(seq 600); do [[ -f "$work/viz.ports" ]] && break; sleep 0.05; done
ws_port=$(sed -n 's/^ws_port: //p' "$work/viz.ports")
bash "$here/unpack_vendor.sh" "$work/js"
NODE_PATH="$work/js/node_modules" node --experimental-websocket "$here/foxglove_client.js" \
  "ws://127.0.0.1:$ws_port/" "$work/client_ready" "$work/client.json" 2>"$work/client.log" &
client_pid=$!
for _ in $(seq 600); do [[ -f "$work/client_ready" ]] && break; sleep 0.05; done
ticks() { awk '{ print $14 + $15 }' "/proc/$viz_pid/stat"; }  # utime + stime, clock ticks
t0=$(date +%s.%N)
c0=$(ticks)
"$bin/tonus-replay" --domain "$domain" --myo-upper "$rec/upper_arm" --myo-forearm "$rec/forearm" \
  --robot "$rec/robot_state.csv" --speed 1 --wait-subscribers 1 --wait-timeout 60 \
  --log-level warn >/dev/null
c1=$(ticks)
t1=$(date +%s.%N)
hwm=$(sed -n 's/^VmHWM: *//p' "/proc/$viz_pid/status")
rss=$(sed -n 's/^VmRSS: *//p' "/proc/$viz_pid/status")
hz=$(getconf CLK_TCK)
kill -TERM "$client_pid"
wait "$client_pid" || true
client_pid=""
kill -INT "$viz_pid"
wait "$viz_pid" || true
viz_pid=""
samples=$(node -e 'const r = require(process.argv[1]); console.log(r.stiffness.length + " stiffness, " + r.scenes.length + " scenes")' "$work/client.json")
awk -v c0="$c0" -v c1="$c1" -v t0="$t0" -v t1="$t1" -v hz="$hz" \
  'BEGIN { printf "tonus-viz CPU over the replay: %.1f %% of one core (%.2f s CPU in %.1f s)\n", 100 * (c1 - c0) / hz / (t1 - t0), (c1 - c0) / hz, t1 - t0 }'
echo "tonus-viz RSS: $rss at the end of the replay, peak $hwm"
echo "the client received: $samples"
grep -o 'viz: [0-9]* samples in.*' "$work/viz.log" | tail -1
echo "load average at the end (1, 5, 15 min; $(nproc) cores): $(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf "$work"
