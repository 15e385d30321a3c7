#!/bin/sh
# ctest driver: run_two_process.sh <sub command...> -- <pub command...>
# Starts the subscriber, then the publisher; passes when both exit 0 (a publisher that kills
# itself with SIGKILL, --then crash, counts as expected). Output of both is kept in the log.
set -u
sub_cmd=""
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do sub_cmd="$sub_cmd '$1'"; shift; done
[ "$#" -gt 0 ] && shift
pub_cmd=""
crash=0
for a in "$@"; do pub_cmd="$pub_cmd '$a'"; [ "$a" = "crash" ] && crash=1; done
eval "$sub_cmd" &
sub_pid=$!
sleep 0.3
eval "$pub_cmd" &
pub_pid=$!
wait "$pub_pid"; pub_rc=$?
wait "$sub_pid"; sub_rc=$?
echo "driver: publisher rc=$pub_rc subscriber rc=$sub_rc"
if [ "$crash" = 1 ]; then
  [ "$pub_rc" -eq 137 ] || { echo "driver: publisher should have died of SIGKILL"; exit 1; }
else
  [ "$pub_rc" -eq 0 ] || exit 1
fi
[ "$sub_rc" -eq 0 ] || exit 1
exit 0
