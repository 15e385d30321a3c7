#!/usr/bin/env bash
# Every binary (and tonus-pipeline) prints "<name> <version> (git <revision>)" for --version and
# exits 0; the revision names a commit of this repository when it is a git checkout.
# Usage: version_test.sh BIN_DIR SOURCE_DIR VERSION REVISION PROGRAM...
set -uo pipefail
bin=$1 src=$2 version=$3 revision=$4
shift 4
failed=0
for program in "$@" tonus-pipeline; do
  if [[ "$program" == tonus-pipeline ]]; then
    out=$(TONUS_BIN_DIR="$bin" "$src/deploy/scripts/tonus-pipeline" --version 2>&1)
  else
    out=$("$bin/$program" --version 2>&1)
  fi
  rc=$?
  expected="$program $version (git $revision)"
  if [[ $rc -ne 0 || "$out" != "$expected" ]]; then
    echo "FAIL $program --version: exit $rc, printed '$out', expected '$expected'"
    failed=1
  else
    echo "ok   $out"
  fi
done
# The revision is git's own description of a commit (independent of the binaries' text).
if git -C "$src" rev-parse --git-dir >/dev/null 2>&1; then
  hash=${revision%-dirty}
  hash=${hash##*-g}
  if [[ "$revision" == unknown ]] || ! git -C "$src" cat-file -e "$hash^{commit}" 2>/dev/null; then
    echo "FAIL revision '$revision' is not a commit of $src"
    failed=1
  fi
fi
exit $failed
