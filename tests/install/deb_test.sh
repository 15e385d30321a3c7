#!/usr/bin/env bash
# `cpack -G DEB`: the package builds; `dpkg-deb --contents` lists the binaries, the data, the
# configuration under /etc/tonus, the systemd units and the man pages; the configuration files
# are conffiles; Depends names the Debian package of every shared library the binaries link
# (found here independently: objdump NEEDED -> ldconfig path -> dpkg -S).
# Usage: deb_test.sh BUILD_DIR VERSION
set -euo pipefail
build=$(cd "$1" && pwd) version=$2
work=$(mktemp -d /tmp/tonus-deb-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/out") >"$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/out/tonus_"$version"_*.deb)
dpkg-deb --contents "$deb" | awk '{print $6}' | sed 's|^\./|/|' >"$work/contents"
failed=0
expect() {
  if grep -qx -- "$1" "$work/contents"; then echo "ok   $1"; else echo "FAIL missing $1"; failed=1; fi
}
for program in tonus tonus-calibration tonus-posture tonus-coactivation tonus-stiffness \
  tonus-damping tonus-retuner tonus-robotsim tonus-replay tonus-record tonus-monitor \
  tonus-dds-ping tonus-pipeline; do
  expect "/usr/bin/$program"
  expect "/usr/share/man/man1/$program.1"
  expect "/usr/share/doc/tonus/help/$program.txt"
done
for f in thesis_table_4_1.csv thesis_table_4_2.csv thesis_positions.csv README.md \
  myo-readings/LICENSE myo-readings/README.md myo-readings/right-10000-1/0.txt \
  myo-readings/right-10000-1/7.txt; do
  expect "/usr/share/tonus/data/$f"
done
for f in truth.csv robot_state.csv session.yaml LICENSE.myo-readings upper_arm/emg-1700000000.csv \
  forearm/orientation-1700000000.csv; do
  expect "/usr/share/tonus/recordings/session-p5p7/$f"
done
for f in tonus_profiles.xml tonus.env calibration.yaml calibration_service.yaml damping_table.yaml \
  posture.yaml coactivation.yaml stiffness.yaml damping.yaml retuner.yaml calibration.args \
  damping.args; do
  expect "/etc/tonus/$f"
done
expect /usr/lib/systemd/system/tonus@.service
expect /usr/lib/systemd/system/tonus.target
expect /usr/share/doc/tonus/README.md
expect /usr/share/doc/tonus/docs/spec.md

# Nothing from the build machine's trees, and nothing under /usr/etc.
if grep -q '^/usr/etc' "$work/contents"; then echo "FAIL files under /usr/etc"; failed=1; fi

# The unit and the args point at the installed paths.
dpkg-deb -x "$deb" "$work/root"
grep -q '^ExecStart=/usr/bin/tonus-%i ' "$work/root/usr/lib/systemd/system/tonus@.service" ||
  { echo "FAIL tonus@.service ExecStart is not /usr/bin/tonus-%i"; failed=1; }
grep -qx 'TONUS_ARGS="--config /etc/tonus/calibration_service.yaml --calibration /etc/tonus/calibration.yaml"' \
  "$work/root/etc/tonus/calibration.args" || { echo "FAIL calibration.args"; failed=1; }

# conffiles: every file under /etc.
dpkg-deb -e "$deb" "$work/control"
for f in $(grep '^/etc/' "$work/contents" | grep -v '/$'); do
  grep -qx "$f" "$work/control/conffiles" || { echo "FAIL $f is not a conffile"; failed=1; }
done

# Depends: the package of every shared library any binary links (no -e: lookups may fail).
set +e
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
libs=$(for exe in "$work"/root/usr/bin/*; do
  [[ -f "$exe" ]] && objdump -p "$exe" 2>/dev/null | awk '/NEEDED/ {print $2}'
done | sort -u)
for lib in $libs; do
  path=$(ldconfig -p | awk -v l="$lib" '$1 == l && !found {print $NF; found = 1}')
  [[ -n "$path" ]] || { echo "FAIL $lib not found by ldconfig"; failed=1; continue; }
  # The owner, under any of the names the file has (usr-merged /lib, versioned symlinks).
  real=$(readlink -f "$path")
  pkg=""
  for candidate in "$path" "$real" "${path/#\/lib\//\/usr\/lib\/}" "${real/#\/usr\/lib\//\/lib\/}"; do
    pkg=$(dpkg -S "$candidate" 2>/dev/null | awk -F: 'NR == 1 {print $1}')
    [[ -n "$pkg" ]] && break
  done
  [[ -n "$pkg" ]] || { echo "FAIL no package owns $path"; failed=1; continue; }
  # The package itself, or a virtual package it provides (libspdlog1.10 provides
  # libspdlog1.10-fmt9, the name its shlibs file gives), must be in Depends.
  names="$pkg $(dpkg-query -W -f='${Provides}' "$pkg" 2>/dev/null | sed 's/([^)]*)//g; s/,/ /g')"
  found=""
  for name in $names; do
    [[ ",$depends," =~ [\ ,]"$name"[\ ,\(] ]] && found=$name
  done
  if [[ -n "$found" ]]; then
    echo "ok   $lib -> $pkg${found:+ (as $found)}"
  else
    echo "FAIL $lib ($pkg) not in Depends"
    failed=1
  fi
done
exit $failed
