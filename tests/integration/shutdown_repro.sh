#!/bin/bash
# Reproduction loop for the Fast DDS 2.9.1 shutdown abort (docs/dds.md, "Shutdown abort"): starts
# the services and a monitor on a leased domain, waits until the monitor has matched every
# topic, then stops them all at once (concurrent SIGTERM, the worst case) or one at a time,
# downstream first (--serial, what tonus-pipeline stop and the test fixture do), and counts
# the runs in which any process did not exit 0 (134 = SIGABRT, the assertion).
# Usage: build/tests/dds_with_domain 1 tests/integration/shutdown_repro.sh BUILD_DIR SOURCE_DIR
#        @DOMAIN@ RUNS [--serial] [--lossless]
set -u
build=$1 src=$2 domain=$3 runs=$4
shift 4
serial=0 lossless=""
for a in "$@"; do
  case $a in
    --serial) serial=1 ;;
    --lossless) lossless=--lossless ;;
  esac
done
bin=$build/bin cfg=$src/deploy/config
work=$(mktemp -d "${TMPDIR:-/tmp}/tonus-shutdown.XXXXXX")
bad_runs=0
for run in $(seq 1 "$runs"); do
  common=(--domain "$domain" --log-level warn $lossless)
  pids=() names=()
  start() { local n=$1; shift; "$@" "${common[@]}" >"$work/$n.log" 2>&1 & pids+=($!); names+=("$n"); }
  start calibration "$bin/tonus-calibration" --config "$cfg/calibration_service.yaml" --calibration "$cfg/calibration.yaml"
  start posture "$bin/tonus-posture" --config "$cfg/posture.yaml"
  start coactivation "$bin/tonus-coactivation" --config "$cfg/coactivation.yaml"
  start stiffness "$bin/tonus-stiffness" --config "$cfg/stiffness.yaml"
  start damping "$bin/tonus-damping" --config "$cfg/damping.yaml" --table "$cfg/damping_table.yaml"
  start retuner "$bin/tonus-retuner" --config "$cfg/retuner.yaml"
  rm -f "$work/ready"
  start monitor "$bin/tonus-monitor" --output "$work/monitor" --ready-file "$work/ready"
  for _ in $(seq 1 300); do [[ -f $work/ready ]] && break; sleep 0.1; done
  failed=""
  declare -A rcs=()
  if [[ $serial == 1 ]]; then
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
      kill -TERM "${pids[$i]}"; wait "${pids[$i]}"; rcs[$i]=$?
    done
  else
    kill -TERM "${pids[@]}"
    for i in "${!pids[@]}"; do wait "${pids[$i]}"; rcs[$i]=$?; done
  fi
  # The monitor exits 1 when nothing arrived at all (stopped before the retuner's first command):
  # not a shutdown failure.
  for i in "${!pids[@]}"; do
    [[ ${names[$i]} == monitor && ${rcs[$i]} == 1 ]] && continue
    [[ ${rcs[$i]} != 0 ]] && failed+=" ${names[$i]}=${rcs[$i]}"
  done
  if grep -l "Assertion\|Aborted" "$work"/*.log >/dev/null 2>&1; then
    failed+=" (assertion: $(grep -l "Assertion" "$work"/*.log | xargs -n1 basename | tr '\n' ' '))"
    grep -h "Assertion" "$work"/*.log | head -2
  fi
  [[ -n $failed ]] && { bad_runs=$((bad_runs + 1)); echo "run $run: FAILED$failed"; } || echo "run $run: ok"
done
echo "shutdown_repro: $bad_runs of $runs runs had a process that did not exit 0"
rm -rf "$work"
[[ $bad_runs == 0 ]]
