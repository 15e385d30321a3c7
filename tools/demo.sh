#!/usr/bin/env bash
# The main job: installs what is missing, builds, starts every Tonus service, replays the
# bundled recording (two Myo armbands + robot state) through them in real time, prints a summary
# of the estimates that an independent DDS subscriber received, plots them, and stops.
# While it runs, tonus-viz serves the live view (Foxglove: ws://HOST:8765, browser:
# http://HOST:8080/; docs/viz.md).
#   TONUS_DOMAIN_ID (default 17), TONUS_OUT (default out/demo), TONUS_SPEED (default 1: real time),
#   TONUS_VIZ_PORT (default 8765), TONUS_VIZ_HTTP_PORT (default 8080), TONUS_VIZ_HOLD (s to keep
#   the live view up after the replay, default 0)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/tools/setup.sh"
bin="$root/build/bin"
domain="${TONUS_DOMAIN_ID:-17}"
out="${TONUS_OUT:-$root/out/demo}"
speed="${TONUS_SPEED:-1}"
recording="$root/replay/data/session-p5p7"
run_dir="$out/run"
rm -rf "$out"
mkdir -p "$out"
pipeline=("$root/deploy/scripts/tonus-pipeline")
common=(--domain "$domain" --run-dir "$run_dir")

cleanup() {
  [[ -n "${viz_pid:-}" ]] && kill "$viz_pid" 2>/dev/null || true
  "${pipeline[@]}" stop "${common[@]}" >/dev/null 2>&1 || true
  [[ -n "${monitor_pid:-}" ]] && kill "$monitor_pid" 2>/dev/null || true
}
trap cleanup EXIT

echo "== starting the pipeline (domain $domain)"
"${pipeline[@]}" start "${common[@]}" --log-level warn
"$bin/tonus-monitor" --domain "$domain" --output "$out/monitor" --log-level warn \
  --ready-file "$out/monitor_ready" >"$out/summary.txt" 2>"$out/monitor.log" &
monitor_pid=$!
# Start only when the subscriber has matched a writer on every topic (an event, not a guess);
# the replay then waits until the services' readers matched its writers (--wait-subscribers).
for _ in $(seq 1200); do
  [[ -f "$out/monitor_ready" ]] && break
  kill -0 "$monitor_pid" 2>/dev/null || { cat "$out/monitor.log" >&2; exit 1; }
  sleep 0.05
done
[[ -f "$out/monitor_ready" ]] || { echo "demo: the monitor matched no writers in 60 s" >&2; exit 1; }
# The live view: every topic over the Foxglove WebSocket protocol and the dashboard page. A busy
# port (another demo on this host) costs the live view only, not the run.
viz_port="${TONUS_VIZ_PORT:-8765}"
viz_http_port="${TONUS_VIZ_HTTP_PORT:-8080}"
"$bin/tonus-viz" --domain "$domain" --port "$viz_port" --http-port "$viz_http_port" \
  --ports-file "$out/viz.ports" --log-level warn 2>"$out/viz.log" &
viz_pid=$!
for _ in $(seq 600); do
  [[ -f "$out/viz.ports" ]] && break
  kill -0 "$viz_pid" 2>/dev/null || break
  sleep 0.05
done
if [[ -f "$out/viz.ports" ]]; then
  host=$(hostname -f 2>/dev/null || hostname)
  echo "== live view: open http://$host:$viz_http_port/ in a browser, or in Foxglove: Open connection -> Foxglove WebSocket -> ws://$host:$viz_port (layout: deploy/foxglove/tonus-layout.json)"
else
  echo "demo: tonus-viz did not start (no live view; the run goes on):" >&2
  cat "$out/viz.log" >&2
  viz_pid=""
