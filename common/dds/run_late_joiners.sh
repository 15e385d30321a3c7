#!/bin/sh
# ctest dds_lossless_late_joiners: readers that join a running lossless stream get every sample
# from their join point on, with no hole (docs/dds.md, "Late joiners of a lossless stream").
#   run_late_joiners.sh <dds_test_peer> <dds_cyclone_sub|-> <profiles.xml> <domain> <count>
# (LATE_JOINERS_PUB_ARGS: extra writer flags, e.g. "--flow-bytes 20000" for the async case)
# A Fast DDS writer (tonus_replay_lossless, UDPv4 loopback so Cyclone DDS can join) writes
# <count> samples back to back into an early reader that paces it (small queue, backpressure);
# once it is writing, a Fast DDS reader and a Cyclone DDS reader join late. Each late reader
# exits non-zero on a hole (or when it was not late at all); every process must exit 0.
set -u
peer=$1; cyclone=$2; profiles=$3; domain=$4; count=$5
logs="${TMPDIR:-/tmp}/late_joiners.$$"
mkdir -p "$logs"
common="--domain $domain --profiles $profiles --participant-profile tonus_participant_udp_localhost --profile tonus_replay_lossless"
# shellcheck disable=SC2086
"$peer" --role sub $common --count "$count" --queue 64 --backpressure --consume-us 40 \
  >"$logs/early.log" 2>&1 &
early=$!
# shellcheck disable=SC2086
"$peer" --role pub $common --count "$count" --period-ms 0 ${LATE_JOINERS_PUB_ARGS:-} >"$logs/pub.log" 2>&1 &
pub=$!
# Event, not a guess: the writer matched the early reader and started writing.
i=0
until grep -q "pub: writing" "$logs/pub.log" 2>/dev/null; do
  i=$((i + 1))
  if [ "$i" -gt 1200 ] || ! kill -0 "$pub" 2>/dev/null; then
    echo "driver: the writer never started writing"; cat "$logs/pub.log"; kill "$early" 2>/dev/null
    exit 1
  fi
  sleep 0.05
done
sleep 0.5  # deliberately late: the stream is running when the next readers join
# shellcheck disable=SC2086
"$peer" --role sub $common --count "$count" --queue 64 --backpressure --late \
  >"$logs/late_fastdds.log" 2>&1 &
late_fast=$!
late_cyc=""
if [ "$cyclone" != "-" ]; then
  "$cyclone" "$domain" "$count" 120 late >"$logs/late_cyclone.log" 2>&1 &
  late_cyc=$!
fi
wait "$pub"; pub_rc=$?
wait "$early"; early_rc=$?
wait "$late_fast"; fast_rc=$?
cyc_rc=0
[ -n "$late_cyc" ] && { wait "$late_cyc"; cyc_rc=$?; }
for f in pub early late_fastdds late_cyclone; do
  [ -f "$logs/$f.log" ] && { echo "---- $f"; grep -v "^sub: event" "$logs/$f.log" | tail -n 8; }
done
echo "driver: writer rc=$pub_rc early rc=$early_rc late fastdds rc=$fast_rc late cyclone rc=$cyc_rc"
[ "$pub_rc" -eq 0 ] && [ "$early_rc" -eq 0 ] && [ "$fast_rc" -eq 0 ] && [ "$cyc_rc" -eq 0 ]
