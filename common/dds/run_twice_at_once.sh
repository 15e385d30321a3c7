#!/bin/sh
# ctest driver: run_twice_at_once.sh <command...>
# Runs two copies of a multi-process test at the same time (as two ctest runs on one host would)
# and passes only when both pass. Each copy must lease its own DDS domain (dds_with_domain) and
# temp directory: a shared domain makes each subscriber see both publishers (counts and order
# break), a shared file makes one copy read the other's.
set -u
"$@" >"${TMPDIR:-/tmp}/twice.$$.1.log" 2>&1 &
first=$!
"$@" >"${TMPDIR:-/tmp}/twice.$$.2.log" 2>&1 &
second=$!
wait "$first"; rc1=$?
wait "$second"; rc2=$?
for i in 1 2; do
  echo "---- copy $i"
  cat "${TMPDIR:-/tmp}/twice.$$.$i.log"
  rm -f "${TMPDIR:-/tmp}/twice.$$.$i.log"
done
echo "run_twice_at_once: copy 1 rc=$rc1, copy 2 rc=$rc2"
[ "$rc1" -eq 0 ] && [ "$rc2" -eq 0 ]
