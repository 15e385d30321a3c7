#!/usr/bin/env bash
# ctest driver of one libFuzzer target: fuzz.sh BIN SEED_DIR SECONDS MAX_LEN
# Runs BIN for at most SECONDS (and at most 1e6 inputs) from the seeds in SEED_DIR (read only:
# new inputs go to a private corpus under $TMPDIR). Fails (exit 1) on a crash, a sanitizer report,
# a leak or a timeout; the private directory, with the input that failed, is then kept.
set -euo pipefail
bin="$1" seeds="$2" seconds="$3" max_len="$4"
work="$(mktemp -d "${TMPDIR:-/tmp}/tonus_fuzz_run_XXXXXX")"
mkdir -p "$work/corpus"
if "$bin" -max_total_time="$seconds" -runs=1000000 -seed=1 -max_len="$max_len" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" "$seeds" \
    >"$work/log" 2>&1; then
  grep -E '^(stat::number_of_executed_units|stat::new_units_added|#[0-9]+ *DONE)' "$work/log" || true
  rm -rf "$work"
else
  tail -n 60 "$work/log"
  echo "fuzz: $bin failed; input and log kept in $work" >&2
  exit 1
fi
