#!/bin/sh
# ctest robotsim_closed_loop_dds: the closed loop over real Fast DDS (3 domains from
# $TONUS_DOMAIN_ID, default 62: D, D+1, D+2; shared memory).
#   tonus-robotsim (publish_true_impedance, start_on_adaptive) <-> tonus-retuner  (domain D)
#   tonus-robotsim controller fixed_low / fixed_high, no retuner                (D+1, D+2)
# run in parallel (7 s of scenario each, real time), each writing its trace CSV. Passes when the
# retuned loop decays after the arm stiffens (growth < 0.01) while fixed low grows (> 2, or the
# safety stop), and the retuned relaxed RMS force is < 0.7 x that of fixed high. (The in-process
# library test, robotsim_test, asserts 0.5 x on the same scenario deterministically: 12.6 against
# 31.6 N. Here the retuner's commands cross DDS in real time on a shared machine: 12.6 N alone,
# 18.3 N seen under load, against 31.6 N. This test checks the loop over DDS, not the margin.)
# Usage: run_closed_loop_dds.sh BIN_DIR PROFILES_XML [OUT_DIR]  (default $TMPDIR/closed_loop_dds;
# ctest runs it under dds_with_domain 3: leased domains, a private TMPDIR removed on success)
set -u
bin=$1; profiles=$2; out=${3:-${TMPDIR:-/tmp}/closed_loop_dds}
d0=${TONUS_DOMAIN_ID:-62}; d1=$((d0 + 1)); d2=$((d0 + 2))
mkdir -p "$out"
common="--profiles $profiles --log-level warn"
"$bin/tonus-retuner" --domain $d0 $common > "$out/retuner.log" 2>&1 &
rt=$!
printf 'publish_true_impedance: true\nstart_on_adaptive: true\nstop_at_end: true\n' > "$out/retuned.yaml"
printf 'controller: fixed_low\nstop_at_end: true\n' > "$out/fixed_low.yaml"
printf 'controller: fixed_high\nstop_at_end: true\n' > "$out/fixed_high.yaml"
"$bin/tonus-robotsim" --domain $d0 $common --config "$out/retuned.yaml" --trace "$out/retuned.csv" > "$out/retuned.log" 2>&1 &
p1=$!
"$bin/tonus-robotsim" --domain $d1 $common --config "$out/fixed_low.yaml" --trace "$out/fixed_low.csv" > "$out/fixed_low.log" 2>&1 &
p2=$!
"$bin/tonus-robotsim" --domain $d2 $common --config "$out/fixed_high.yaml" --trace "$out/fixed_high.csv" > "$out/fixed_high.log" 2>&1 &
p3=$!
wait $p1; r1=$?
wait $p2; r2=$?
wait $p3; r3=$?
kill -TERM $rt; wait $rt; rr=$?
echo "exit codes: retuned $r1, fixed_low $r2 (3 = diverged), fixed_high $r3, retuner $rr"
[ $r1 -eq 0 ] && [ $r3 -eq 0 ] && [ $rr -eq 0 ] || { cat "$out"/*.log; exit 1; }
# Metrics from a trace (docs/admittance.md windows): peak speed early [4.3, 4.8) and late
# [6.5, 7.0) s, relaxed RMS force over [0, 3) s.
metrics() {
  awk -F, 'NR > 1 { s = sqrt($5*$5 + $6*$6 + $7*$7); f2 = $8*$8 + $9*$9 + $10*$10;
                    if ($1 >= 4.3 && $1 < 4.8 && s > e) e = s; if ($1 >= 6.5 && $1 < 7.0 && s > l) l = s;
                    if ($1 < 3.0) { sf += f2; n++ } }
           END { printf "%.6g %.6g %.6g\n", (e > 0 ? l / e : 1e9), sqrt(sf / n), l }' "$1"
}
set -- $(metrics "$out/retuned.csv"); g_rt=$1; f_rt=$2
set -- $(metrics "$out/fixed_high.csv"); f_hi=$2
if [ $r2 -eq 3 ]; then g_lo=inf; else set -- $(metrics "$out/fixed_low.csv"); g_lo=$1; fi
echo "retuned: growth $g_rt, relaxed RMS force $f_rt N; fixed_low growth $g_lo; fixed_high relaxed RMS force $f_hi N"
awk -v g="$g_rt" -v gl="$g_lo" -v f="$f_rt" -v fh="$f_hi" 'BEGIN {
  ok = (g < 0.01) && (gl == "inf" || gl > 2) && (f < 0.7 * fh); exit ok ? 0 : 1 }' || exit 1
exit 0
