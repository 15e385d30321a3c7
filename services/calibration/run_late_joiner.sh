#!/bin/sh
# ctest driver: run_late_joiner.sh <tonus-calibration> <joiner> <calibration.yaml> <domain> <profiles>
# 1. starts tonus-calibration on a copy of the file; 2. 2 s later a subscriber joins and must get
# version 1 (transient local); 3. the file is replaced (c1 = 2.25) and a second, new subscriber
# must get version 2 with the new value (poll every 1 s); 4. SIGTERM: the service exits 0.
set -u
svc=$1; joiner=$2; source=$3; domain=$4; profiles=$5
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp "$source" "$tmp/cal.yaml"
"$svc" --domain "$domain" --profiles "$profiles" --calibration "$tmp/cal.yaml" &
pid=$!
sleep 2
"$joiner" --domain "$domain" --profiles "$profiles" --calibration "$tmp/cal.yaml" \
  --expect-version 1 --timeout-s 8
rc1=$?
sed 's/^c1: .*/c1: 2.25/' "$tmp/cal.yaml" > "$tmp/new.yaml" && mv "$tmp/new.yaml" "$tmp/cal.yaml"
"$joiner" --domain "$domain" --profiles "$profiles" --calibration "$tmp/cal.yaml" \
  --expect-version 2 --timeout-s 8
rc2=$?
kill -TERM "$pid"
wait "$pid"; svc_rc=$?
echo "driver: joiner v1 rc=$rc1, joiner v2 rc=$rc2, service rc=$svc_rc"
[ "$rc1" -eq 0 ] && [ "$rc2" -eq 0 ] && [ "$svc_rc" -eq 0 ] || exit 1
grep -q '^c1: 2.25' "$tmp/cal.yaml" || { echo "driver: sed did not change c1"; exit 1; }
exit 0
