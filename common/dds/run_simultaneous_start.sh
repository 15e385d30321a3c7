#!/bin/sh
# ctest dds_simultaneous_start_shm: N processes started at the same moment on one domain over
# shared memory (as tonus-pipeline starts its services) get distinct participant ids, none of an
# id a killed participant left port files of, and all hear each other (docs/dds.md,
# "Participant ids under shared memory").
#   run_simultaneous_start.sh <dds_restart_peer> <profiles.xml> <domain> [n]
# First 4 participants start one after the other (ids 0..3) and are SIGKILLed together (their
# port files stay; one killed alone could see its files removed by a survivor's watchdog). Then N
# start at once: their ids must be distinct and none of 0..3, and the files 0..3 left must still
# be the same files (never reset).
set -u
peer=$1; profiles=$2; domain=$3; n=${4:-6}
logs="${TMPDIR:-/tmp}/simultaneous_start.$$"
mkdir -p "$logs"
common="--domain $domain --profiles $profiles"
shm=/dev/shm
port() { echo $((7400 + 250 * domain + $1 + 2 * $2)); }  # port <offset 10|11> <id>
fail() { for f in "$logs"/*.log; do echo "---- $(basename "$f")"; tail -n 4 "$f"; done; exit 1; }
pids=""
for k in 0 1 2 3; do
  # shellcheck disable=SC2086
  "$peer" --role stream $common --period-ms 50 --timeout-s 60 >"$logs/early$k.log" 2>&1 &
  pids="$pids $!"
  i=0
  until grep -q "stream: writing" "$logs/early$k.log" 2>/dev/null; do
    i=$((i + 1)); [ "$i" -gt 400 ] && { echo "driver: early participant $k never started"; fail; }
    sleep 0.05
  done
done
# shellcheck disable=SC2086
kill -KILL $pids; wait $pids 2>/dev/null
inodes() { for id in 0 1 2 3; do for o in 10 11; do stat -c %i "$shm/fastrtps_port$(port $o $id)" 2>/dev/null || echo missing; done; done | tr '\n' ' '; }
left=$(inodes)
case "$left" in *missing*) echo "driver: the killed participants left no port files ($left)"; fail;; esac
pids=""
k=0
while [ "$k" -lt "$n" ]; do
  # shellcheck disable=SC2086
  "$peer" --role crowd $common --peers "$n" --timeout-s 40 >"$logs/crowd$k.log" 2>&1 &
  pids="$pids $!"
  k=$((k + 1))
done
i=0
while [ "$(cat "$logs"/crowd*.log | grep -c 'crowd: passed')" -lt "$n" ]; do
  i=$((i + 1))
  if [ "$i" -gt 800 ]; then echo "driver: not all $n heard each other within 40 s"; kill $pids; fail; fi
  sleep 0.05
done
kill -TERM $pids
rc=0
for p in $pids; do wait "$p" || rc=1; done
ids=$(sed -n 's/^crowd: participant id \(-\{0,1\}[0-9]*\):.*/\1/p' "$logs"/crowd*.log | sort -n | tr '\n' ' ')
echo "driver: ids of the $n started at once: $ids (ids 0..3 left by killed participants)"
distinct=$(echo "$ids" | tr ' ' '\n' | grep -c .)
unique=$(echo "$ids" | tr ' ' '\n' | grep . | sort -u | grep -c .)
[ "$distinct" -eq "$n" ] && [ "$unique" -eq "$n" ] || { echo "driver: ids not distinct"; fail; }
for id in $ids; do
  [ "$id" -ge 4 ] || { echo "driver: id $id should not be taken"; fail; }
done
[ "$(inodes)" = "$left" ] || { echo "driver: left port files changed: $left -> $(inodes)"; fail; }
[ "$rc" -eq 0 ] || { echo "driver: a participant failed"; fail; }
echo "driver: passed"