fi
# Each replayed topic's readers: its service (posture, coactivation) and, when it runs, the live
# view. Waiting for one only let the replay start when tonus-viz had matched and a service not
# yet: the service lost its first ~0.35 s, which moved the MVC window (every coactivation
# invalid, 0 valid estimates in one run).
sensor_readers=1
[[ -n "${viz_pid:-}" ]] && sensor_readers=2
echo "== replaying $recording at speed $speed"
"$bin/tonus-replay" --domain "$domain" --myo-upper "$recording/upper_arm" \
  --myo-forearm "$recording/forearm" --robot "$recording/robot_state.csv" --speed "$speed" \
  --wait-subscribers "$sensor_readers" --wait-timeout 60 --summary "$out/replay_summary.yaml" --log-level warn
sleep 2  # the last estimates reach the subscriber (they are 10-20 ms behind the replay)
if [[ -n "${viz_pid:-}" && "${TONUS_VIZ_HOLD:-0}" != 0 ]]; then
  echo "== the live view stays up for ${TONUS_VIZ_HOLD} s"
  sleep "$TONUS_VIZ_HOLD"
fi
kill -INT "$monitor_pid"
wait "$monitor_pid"  # exit 1 (and the script stops) when the monitor received nothing
monitor_pid=""
# Stated, not assumed: how many of the upper-arm IMU samples sent became postures and
# stiffness estimates at the subscriber.
sent_imu=$(sed -n 's|^  rt/tonus/myo/imu/upper_arm: ||p' "$out/replay_summary.yaml")
got_posture=$(sed -n 's|^  posture: ||p' "$out/monitor/summary.yaml")
got_stiffness=$(sed -n 's|^  stiffness: ||p' "$out/monitor/summary.yaml")
echo "== the subscriber received $got_posture postures and $got_stiffness stiffness estimates of $sent_imu upper-arm IMU samples sent"
# The vertical direction (shoulder-frame z): the planar calibration cannot measure it, so K_zz
# of the estimate is ~0 and the retuner designs D_zz for the configured floor (issue 12).
column_mean() {  # file column: mean of the named CSV column over the rows (valid ones if any)
  awk -F, -v col="$2" 'NR == 1 { for (i = 1; i <= NF; ++i) { if ($i == col) c = i; if ($i == "valid") v = i }; next }
    c && (!v || $v == 1) { s += $c; n++ } END { if (n) printf "%.1f", s / n; else printf "n/a" }' "$1"
}
floor=$(sed -n 's|^ *unmeasured_stiffness_floor: *\([0-9.]*\).*|\1|p' "$root/deploy/config/retuner.yaml")
kzz_min=$(sed -n 's|^ *unmeasured_stiffness_min: *\([0-9.]*\).*|\1|p' "$root/deploy/config/retuner.yaml")
echo "== vertical (z): mean estimated K_zz $(column_mean "$out/monitor/stiffness.csv" kzz) N/m (confidence: none, the calibration is planar), mean published D_zz $(column_mean "$out/monitor/admittance.csv" ddzz) N s/m, designed for the configured floor K_zz >= ${floor:-?} N/m and checked for K_zz in [${kzz_min:-?}, ${floor:-?}] N/m (retuner.yaml unmeasured_stiffness_min/floor; assumptions, not measured values)"
# Chatter (issue 12): how many published commands were fallback (mode 1) and how often the mode
# changed (startup counts as fallback: the first commands are fallback until estimates arrive).
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "mode") c = i; next }
  c { n++; if ($c == 1) f++; if (n > 1 && $c != last) s++; last = $c }
  END { if (n) printf "== admittance commands: %d, fallback %d (%.1f %%), mode changes %d\n", n, f, 100 * f / n, s }' \
  "$out/monitor/admittance.csv"
"${pipeline[@]}" status "${common[@]}" || true
if [[ -n "${viz_pid:-}" ]]; then
  kill -INT "$viz_pid" 2>/dev/null || true
  wait "$viz_pid" || echo "demo: tonus-viz exited non-zero (see $out/viz.log)" >&2
  viz_pid=""
fi
"${pipeline[@]}" stop "${common[@]}"
echo "== what a DDS subscriber received"
cat "$out/summary.txt"
"$root/tools/plot-session.sh" "$out/monitor" "$out/figures"
echo "== done: CSV in $out/monitor, plots in $out/figures"
