#!/bin/sh
# ctest dds_restarted_reader_shm: a reader SIGKILLed and restarted on the same host, over shared
# memory, must hear its writers again (issue 15; docs/dds.md, "Participant ids under shared
# memory"). A transient-local calibration writer (publishes once, then is silent, like
# tonus-calibration) and a 100 Hz stream writer run throughout; a listener gets both, is
# SIGKILLed, and is restarted, ROUNDS times: each restarted listener must get the calibration
# (value) and COUNT stream samples in a row (values) within 20 s. GAP_S s between a kill and the
# restart (default 0, at once: the writers have not yet noticed the death, which is when Fast DDS
# 2.9.1 alone fails most; with 3 s, as integration_failover_test, it rarely does).
#   run_restarted_reader.sh <dds_restart_peer> <profiles.xml> <domain> [rounds] [count] [gap_s]
set -u
peer=$1; profiles=$2; domain=$3; rounds=${4:-3}; count=${5:-100}; gap_s=${6:-0}
logs="${TMPDIR:-/tmp}/restarted_reader.$$"
mkdir -p "$logs"
common="--domain $domain --profiles $profiles"
cal=""; str=""; cur=""
finish() {  # rc: show the logs, stop the writers
  for p in $cur $cal $str; do kill -TERM "$p" 2>/dev/null; done
  for f in "$logs"/*.log; do echo "---- $(basename "$f")"; tail -n 6 "$f"; done
  exit "$1"
}
# Event, not a guess: waits until log $1 has line $2 while process $3 lives (20 s at most).
wait_for() {
  i=0
  until grep -q "$2" "$1" 2>/dev/null; do
    i=$((i + 1))
    if [ "$i" -gt 400 ] || ! kill -0 "$3" 2>/dev/null; then
      echo "driver: '$2' never came in $(basename "$1")"; return 1
    fi
    sleep 0.05
  done
}
# shellcheck disable=SC2086
"$peer" --role calibration $common --timeout-s 120 >"$logs/calibration.log" 2>&1 &
cal=$!
wait_for "$logs/calibration.log" "calibration: published" "$cal" || finish 1
# shellcheck disable=SC2086
"$peer" --role stream $common --period-ms 10 --timeout-s 120 >"$logs/stream.log" 2>&1 &
str=$!
wait_for "$logs/stream.log" "stream: writing" "$str" || finish 1
r=0
while [ "$r" -le "$rounds" ]; do
  log="$logs/listener$r.log"
  # shellcheck disable=SC2086
  "$peer" --role listen $common --count "$count" --then stay --timeout-s 60 >"$log" 2>&1 &
  cur=$!
  # The first listener and every restarted one: calibration and stream within 20 s.
  if ! wait_for "$log" "listen: passed" "$cur"; then
    echo "driver: listener $r (restart $r) did not hear its writers"; finish 1
  fi
  echo "driver: listener $r passed: $(grep 'participant id' "$log")"
  [ "$r" -eq "$rounds" ] && break
  kill -KILL "$cur"; wait "$cur" 2>/dev/null
  sleep "$gap_s"
  r=$((r + 1))
done
kill -TERM "$cur" "$cal" "$str"
wait "$cur"; cur_rc=$?
wait "$cal"; cal_rc=$?
wait "$str"; str_rc=$?
cur=""; cal=""; str=""
echo "driver: $rounds restarts heard their writers; rc last listener $cur_rc calibration $cal_rc stream $str_rc"
[ "$cur_rc" -eq 0 ] && [ "$cal_rc" -eq 0 ] && [ "$str_rc" -eq 0 ] || finish 1
finish 0
