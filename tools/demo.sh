#!/usr/bin/env bash
# The main job: installs what is missing, builds, starts every Tonus service, replays the
# bundled recording (two Myo armbands + robot state) through them in real time, prints a summary
# of the estimates that an independent DDS subscriber received, plots them, and stops.
#   TONUS_DOMAIN_ID (default 17), TONUS_OUT (default out/demo), TONUS_SPEED (default 1: real time)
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
  "${pipeline[@]}" stop "${common[@]}" >/dev/null 2>&1 || true
  [[ -n "${monitor_pid:-}" ]] && kill "$monitor_pid" 2>/dev/null || true
}
trap cleanup EXIT

echo "== starting the pipeline (domain $domain)"
"${pipeline[@]}" start "${common[@]}" --log-level warn
"$bin/tonus-monitor" --domain "$domain" --output "$out/monitor" --log-level warn \
  >"$out/summary.txt" 2>"$out/monitor.log" &
monitor_pid=$!
sleep 1
echo "== replaying $recording at speed $speed"
"$bin/tonus-replay" --domain "$domain" --myo-upper "$recording/upper_arm" \
  --myo-forearm "$recording/forearm" --robot "$recording/robot_state.csv" --speed "$speed" \
  --summary "$out/replay_summary.yaml" --log-level warn
sleep 2  # the last estimates reach the subscriber
kill -INT "$monitor_pid"
wait "$monitor_pid"
monitor_pid=""
"${pipeline[@]}" status "${common[@]}" || true
"${pipeline[@]}" stop "${common[@]}"
echo "== what a DDS subscriber received"
cat "$out/summary.txt"
"$root/tools/plot-session.sh" "$out/monitor" "$out/figures"
echo "== done: CSV in $out/monitor, plots in $out/figures"
