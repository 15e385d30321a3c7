#!/bin/sh
# Measurement (docs/services-sensing.md): synthesise the bundled-style session, replay it through
# tonus-posture and tonus-coactivation on DDS domain $TONUS_DOMAIN_ID (unset: the script runs
# itself under build/tests/dds_with_domain, which leases a free one), record their output with sensing_probe
# and compare with the truth. Usage: sensing_replay_check.sh BUILD_DIR OUT_DIR [speed args]
#   speed args: "--max-speed" (default, runs the services with --lossless) or "--speed 4".
set -eu
build=$1; out=$2; speed=${3:---max-speed}
# No fixed domain (issue 13 §3: 53 clashed with the tests' leased domains).
if [ -z "${TONUS_DOMAIN_ID:-}" ]; then
  exec "$build/tests/dds_with_domain" 1 "$0" "$@"
fi
root=$(cd "$(dirname "$0")/../.." && pwd)
profiles=$root/deploy/qos/tonus_profiles.xml
lossless=""; [ "$speed" = "--max-speed" ] && lossless="--lossless"
domain=$TONUS_DOMAIN_ID
mkdir -p "$out"
[ -f "$out/session/truth.csv" ] || "$build/bin/tonus" synthesize --output "$out/session" \
  --myo-readings "$root/deploy/data/myo-readings" >/dev/null
run=$out/run; rm -rf "$run"; mkdir -p "$run"
"$build/bin/tonus-posture" --domain $domain $lossless --log-file "$run/posture.log" 2>/dev/null &
pp=$!
"$build/bin/tonus-coactivation" --domain $domain $lossless --log-file "$run/coactivation.log" \
  2>/dev/null &
cp=$!
"$build/tests/sensing_probe" --domain $domain --profiles "$profiles" $lossless --idle-s 3 \
  --posture-csv "$run/posture.csv" --coactivation-csv "$run/coactivation.csv" &
probe=$!
sleep 2
"$build/bin/tonus-replay" --domain $domain --myo-upper "$out/session/upper_arm" \
  --myo-forearm "$out/session/forearm" --robot "$out/session/robot_state.csv" $speed \
  --no-progress --wait-subscribers 1 --wait-timeout 10 2>&1 | grep total
wait $probe || true
kill -INT $pp $cp; wait $pp $cp || true
grep -hE "calibration applied|MVC from|published" "$run/posture.log" "$run/coactivation.log" |
  cut -c1-300
python3 "$root/services/posture/sensing_compare.py" "$run" "$out/session"
